mmt_add_module(NAME raster
  SOURCES src/mesh.cc src/mesh_io.cc src/rasterizer.cc
  PUBLIC_DEPS mmt::core mmt::capture)
