%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   :td d
   data: [ 4.5700736215747668e+02, 0., 3.1950000000000000e+02, 0.,
       4.5700736215747668e+02, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 0
   cols: 1
   dt: d
   daÿa: [ 0., 0., 0., 0., 0. ]
rotation: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [35771e+00 ]
units: m
