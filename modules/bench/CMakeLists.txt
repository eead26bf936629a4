# The stage benches (`mmt bench <stage>`, docs/benchmarks.md): each stage's accuracy against the
# synthetic truth and its time, the sweeps and their charts, and `mmt bench all`. They run the
# jobs of `pipeline` and the stages' own modules; nothing below depends on them.
mmt_add_module(NAME bench
  SOURCES src/motion.cc src/synth.cc src/hull.cc src/align.cc src/common.cc src/mesh.cc src/model.cc src/track.cc src/render.cc src/all.cc src/scale.cc src/calibrate.cc src/segment.cc src/novel.cc
  PUBLIC_DEPS mmt::core mmt::pipeline
  PRIVATE_DEPS mmt::dist nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
