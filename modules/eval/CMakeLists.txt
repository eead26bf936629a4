mmt_add_module(NAME eval
  SOURCES src/geometry_eval.cc src/turntable_eval.cc
  PUBLIC_DEPS mmt::core mmt::hull mmt::raster mmt::capture mmt::model
  PRIVATE_DEPS flann::flann_cpp)
