#pragma once
// The pixels VTK rendered into a window, top row first (private to the viz module).

#include "mmt/viz/offscreen.h"

class vtkRenderWindow;

namespace mmt::viz {

RgbImage GrabWindow(vtkRenderWindow* window);

}  // namespace mmt::viz
