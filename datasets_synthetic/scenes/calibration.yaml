# Calibration of the paper's studio (mmt bench calibrate): a 9 x 6 checkerboard of 100 mm squares
# (10 x 7 squares, 1.0 x 0.7 m) lying on the floor at the world's origin in the first frame, which
# fixes the world; then a finer board of the same size, 17 x 12 inner corners of 55 mm squares
# (18 x 13 squares, 0.99 x 0.72 m), carried through the capture volume for 960 frames (32 s at 30
# fps, shown to each camera in turn). The finer board's corners pin each camera's principal point,
# and with it its rotation, twice as well as the coarse one's; lying on the floor it would not be
# found (docs/calibration.md). Seen by the eight cameras through lenses with radial distortion,
# with sensor noise and the blur of a board moving while the shutter is open.
name: calibration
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
  - {name: board, type: board, frames: 960, board: "checkerboard:17x12:55mm", floor_board: "checkerboard:9x6:100mm"}
effects:
  noise: {sigma: 2.0}
  lens_distortion: {k1: -0.12, k2: 0.02, p1: 0, p2: 0, k3: 0}
  motion_blur: {samples: 5, shutter: 0.5}
