mmt_add_module(NAME raster
  SOURCES src/mesh.cc src/mesh_io.cc src/rasterizer.cc src/skinned_mesh.cc
  PUBLIC_DEPS mmt::core mmt::body mmt::capture)
