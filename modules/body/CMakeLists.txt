mmt_add_module(NAME body
  SOURCES src/body_model.cc src/exercise.cc src/model_io.cc
  PUBLIC_DEPS mmt::core
  PRIVATE_DEPS yaml-cpp)
