%rows: 5
   cols: 1
   dt: d
 %.0
-  data: [ 1., 0., 0., 0., 0. ]
rotat