# The jobs a user runs, several stages end to end: the main job (`mmt demo`), mmt render and
# mmt transfer, mmt hull's and mmt mesh's jobs, novel views of a capture, synthetic captures for them.
mmt_add_module(NAME pipeline
  SOURCES src/demo.cc src/synthetic_capture.cc src/render_job.cc src/transfer.cc src/mesh_job.cc src/novel_view.cc src/hull_job.cc src/model_builds.cc
  PUBLIC_DEPS mmt::core mmt::body mmt::capture mmt::motion mmt::synth mmt::viz mmt::hull mmt::align mmt::model mmt::track mmt::mesh mmt::ibr mmt::eval mmt::calib mmt::ingest
  PRIVATE_DEPS mmt::dist nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)
