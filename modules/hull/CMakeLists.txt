mmt_add_module(NAME hull
  SOURCES src/visual_hull.cc src/surface.cc src/csp.cc src/hull_io.cc src/coverage.cc
  PUBLIC_DEPS mmt::core mmt::capture
  PRIVATE_DEPS mmt::raster nlohmann_json::nlohmann_json)
