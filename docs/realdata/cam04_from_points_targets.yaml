# Points of known world coordinates (metres) and their pixels in each camera (OpenCV's pixel convention).
points:
  m2_0: [-2, 0, 0]
  m2_m3: [-2, -0.3, 0]
  m2_p3: [-2, 0.3, 0]
  z_0: [0, 0, 0]
cameras: {}
