# CGAL (and its -frounding-math) only in the one translation unit that remeshes; VTK only in the
# marching cubes.
add_library(mmt_mesh_cgal OBJECT src/remesh.cc)
target_include_directories(mmt_mesh_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/modules/raster/include ${PROJECT_SOURCE_DIR}/modules/core/include
  ${PROJECT_SOURCE_DIR}/modules/hull/include ${PROJECT_SOURCE_DIR}/modules/capture/include)
target_link_libraries(mmt_mesh_cgal PRIVATE CGAL::CGAL CGAL::Eigen3_support CGAL::Ceres_support Eigen3::Eigen)
set_target_properties(mmt_mesh_cgal PROPERTIES POSITION_INDEPENDENT_CODE ON)

mmt_add_module(NAME mesh
  SOURCES src/marching.cc src/surface.cc src/skinning.cc src/measure.cc $<TARGET_OBJECTS:mmt_mesh_cgal>
  PUBLIC_DEPS mmt::core mmt::body mmt::raster mmt::hull
  PRIVATE_DEPS mmt::align VTK::FiltersCore VTK::CommonDataModel VTK::CommonCore CGAL::CGAL CGAL::Eigen3_support CGAL::Ceres_support)
