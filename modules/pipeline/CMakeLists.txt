# Jobs that run several stages end to end: the main job (`mmt demo`) and the stage benches.
mmt_add_module(NAME pipeline
  SOURCES src/demo.cc src/bench_motion.cc
  PUBLIC_DEPS mmt::core mmt::body mmt::capture mmt::motion mmt::viz
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
