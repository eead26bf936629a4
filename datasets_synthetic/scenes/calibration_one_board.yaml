# The earlier calibration of the paper's studio, for comparison (mmt bench calibrate --scene): one 9 x 6 checkerboard of 100 mm squares
# (10 x 7 squares, 1.0 x 0.7 m), first lying on the floor at the world's origin, then carried through
# the capture volume for 320 frames (shown to each camera in turn), seen by the eight cameras through lenses with radial distortion,
# with sensor noise and the blur of a board moving while the shutter is open.
name: calibration_one_board
seed: 11
fps: 30
rig:
  cameras: 8
  radius_m: 3.5
  height_m: 1.3
  look_at: [0.0, 0.0, 0.95]
  focal_px: 600
  width: 640
  height: 480
subjects: [subject1]
sequences:
  - {name: board, type: board, frames: 320, board: "checkerboard:9x6:100mm"}
effects:
  noise: {sigma: 2.0}
  lens_distortion: {k1: -0.12, k2: 0.02, p1: 0, p2: 0, k3: 0}
  motion_blur: {samples: 5, shutter: 0.5}
