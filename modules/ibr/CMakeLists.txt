mmt_add_module(NAME ibr
  SOURCES src/render.cc src/settings.cc src/superres.cc
  PUBLIC_DEPS mmt::core mmt::body mmt::capture mmt::raster mmt::mesh)
