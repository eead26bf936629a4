mmt_add_module(NAME capture
  SOURCES src/camera.cc src/rig.cc src/rig_io.cc src/layout.cc src/capture_folder.cc src/middlebury.cc src/png.cc src/library_logs.cc
  PUBLIC_DEPS mmt::core
  PRIVATE_DEPS PNG::PNG opencv_core opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json yaml-cpp)
