%YAML:1.0
---
# mmt camera rig: R, t = cam_from_world (OpenCV camera frame), world in metres, Z up
num_cameras: 1
cameras:
   -
      name: cam04
      image_width: 1088
      image_height: 1920
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1.6741524605552863e+03, 0., 5.5718211372111091e+02, 0.,
             1.6738244076533069e+03, 9.3420599510642262e+02, 0., 0., 1. ]
      distortion: !!opencv-matrix
         rows: 1
         cols: 5
         dt: d
         data: [ -4.6646520750847263e-02, 1.2425201289108288e-01,
             -6.8653509633733953e-04, 1.1586954578601227e-05,
             1.4939393195094224e-02 ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 2.3471877812652375e-01, -8.9465268215140270e-01,
             -3.8013638804262490e-01, -4.8692165382762487e-01,
             2.3025087140366141e-01, -8.4255079327695448e-01,
             8.4131706165307407e-01, 3.8285913145327477e-01,
             -3.8158156039604663e-01 ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 4.4636657241896388e-01, 1.1177815897603334e-01,
             4.3708923601523075e+00 ]
