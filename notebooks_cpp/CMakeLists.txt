# Literate experiment programs: each runs on a default scene and writes report.md + PNG into --out.
# ctest runs each at its quick size (notebook.* tests).
mmt_add_notebook(NAME 001_motion_retargeting XVFB
  SOURCES 001_motion_retargeting/main.cc
  DEPS mmt::motion mmt::viz
  QUICK_ARGS --quick)
mmt_add_notebook(NAME 002_hull_resolution XVFB
  SOURCES 002_hull_resolution/main.cc
  DEPS mmt::bench mmt::pipeline
  QUICK_ARGS --quick)
mmt_add_notebook(NAME 003_turntable_sfsat XVFB
  SOURCES 003_turntable_sfsat/main.cc
  DEPS mmt::bench mmt::pipeline
  QUICK_ARGS --quick)
mmt_add_notebook(NAME 004_joint_estimation XVFB
  SOURCES 004_joint_estimation/main.cc
  DEPS mmt::bench mmt::pipeline
  QUICK_ARGS --quick
  LABELS e2e)  # a quick model build: on the Release build in scripts/test.sh
mmt_add_notebook(NAME 005_tracking_strategies XVFB
  SOURCES 005_tracking_strategies/main.cc
  DEPS mmt::bench mmt::pipeline mmt::track
  QUICK_ARGS --quick)
mmt_add_notebook(NAME 006_rendering_baselines XVFB
  SOURCES 006_rendering_baselines/main.cc
  DEPS mmt::bench mmt::pipeline
  QUICK_ARGS --quick)
mmt_add_notebook(NAME 007_motion_transfer XVFB
  SOURCES 007_motion_transfer/main.cc
  DEPS mmt::pipeline
  QUICK_ARGS --quick
  LABELS e2e)  # synthesises paper.yaml through the area sensor: 312 s instrumented, 32 s in Release
mmt_add_notebook(NAME 008_timing_table XVFB
  SOURCES 008_timing_table/main.cc
  DEPS mmt::bench mmt::pipeline
  QUICK_ARGS --quick)
