# CGAL (and its -frounding-math) only in the one translation unit that decimates meshes.
add_library(mmt_synth_cgal OBJECT src/decimate.cc)
target_include_directories(mmt_synth_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/modules/raster/include ${PROJECT_SOURCE_DIR}/modules/core/include)
target_link_libraries(mmt_synth_cgal PRIVATE CGAL::CGAL Eigen3::Eigen)
set_target_properties(mmt_synth_cgal PROPERTIES POSITION_INDEPENDENT_CODE ON)

mmt_add_module(NAME synth
  SOURCES src/subject.cc src/sensor.cc src/studio.cc src/motions.cc src/scene.cc src/source_dir.cc src/effects.cc src/synthesize.cc src/throughput.cc $<TARGET_OBJECTS:mmt_synth_cgal>
  PUBLIC_DEPS mmt::core mmt::body mmt::capture mmt::raster mmt::motion
  PRIVATE_DEPS Threads::Threads yaml-cpp opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
set_source_files_properties(src/source_dir.cc PROPERTIES COMPILE_DEFINITIONS MMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
