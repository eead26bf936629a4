# Every third-party library comes from Debian's packages through its own CMake package.
# They are found once here; each module links the ones it needs, PRIVATE unless a public
# header of the module names their types (none does: public headers are std + Eigen + mmt).

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs video videoio calib3d aruco)  # aruco: Debian's libopencv-contrib-dev
find_package(Ceres 2.1 REQUIRED)
find_package(flann 1.9 REQUIRED)          # link flann::flann_cpp; pkg-config flags break the link (hdf5)
find_package(CGAL 5.5 REQUIRED)
include(CGAL_Eigen3_support)   # CGAL::Eigen3_support: smooth_shape solves with Eigen
include(CGAL_Ceres_support)    # CGAL::Ceres_support: angle_and_area_smoothing's area term
if(NOT TARGET CGAL::Ceres_support)
  message(FATAL_ERROR "CGAL::Ceres_support is missing (CGAL found no Ceres)")
endif()
# Debian's VTK 9.1 package refers to MPI::MPI_C: find MPI (C) first, or configuration fails.
find_package(MPI REQUIRED COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor FiltersSources FiltersGeneral FiltersCore
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation InteractionStyle
  IOImage IOPLY ChartsCore ViewsContext2D RenderingContextOpenGL2)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features registration filters)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(pugixml REQUIRED)            # Qualisys .qca calibrations (calib)
find_package(tomlplusplus REQUIRED)       # Pose2Sim and Anipose calibrations (calib)
find_package(CLI11 QUIET CONFIG)
if(NOT CLI11_FOUND)
  # Debian's libcli11-dev ships the header; its CMake package is not always installed.
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)                # libpng: PNG reading with errors in our own words (capture/png.h)
find_package(X11 REQUIRED)                # whether the X display answers before VTK renders (viz/display.h)

if(MMT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  find_program(MMT_XVFB_RUN xvfb-run)
  # Xvfb by default resets when its last client leaves and drops clients that connect meanwhile
  # (VTK then crashes in XSync): tests that draw from several processes at once (ranks, parallel
  # ctest) hit it now and then, so the tests' servers never reset. The screen is xvfb-run's default.
  set(MMT_XVFB_SERVER_ARGS "-noreset -screen 0 1280x1024x24")
endif()
if(MMT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# PCL's config exports its include directories and definitions as variables rather than targets.
if(NOT TARGET mmt_pcl)
  add_library(mmt_pcl INTERFACE)
  target_include_directories(mmt_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
  target_link_libraries(mmt_pcl INTERFACE ${PCL_LIBRARIES})
  target_compile_definitions(mmt_pcl INTERFACE ${PCL_DEFINITIONS})
endif()
