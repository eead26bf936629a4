mmt_add_module(NAME track
  SOURCES src/cues.cc src/strategies.cc src/objective.cc src/solvers.cc src/schedule.cc src/recovery.cc src/tracker.cc src/track_io.cc src/track_eval.cc
  PUBLIC_DEPS mmt::core mmt::body mmt::capture mmt::hull
  PRIVATE_DEPS mmt::align mmt::motion mmt::raster Ceres::ceres nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
