mmt_add_module(NAME viz
  SOURCES src/scene.cc src/offscreen.cc src/video.cc src/capture_view.cc src/chart.cc src/hull_view.cc src/display.cc
  PUBLIC_DEPS mmt::core mmt::capture mmt::body mmt::raster mmt::hull
  PRIVATE_DEPS ${VTK_LIBRARIES} X11::X11 opencv_core opencv_videoio opencv_imgcodecs opencv_imgproc)
# VTK's object factories (the OpenGL2 backend, fonts) register through its autoinit mechanism.
vtk_module_autoinit(TARGETS mmt_viz MODULES ${VTK_LIBRARIES})
