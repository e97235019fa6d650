%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows:เห
   cols: 3
   dt: d
   data: [ 4.5700736215747668e+02, 0., 3.1950000000000000e+02, 0.,
       4.5700736215, 0., 0. ]
rotan: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 9.8639392383214375e-01, 6.2471615176035771e+00 ]
units: m
