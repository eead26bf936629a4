mmt_add_benchmark(NAME kernels SOURCES kernels_bench.cc DEPS mmt::motion mmt::capture mmt::synth Ceres::ceres opencv_core opencv_imgcodecs opencv_imgproc)
mmt_add_benchmark(NAME track SOURCES track_bench.cc DEPS mmt::track mmt::synth mmt::align mmt::core opencv_core opencv_imgproc)
target_include_directories(bench_track PRIVATE ${PROJECT_SOURCE_DIR}/modules/track/src)  # the objective's private header
mmt_add_benchmark(NAME model SOURCES model_bench.cc DEPS mmt::model mmt::synth mmt::capture Ceres::ceres)
target_include_directories(bench_model PRIVATE ${PROJECT_SOURCE_DIR}/modules/model/src)  # the estimator's private header
mmt_add_benchmark(NAME mesh SOURCES mesh_bench.cc DEPS mmt::mesh mmt::synth)
mmt_add_benchmark(NAME ibr SOURCES ibr_bench.cc DEPS mmt::pipeline mmt::ibr mmt::synth)
mmt_add_benchmark(NAME hull SOURCES hull_bench.cc DEPS mmt::hull mmt::synth mmt::capture)
target_compile_definitions(bench_hull PRIVATE MMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
