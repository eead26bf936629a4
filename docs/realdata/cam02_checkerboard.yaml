%YAML:1.0
---
# mmt camera rig: R, t = cam_from_world (OpenCV camera frame), world in metres, Z up
num_cameras: 1
cameras:
   -
      name: cam02
      image_width: 1088
      image_height: 1920
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1.6764243577395305e+03, 0., 5.5540161358926571e+02, 0.,
             1.6762389211964407e+03, 9.3895114459440413e+02, 0., 0., 1. ]
      distortion: !!opencv-matrix
         rows: 1
         cols: 5
         dt: d
         data: [ -4.3279267437242794e-02, 6.5433209765873787e-02,
             4.8012629600326247e-04, -6.9593867288364800e-04,
             2.8628934388728522e-01 ]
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
