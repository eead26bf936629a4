mmt_add_module(NAME model
  SOURCES src/turntable.cc src/articulated.cc src/part_motion.cc src/joint_centre.cc src/segmentation.cc src/kinematic.cc
  PUBLIC_DEPS mmt::core mmt::body mmt::capture mmt::hull mmt::align mmt::raster
  PRIVATE_DEPS Ceres::ceres nlohmann_json::nlohmann_json)
