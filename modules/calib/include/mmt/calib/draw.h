#pragma once
// Pictures of a calibration's checks: known points observed and reprojected in each camera's image.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mmt/calib/rig_import.h"
#include "mmt/core/image.h"

namespace mmt::calib {

// The cameras' images side by side, each scaled to `tile_height`: every observed point a green ring,
// its projection through the rig a red cross joined to it, the camera's RMS error above; `extra`
// (per camera, may be empty) adds another rig's projections as blue crosses, named in the legend.
Image8 ReprojectionMosaic(const std::vector<Image8>& images, const std::vector<std::string>& cameras, const ReprojectionCheck& check,
                          int tile_height = 480, const std::vector<std::vector<Eigen::Vector2d>>& extra = {}, const std::string& extra_label = "");

}  // namespace mmt::calib
