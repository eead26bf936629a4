%YAML:1.0
---
# mmt camera rig: R, t = cam_from_world (OpenCV camera frame), world in metres, Z up
num_cameras: 1
cameras:
   -
      name: cam01
      image_width: 1088
      image_height: 1920
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1.6729053886090162e+03, 0., 5.6284347587680020e+02, 0.,
             1.6728075779198878e+03, 9.3383601230147281e+02, 0., 0., 1. ]
      distortion: !!opencv-matrix
         rows: 1
         cols: 5
         dt: d
         data: [ -4.2240720245818285e-02, 4.1770908410081603e-02,
             -3.1632969500221333e-05, 8.6918285737173874e-04,
             3.6992131736321426e-01 ]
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
