mmt_add_module(NAME capture
  SOURCES src/camera.cc src/rig.cc src/rig_io.cc src/layout.cc
  PUBLIC_DEPS mmt::core
  PRIVATE_DEPS opencv_core)
