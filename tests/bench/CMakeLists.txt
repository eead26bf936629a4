mmt_add_benchmark(NAME kernels SOURCES kernels_bench.cc DEPS mmt::motion mmt::capture mmt::synth Ceres::ceres)
mmt_add_benchmark(NAME track SOURCES track_bench.cc DEPS mmt::align mmt::core opencv_core opencv_imgproc)
mmt_add_benchmark(NAME mesh SOURCES mesh_bench.cc DEPS mmt::mesh mmt::synth)
mmt_add_benchmark(NAME ibr SOURCES ibr_bench.cc DEPS mmt::pipeline mmt::ibr mmt::synth)
