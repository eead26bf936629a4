# GoogleTest suites, one executable per module; every test case is one ctest entry.
# Tests assert against ground truth with stated tolerances; speed is measured in tests/bench/.

# The paths the tests need (tests/support/paths.h), in one unit: every other test unit stays
# independent of where the checkout is, so ccache serves it to a fresh clone.
add_library(mmt_test_paths STATIC support/paths.cc)
target_compile_definitions(mmt_test_paths PRIVATE
  MMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MMT_BINARY_DIR="${PROJECT_BINARY_DIR}" MMT_EXECUTABLE="$<TARGET_FILE:mmt>")

mmt_add_test(NAME core
  SOURCES core/rotation_test.cc core/text_test.cc core/atomic_file_test.cc core/progress_test.cc core/finite_test.cc
          core/report_test.cc core/parallel_test.cc core/bytes_test.cc
  DEPS mmt::core nlohmann_json::nlohmann_json)

mmt_add_test(NAME body
  SOURCES body/body_model_test.cc
  DEPS mmt::body Ceres::ceres)

mmt_add_test(NAME capture
  SOURCES capture/camera_test.cc capture/rig_test.cc capture/png_test.cc
  DEPS mmt::capture opencv_core opencv_calib3d opencv_imgcodecs)

mmt_add_test(NAME calib
  SOURCES calib/intrinsics_test.cc calib/rig_import_test.cc calib/rig_calibration_test.cc
  DEPS mmt::calib)

mmt_add_test(NAME ingest
  SOURCES ingest/segment_test.cc ingest/video_import_test.cc
  DEPS mmt::ingest opencv_core opencv_imgproc opencv_videoio nlohmann_json::nlohmann_json)

mmt_add_test(NAME motion
  SOURCES motion/bvh_test.cc motion/blender_import_test.cc motion/asf_amc_test.cc motion/retarget_test.cc motion/cmu_realdata_test.cc motion/foot_plants_test.cc
  DEPS mmt::motion)

mmt_add_test(NAME raster
  SOURCES raster/rasterizer_test.cc raster/mesh_io_test.cc
  DEPS mmt::raster)

mmt_add_test(NAME synth
  SOURCES synth/subject_test.cc synth/world_test.cc synth/sensor_test.cc
  DEPS mmt::synth mmt::eval opencv_core opencv_imgcodecs)

mmt_add_test(NAME hull
  SOURCES hull/hull_test.cc hull/dino_realdata_test.cc
  DEPS mmt::hull opencv_core opencv_calib3d opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)

mmt_add_test(NAME dist
  SOURCES dist/dist_test.cc
  DEPS mmt::dist)
# The job dist_test.cc runs under mpirun.
add_executable(dist_work_queue_ranks dist/work_queue_ranks.cc)
target_link_libraries(dist_work_queue_ranks PRIVATE mmt::dist)
add_dependencies(test_dist dist_work_queue_ranks)

mmt_add_test(NAME align
  SOURCES align/align_test.cc align/distance_test.cc align/csp_residuals_test.cc
  DEPS mmt::align mmt::capture Ceres::ceres opencv_core opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
target_include_directories(test_align PRIVATE ${PROJECT_SOURCE_DIR}/modules/align/src)  # the csp residuals' private header

mmt_add_test(NAME model
  SOURCES model/turntable_test.cc model/articulated_test.cc model/exercise_residuals_test.cc model/kinematic_pack_test.cc
  DEPS mmt::model mmt::eval mmt::capture Ceres::ceres opencv_core opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
target_include_directories(test_model PRIVATE ${PROJECT_SOURCE_DIR}/modules/model/src)  # the exercise residuals' private header

mmt_add_test(NAME eval
  SOURCES eval/exercise_eval_test.cc eval/image_metrics_test.cc
  DEPS mmt::eval mmt::synth mmt::raster)

mmt_add_test(NAME track
  SOURCES track/track_test.cc
  DEPS mmt::track mmt::synth mmt::raster mmt::motion)

mmt_add_test(NAME mesh
  SOURCES mesh/surface_test.cc mesh/skinning_test.cc mesh/hard_cases_test.cc
  DEPS mmt::mesh mmt::synth)
mmt_add_test(NAME ibr
  SOURCES ibr/render_test.cc ibr/settings_test.cc ibr/superres_test.cc
  DEPS mmt::ibr mmt::eval)

mmt_add_test(NAME pipeline
  SOURCES pipeline/novel_view_test.cc pipeline/hull_job_test.cc pipeline/bench_compare_test.cc pipeline/bench_scale_test.cc
  DEPS mmt::pipeline mmt::bench mmt::raster)

mmt_add_test(NAME viz XVFB
  SOURCES viz/offscreen_test.cc viz/capture_view_test.cc
  DEPS mmt::viz mmt::synth opencv_core opencv_imgcodecs opencv_videoio)
# Its own executable, not under xvfb-run: it starts an X server of its own, and its processes must
# not have connected to another before (RequireDisplay holds the first connection it makes).
mmt_add_test(NAME display SOURCES viz/display_test.cc DEPS mmt::viz X11::X11)

# One test per library the project builds on: it links and does something real.
mmt_add_test(NAME deps_pcl SOURCES deps/pcl_test.cc DEPS mmt_pcl)
mmt_add_test(NAME deps_cgal SOURCES deps/cgal_test.cc DEPS CGAL::CGAL)
mmt_add_test(NAME deps_flann SOURCES deps/flann_test.cc DEPS flann::flann_cpp)
mmt_add_test(NAME deps_opencv SOURCES deps/opencv_test.cc DEPS opencv_core opencv_imgcodecs)
mmt_add_test(NAME deps_ceres SOURCES deps/ceres_test.cc DEPS Ceres::ceres)
mmt_add_test(NAME deps_vtk XVFB SOURCES deps/vtk_test.cc
  DEPS VTK::RenderingCore VTK::RenderingOpenGL2 VTK::FiltersSources VTK::IOImage VTK::CommonDataModel mmt::core)
vtk_module_autoinit(TARGETS test_deps_vtk MODULES VTK::RenderingOpenGL2 VTK::RenderingCore)

mmt_add_test(NAME cli XVFB
  SOURCES cli/cli_test.cc
  DEPS mmt::motion mmt::hull mmt::model mmt::raster nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)
add_dependencies(test_cli mmt)

# The long end-to-end runs (label e2e: scripts/test.sh runs them on the Release build). The kill
# tests are here too: under the sanitizers they took 167 and 111 s (30 and 21 s in Release), the
# two longest of that run, which kept CI over its time.
mmt_add_test(NAME e2e XVFB
  SOURCES cli/end_to_end_test.cc cli/options_test.cc cli/calibrate_test.cc cli/novel_test.cc cli/robustness_test.cc cli/ranks_test.cc
  DEPS mmt::motion mmt::hull mmt::model mmt::raster mmt::capture mmt::core nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs
       opencv_videoio)
add_dependencies(test_e2e mmt)

# Bad input across the command line and what a new user ran into.
mmt_add_test(NAME robustness
  SOURCES cli/bad_input_test.cc cli/new_user_test.cc
  DEPS mmt::motion mmt::capture mmt::core nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_videoio)
add_dependencies(test_robustness mmt)

if(MMT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The inputs the fuzz harnesses once crashed on (tests/fuzz/regressions/), replayed by the same code.
mmt_add_test(NAME fuzz_regressions
  SOURCES fuzz/regressions_test.cc
  DEPS mmt::motion mmt::capture mmt::synth mmt::raster mmt::body mmt::hull)

# The layout house rule (docs/architecture.md): every C++ source as .clang-format lays it out.
add_test(NAME Style.ClangFormat COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
set_tests_properties(Style.ClangFormat PROPERTIES LABELS style)
