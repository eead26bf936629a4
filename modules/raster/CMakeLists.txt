mmt_add_module(NAME raster
  SOURCES src/mesh.cc src/rasterizer.cc
  PUBLIC_DEPS mmt::core mmt::capture)
