#pragma once
// What mmt view's two files share (cmd_view.cc: captures, meshes, render folders; cmd_view_run.cc:
// run folders of mmt demo).

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/core/image.h"
#include "mmt/viz/hull_view.h"
#include "mmt/viz/offscreen.h"

namespace mmt::cli {

// The mesh of `mmt mesh` skinned into frame `frame` of a motion file (or the rest pose when
// `motion` is empty), coloured by part; `title` receives its caption.
viz::HullView MeshViewOfFrame(const std::filesystem::path& mesh, const std::string& motion, int frame, std::string* title);

// Six images of one size in a 2 x 3 grid (seen by GridCamera), a title and a legend line below.
viz::Scene ImageGridScene(const std::vector<const Image8*>& tiles, const std::string& title, const std::string& legend);
viz::ViewCamera GridCamera();

// A run folder of mmt demo, and its view: the rig and capture, a model, the target's mesh playing
// the transferred motion, the performer and both renderings, frame by frame (or one snapshot).
bool IsRunFolder(const std::filesystem::path& dir);
void ViewRunFolder(const std::filesystem::path& dir, const std::string& transfer, int frame, const std::string& snapshot, int width, int height);

}  // namespace mmt::cli
