mmt_add_module(NAME align
  SOURCES src/nearest.cc src/observation.cc src/strategies.cc src/gicp.cc src/library_logs.cc
  PUBLIC_DEPS mmt::core mmt::capture mmt::hull
  PRIVATE_DEPS Ceres::ceres flann::flann_cpp mmt_pcl opencv_core opencv_imgproc)
