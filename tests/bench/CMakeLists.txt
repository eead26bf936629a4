mmt_add_benchmark(NAME kernels SOURCES kernels_bench.cc DEPS mmt::motion mmt::capture mmt::synth Ceres::ceres)
