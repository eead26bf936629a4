mmt_add_module(NAME body
  SOURCES src/body_model.cc src/exercise.cc
  PUBLIC_DEPS mmt::core)
