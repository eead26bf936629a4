mmt_add_module(NAME dist
  SOURCES src/cluster.cc src/schedule.cc src/work_queue.cc
  PUBLIC_DEPS mmt::core
  PRIVATE_DEPS Threads::Threads)
# MPI only here (docs/scale.md): without it (-DMMT_WITH_MPI=OFF, or no MPI found) a world of one.
# MPI's C interface from C++: its C++ bindings (gone since MPI 3) stay out.
if(MMT_WITH_MPI AND TARGET MPI::MPI_C)
  target_link_libraries(mmt_dist PRIVATE MPI::MPI_C)
  target_compile_definitions(mmt_dist PRIVATE MMT_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
else()
  target_compile_definitions(mmt_dist PRIVATE MMT_HAVE_MPI=0)
endif()
