mmt_add_module(NAME eval
  SOURCES src/geometry_eval.cc src/turntable_eval.cc src/model_eval.cc src/exercise_eval.cc src/image_metrics.cc
  PUBLIC_DEPS mmt::core mmt::body mmt::hull mmt::raster mmt::capture mmt::model mmt::align
  PRIVATE_DEPS flann::flann_cpp opencv_core opencv_imgproc)
