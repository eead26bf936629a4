mmt_add_module(NAME motion
  SOURCES src/clip.cc src/bvh.cc src/asf_amc.cc src/retarget.cc src/model_clip.cc src/motion_io.cc src/foot_plants.cc
  PUBLIC_DEPS mmt::core mmt::body)
