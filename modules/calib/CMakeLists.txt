mmt_add_module(NAME calib
  SOURCES src/board.cc src/intrinsics.cc src/rig_import.cc src/rig_calibration.cc src/draw.cc
  PUBLIC_DEPS mmt::core mmt::capture
  PRIVATE_DEPS yaml-cpp pugixml::pugixml tomlplusplus::tomlplusplus opencv_core opencv_imgproc opencv_calib3d opencv_aruco Ceres::ceres Threads::Threads)
