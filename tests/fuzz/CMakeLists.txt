# libFuzzer harnesses of every reader of outside input (configure with -DMMT_FUZZ=ON and clang;
# scripts/fuzz.sh does both, seeds the corpora and runs each for a bounded time). The inputs that
# once crashed a harness are replayed by the ordinary suite (tests/CMakeLists.txt: fuzz_regressions).
foreach(h bvh asf_amc rig scene ply model_yaml capture_json png_mask report)
  add_executable(fuzz_${h} fuzz_${h}.cc)
  target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${h} PRIVATE mmt::motion mmt::capture mmt::synth mmt::raster mmt::body mmt::hull)
endforeach()
