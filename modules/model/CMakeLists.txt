mmt_add_module(NAME model
  SOURCES src/turntable.cc
  PUBLIC_DEPS mmt::core mmt::capture mmt::hull mmt::align
  PRIVATE_DEPS Ceres::ceres nlohmann_json::nlohmann_json)
