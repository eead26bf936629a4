# The walkway points of ../shared/realdata/pose2sim-demo (its README lists their coordinates) and
# where they were read by eye in calibration/extrinsics/camNN_ext.png (1088x1920) for docs/realdata.md.
# Nothing marks these points on the walkway: (x, 0, 0) was read as the junction of the strip between
# the two force plates with the plates' end edge (x = 0 the end near cam01, x = -2 the far one), and
# (-2, +-0.3, 0) as the plates' outer corners at the far end, which only cam04 shows clearly. The
# 5 cm points have no feature of their own and are not read. Reading uncertainty: a few pixels for
# the corners in cam04; for the junctions up to the strip's own height (about 20 px), since the
# strip's top and its foot are told apart differently from each side.
points:
  m2_0: [-2.0, 0.0, 0.0]
  m2_m3: [-2.0, -0.3, 0.0]
  m2_p3: [-2.0, 0.3, 0.0]
  z_0: [0.0, 0.0, 0.0]
cameras:
  cam01: {m2_0: [226, 972], z_0: [720, 1480]}
  cam02: {m2_0: [622, 997], z_0: [477, 1362]}
  cam03: {m2_0: [920, 1390], z_0: [220, 1073]}
  cam04: {m2_0: [540, 1607], m2_p3: [385, 1620], m2_m3: [717, 1592], z_0: [728, 977]}
