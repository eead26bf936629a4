%YAML:1.0
---
# mmt camera rig: R, t = cam_from_world (OpenCV camera frame), world in metres, Z up
num_cameras: 1
cameras:
   -
      name: cam03
      image_width: 1088
      image_height: 1920
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1.6769547666477117e+03, 0., 5.5495543435767991e+02, 0.,
             1.6765047586602950e+03, 9.2831455793562645e+02, 0., 0., 1. ]
      distortion: !!opencv-matrix
         rows: 1
         cols: 5
         dt: d
         data: [ 5.3722829423882689e-03, -7.1393077421208428e-01,
             -8.1986726077378142e-04, -2.2874827704648406e-04,
             3.8999535912561876e+00 ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 0., 0. ]
