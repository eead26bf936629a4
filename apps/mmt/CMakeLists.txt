add_executable(mmt main.cc bounds.cc cmd_motion.cc cmd_rig.cc cmd_demo.cc cmd_bench.cc cmd_synth.cc cmd_view.cc cmd_hull.cc cmd_model.cc cmd_import.cc cmd_track.cc cmd_mesh.cc cmd_render.cc cmd_transfer.cc cmd_view_run.cc cmd_calibrate.cc cmd_segment.cc)
target_link_libraries(mmt PRIVATE mmt::bench mmt::pipeline mmt::synth mmt::hull mmt::model mmt::track mmt::mesh mmt::viz mmt::calib mmt::ingest mmt::dist CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(mmt PRIVATE -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
