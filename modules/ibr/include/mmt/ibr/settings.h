#pragma once
// The renderer's settings in one registry (settings.cc), in the shape of tracking's (track.h) and
// alignment's: every setting of RenderOptions that changes the image, with the values it takes,
// the `mmt render` option that sets it and one line; the weightings and the methods `mmt bench
// render` compares, each with its line. Command help texts and the render JSON read it.

#include <string>
#include <utility>
#include <vector>

#include "mmt/ibr/render.h"

namespace mmt::ibr {

struct RenderSettingInfo {
  std::string name;  // key in a render JSON's "config" (used) and "requested"
  std::string values;  // what it takes, e.g. "paper|ulr", "1..256", "0|1"
  std::string option;  // the mmt render option that sets it ("" when none does)
  std::string description;  // one line
};
const std::vector<RenderSettingInfo>& ListRenderSettings();
// The setting's line with its values, for an option's help; throws mmt::Error naming the known
// settings for an unknown name.
std::string RenderSettingHelp(const std::string& name);

struct WeightingInfo {
  Weighting weighting;
  std::string name, description;
};
const std::vector<WeightingInfo>& ListWeightings();
// "paper: ...; ulr: ...", for a --weighting option's help.
std::string WeightingHelp();

// The renderings `mmt bench render` scores side by side (its JSON's and CSV's method names).
struct RenderMethodInfo {
  std::string name, description;
};
const std::vector<RenderMethodInfo>& ListRenderMethods();

// Every setting as the renderer uses it, in the registry's order (antialias_edges is off with
// supersample, whose samples blend the edge already).
std::vector<std::pair<std::string, std::string>> UsedRenderSettings(const RenderOptions& options);
// The settings given a value other than RenderOptions' default.
std::vector<std::pair<std::string, std::string>> RequestedRenderSettings(const RenderOptions& options);

}  // namespace mmt::ibr
