# Jobs that run several stages end to end: the main job (`mmt demo`) and the stage benches.
mmt_add_module(NAME pipeline
  SOURCES src/demo.cc src/bench_motion.cc src/bench_synth.cc src/bench_hull.cc src/bench_align.cc src/bench_common.cc src/bench_mesh.cc src/bench_model.cc src/bench_track.cc src/synthetic_capture.cc src/render_job.cc src/bench_render.cc src/transfer.cc src/mesh_job.cc src/bench_all.cc src/bench_calibrate.cc src/bench_segment.cc src/novel_view.cc
  PUBLIC_DEPS mmt::core mmt::body mmt::capture mmt::motion mmt::synth mmt::viz mmt::hull mmt::align mmt::model mmt::track mmt::mesh mmt::ibr mmt::eval mmt::calib mmt::ingest
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)
