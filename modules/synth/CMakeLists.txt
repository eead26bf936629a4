mmt_add_module(NAME synth
  SOURCES src/subject.cc src/studio.cc src/decimate.cc
  PUBLIC_DEPS mmt::core mmt::body mmt::capture mmt::raster mmt::motion
  PRIVATE_DEPS Threads::Threads CGAL::CGAL)
