# GoogleTest suites, one executable per module; each test case is one ctest entry.
mmt_add_test(NAME motion
  SOURCES motion/cmu_realdata_test.cc
  DEPS mmt::motion)
