// mmt rig generate | info

#include <cmath>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/capture/rig.h"
#include "mmt/core/error.h"
#include "mmt/core/report.h"

namespace mmt::cli {
namespace {

struct RigArgs {
  capture::RigGeneratorOptions gen;
  std::vector<double> look_at = {0.0, 0.0, 0.95};
  std::string out, input, json;
};

void RunGenerate(RigArgs& a) {
  if (a.look_at.size() != 3) throw Error("--look-at: expected three numbers x y z");
  a.gen.look_at = Eigen::Vector3d(a.look_at[0], a.look_at[1], a.look_at[2]);
  const capture::Rig rig = capture::GenerateRig(a.gen);
  capture::WriteRig(rig, a.out);
  std::printf("%d cameras at %dx%d on a %.3g m circle, %.3g m high, f = %.4g px\n", rig.size(), a.gen.width,
              a.gen.height, a.gen.radius_m, a.gen.height_m, a.gen.focal_px);
  Wrote(a.out);
}

void RunInfo(const RigArgs& a) {
  const capture::Rig rig = capture::ReadRig(a.input);
  std::printf("%s: %d cameras\n", a.input.c_str(), rig.size());
  for (const std::string& n : rig.notes) std::printf("note: %s\n", n.c_str());
  std::printf("%-8s %9s %9s %9s %9s %9s %9s %7s %s\n", "name", "x", "y", "z", "fx", "fy", "hfov_deg", "distort", "size");
  for (const auto& c : rig.cameras) {
    const Eigen::Vector3d o = c.CenterInWorld();
    const double hfov = 2.0 * std::atan(0.5 * c.width / c.fx) * 180.0 / M_PI;
    std::printf("%-8s %9.4f %9.4f %9.4f %9.2f %9.2f %9.2f %7s %dx%d\n", c.name.c_str(), o.x(), o.y(), o.z(), c.fx, c.fy,
                hfov, c.HasDistortion() ? "yes" : "no", c.width, c.height);
  }
  if (!a.json.empty()) {
    BenchReport r;
    r.stage = "rig_info";
    r.scene = a.input;
    r.SetConfig("file", a.input);
    r.SetMetric("cameras", rig.size());
    WriteJson(r, a.json);
    Wrote(a.json);
  }
}

}  // namespace

void AddRigCommands(CLI::App& app) {
  auto* rig = app.add_subcommand("rig", "Camera rigs: generate the studio, inspect a rig file");
  rig->require_subcommand(1);
  auto a = std::make_shared<RigArgs>();
  auto* gen = rig->add_subcommand("generate", "K cameras evenly spaced on the perimeter of the capture area");
  gen->add_option("--out", a->out, "rig file to write (OpenCV FileStorage YAML)")->required();
  gen->add_option("--cameras", a->gen.num_cameras, "number of cameras K")->check(Bounded(1, 1000))->capture_default_str();
  gen->add_option("--radius", a->gen.radius_m, "radius of the camera circle, m")->check(Bounded(0.01, 1000))->capture_default_str();
  gen->add_option("--height", a->gen.height_m, "height of the camera centres, m")->check(Bounded(-1000, 1000))->capture_default_str();
  gen->add_option("--look-at", a->look_at, "point every camera looks at, m (x y z)")->check(Bounded(-10000, 10000))->expected(3);
  gen->add_option("--focal", a->gen.focal_px, "focal length, pixels")->check(Bounded(1, 1000000))->capture_default_str();
  gen->add_option("--width", a->gen.width, "image width, pixels")->check(Bounded(16, 16384))->capture_default_str();
  gen->add_option("--image-height", a->gen.height, "image height, pixels")->check(Bounded(16, 16384))->capture_default_str();
  gen->add_option("--first-azimuth", a->gen.first_azimuth_deg, "azimuth of camera 0, degrees")->check(Bounded(-360, 360))->capture_default_str();
  gen->callback([a] { RunGenerate(*a); });

  auto* info = rig->add_subcommand("info", "Print the cameras of a rig file");
  info->add_option("FILE", a->input, "rig file")->required();
  info->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  info->callback([a] { RunInfo(*a); });
}

}  // namespace mmt::cli
