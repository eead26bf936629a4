# Real footage in: videos decoded and aligned into capture folders, silhouettes from backgrounds.
mmt_add_module(NAME ingest
  SOURCES src/segment.cc src/video_import.cc
  PUBLIC_DEPS mmt::core mmt::capture
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_video opencv_videoio nlohmann_json::nlohmann_json)
