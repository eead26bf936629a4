%YAML:1.0
---
# mmt camera rig: R, t = cam_from_world (OpenCV camera frame), world in metres, Z up
num_cameras: 4
cameras:
   -
      name: cam00
      image_width: 160
      image_height: 120
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 150., 0., 7.9500000000000000e+01, 0., 150.,
             5.9500000000000000e+01, 0., 0., 1. ]
      distortion: !!opencv-matrix
         rows: 1
         cols: 5
         dt: d
         data: [ 0., 0., 0., 0., 0. ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1., 6.1232339957367660e-17, 0., 6.0928455501161983e-18,
             -9.9503719020998943e-02, -9.9503719020998915e-01,
             -6.0928455501161958e-17, 9.9503719020998915e-01,
             -9.9503719020998943e-02 ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 9.4528533069948950e-01, 3.6119850004622607e+00 ]
   -
      name: cam01
      image_width: 160
      image_height: 120
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 150., 0., 7.9500000000000000e+01, 0., 150.,
             5.9500000000000000e+01, 0., 0., 1. ]
      distortion: !!opencv-matrix
         rows: 1
         cols: 5
         dt: d
         data: [ 0., 0., 0., 0., 0. ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 0., 1., 0., 9.9503719020998943e-02, 0.,
             -9.9503719020998915e-01, -9.9503719020998915e-01, 0.,
             -9.9503719020998943e-02 ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 9.4528533069948950e-01, 3.6119850004622607e+00 ]
   -
      name: cam02
      image_width: 160
      image_height: 120
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 150., 0., 7.9500000000000000e+01, 0., 150.,
             5.9500000000000000e+01, 0., 0., 1. ]
      distortion: !!opencv-matrix
         rows: 1
         cols: 5
         dt: d
         data: [ 0., 0., 0., 0., 0. ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ -1., 6.1232339957367660e-17, 0., 6.0928455501161983e-18,
             9.9503719020998943e-02, -9.9503719020998915e-01,
             -6.0928455501161958e-17, -9.9503719020998915e-01,
             -9.9503719020998943e-02 ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 9.4528533069948950e-01, 3.6119850004622607e+00 ]
   -
      name: cam03
      image_width: 160
      image_height: 120
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 150., 0., 7.9500000000000000e+01, 0., 150.,
             5.9500000000000000e+01, 0., 0., 1. ]
      distortion: !!opencv-matrix
         rows: 1
         cols: 5
         dt: d
         data: [ 0., 0., 0., 0., 0. ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ -1.2246467991473532e-16, -1., 0.,
             -9.9503719020998943e-02, 1.2185691100232397e-17,
             -9.9503719020998915e-01, 9.9503719020998915e-01,
             -1.2185691100232392e-16, -9.9503719020998943e-02 ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 9.4528533069948950e-01, 3.6119850004622607e+00 ]
