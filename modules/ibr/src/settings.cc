// The renderer's settings registry (settings.h).

#include "mmt/ibr/settings.h"

#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::ibr {

namespace {

std::string Bit(bool b) { return b ? "1" : "0"; }

// A setting with how its value reads off the options, as asked and as used.
struct Setting {
  RenderSettingInfo info;
  std::string (*asked)(const RenderOptions&);
  std::string (*used)(const RenderOptions&);
};

const std::vector<Setting>& Settings() {
  static const std::vector<Setting> s = {
      {{"weighting", "paper|ulr", "--weighting", "how the sources at a point are weighted (step 4)"},
       [](const RenderOptions& o) { return std::string(WeightingName(o.weighting)); },
       nullptr},
      {{"n", "1..256", "--n", "source pixels averaged per target pixel (the n largest weights)"},
       [](const RenderOptions& o) { return std::to_string(o.n); },
       nullptr},
      {{"supersample", "0|1", "--supersample", "four samples a pixel, averaged, each from its pixel centre's sources (about twice the time)"},
       [](const RenderOptions& o) { return Bit(o.supersample); },
       nullptr},
      {{"antialias_edges", "0|1", "--hard-silhouette (0)",
        "the silhouette as the camera's area sensor sees it: edge pixels blend body and background by coverage (off with supersample)"},
       [](const RenderOptions& o) { return Bit(o.antialias_edges); },
       [](const RenderOptions& o) { return Bit(o.antialias_edges && !o.supersample); }},
      {{"psf_sigma_px", "0..4 px", "--psf-sigma-px", "the sensor's Gaussian point spread the silhouette is drawn through (0: the pixel's box alone)"},
       [](const RenderOptions& o) { return FormatDouble(o.psf_sigma_px); },
       nullptr},
      {{"avoid_source_edges", "0|1", "--edge-sources (0)",
        "sources that see a point clear of their own silhouette's edge first, edge ones only when none does (step 3)"},
       [](const RenderOptions& o) { return Bit(o.avoid_source_edges); },
       nullptr},
      {{"depth_tolerance_m", "1e-6..1 m", "--depth-tolerance-m", "a source sees a point when it is within this of the source view's depth map"},
       [](const RenderOptions& o) { return FormatDouble(o.depth_tolerance_m); },
       nullptr},
      {{"fill_holes", "0|1", "--no-fill (0)", "pixels no source sees filled from neighbours of the same part"},
       [](const RenderOptions& o) { return Bit(o.fill_holes); },
       nullptr},
      {{"shadows", "0|1", "--no-shadows (0)", "a planar shadow on the floor"}, [](const RenderOptions& o) { return Bit(o.shadows); }, nullptr},
      {{"shadow_darkening", "0..1", "", "the background under the shadow multiplied by this"},
       [](const RenderOptions& o) { return FormatDouble(o.shadow_darkening); },
       nullptr},
  };
  return s;
}

}  // namespace

const std::vector<RenderSettingInfo>& ListRenderSettings() {
  static const std::vector<RenderSettingInfo> list = [] {
    std::vector<RenderSettingInfo> l;
    for (const Setting& s : Settings()) l.push_back(s.info);
    return l;
  }();
  return list;
}

std::string RenderSettingHelp(const std::string& name) {
  std::string known;
  for (const Setting& s : Settings()) {
    if (s.info.name == name) return s.info.description + " [" + s.info.values + "]";
    known += (known.empty() ? "" : ", ") + s.info.name;
  }
  throw Error("render: no setting '" + name + "' (known: " + known + ")");
}

const std::vector<WeightingInfo>& ListWeightings() {
  static const std::vector<WeightingInfo> w = {
      {Weighting::kPaper, "paper", "the paper's 1 / (1 - cos theta), the n largest"},
      {Weighting::kUlr, "ulr", "unstructured lumigraph: the n smallest angles, (1 - theta / theta_(n+1)) / theta"},
  };
  return w;
}

std::string WeightingHelp() {
  std::string h;
  for (const WeightingInfo& w : ListWeightings()) h += (h.empty() ? "" : "; ") + w.name + ": " + w.description;
  return h;
}

const char* WeightingName(Weighting w) {
  for (const WeightingInfo& i : ListWeightings())
    if (i.weighting == w) return i.name.c_str();
  throw Error("render: a weighting without a name");
}

Weighting ParseWeighting(const std::string& name) {
  std::string known;
  for (const WeightingInfo& i : ListWeightings()) {
    if (i.name == name) return i.weighting;
    known += (known.empty() ? "" : ", ") + i.name;
  }
  throw Error("weighting '" + name + "' is not one of " + known);
}

const std::vector<RenderMethodInfo>& ListRenderMethods() {
  static const std::vector<RenderMethodInfo> m = {
      {"voxel", "figure 5 (a): the coloured voxel model's exposed faces, one colour each"},
      {"textured_mesh", "figure 5 (b): the mesh textured from the reference frame's most frontal camera per face"},
      {"n1", "the paper's blend with n = 1"},
      {"n5", "the paper's blend with n = 5 (the default)"},
      {"n9", "the paper's blend with n = 9"},
      {"ulr_n5", "unstructured lumigraph weights, n = 5"},
      {"superres", "the super-resolved albedo (SuperResTexture) rendered with the mesh"},
  };
  return m;
}

std::vector<std::pair<std::string, std::string>> UsedRenderSettings(const RenderOptions& o) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const Setting& s : Settings()) out.emplace_back(s.info.name, (s.used ? s.used : s.asked)(o));
  return out;
}

std::vector<std::pair<std::string, std::string>> RequestedRenderSettings(const RenderOptions& o) {
  static const RenderOptions defaults;
  std::vector<std::pair<std::string, std::string>> out;
  for (const Setting& s : Settings()) {
    const std::string v = s.asked(o);
    if (v != s.asked(defaults)) out.emplace_back(s.info.name, v);
  }
  return out;
}

}  // namespace mmt::ibr
