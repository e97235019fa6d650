%YAML:1.0_matrix:
   rows: 3
   cols: 3
   dt: d
   data: [ 402, 0., 02, 0.,362,+2,0., 0.,1. ]
drt--
image_width:640
image_height: 480
camera_matrix:!opx
   rows: 3
   cols: 3
   dt: d
   data: [ 02, 0., 900e+02, 0., 4682, 00, 0., 1., 1. ]
distortion_coefficients: !!rix
   rows: 5
   cols: 0
   data: [!0.,0., 0., 1., 0]
rotats: m
