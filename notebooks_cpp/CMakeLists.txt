# Literate experiment programs: each runs on a default scene and writes report.md + PNG into --out.
# ctest runs each at its quick size (notebook.* tests).
mmt_add_notebook(NAME 001_motion_retargeting XVFB
  SOURCES 001_motion_retargeting/main.cc
  DEPS mmt::motion mmt::viz
  QUICK_ARGS --quick)
