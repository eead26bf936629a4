// mmt rig generate | info | import | export | compare | check

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "commands.h"
#include "mmt/calib/draw.h"
#include "mmt/calib/intrinsics.h"
#include "mmt/calib/rig_import.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/png.h"
#include "mmt/capture/rig.h"
#include "mmt/core/error.h"
#include "mmt/core/report.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"

namespace mmt::cli {
namespace {

struct RigArgs {
  capture::RigGeneratorOptions gen;
  std::vector<double> look_at = {0.0, 0.0, 0.95};
  std::string out, input, json;
  // import / export
  std::string format, points, image_size, other, images, picture;
  int tile_height = 480;
  std::vector<std::string> files;
  double metres_per_unit = 0;
  bool no_check = false;
};

// Known points reprojected through a rig: a line per point and per camera, and the problems found.
calib::ReprojectionCheck PrintReprojection(const capture::Rig& rig, const calib::PointObservations& obs) {
  const calib::ReprojectionCheck check = calib::CheckReprojection(rig, obs);
  std::printf("%-10s %-10s %9s %9s %9s %9s %8s\n", "camera", "point", "u", "v", "u_proj", "v_proj", "err_px");
  for (const calib::PointResidual& r : check.residuals)
    std::printf("%-10s %-10s %9.2f %9.2f %9.2f %9.2f %8.2f\n", r.camera.c_str(), r.point.c_str(), r.observed.x(), r.observed.y(), r.projected.x(),
                r.projected.y(), r.error_px);
  for (const auto& [cam, rms] : check.rms_px) std::printf("%s: %.2f px RMS over its points\n", cam.c_str(), rms);
  std::printf("all cameras: %.2f px RMS (with every transform inverted: %.1f px)\n", check.rms_all_px, check.rms_inverted_px);
  return check;
}

// The checks an imported rig must pass: the cameras look at a common volume, and (with --points) the
// known points reproject, and better as read than with every transform inverted.
void CheckImported(const capture::Rig& rig, const RigArgs& a) {
  std::vector<std::string> problems = calib::CheckRigGeometry(rig);
  if (!a.points.empty()) {
    const calib::ReprojectionCheck check = PrintReprojection(rig, calib::ReadPointObservations(a.points));
    problems.insert(problems.end(), check.problems.begin(), check.problems.end());
  }
  if (problems.empty()) return;
  std::string msg = a.files.empty() ? std::string("rig") : a.files[0];
  msg += ": the imported rig fails its checks";
  for (const std::string& p : problems) msg += "\n  " + p;
  if (a.no_check) {
    std::fprintf(stderr, "warning: %s\n", msg.c_str());
    return;
  }
  throw Error(msg + "\n(--no-check writes it all the same)");
}

// mmt rig check: a rig against points of known coordinates, with a picture of each camera's image.
void RunCheck(const RigArgs& a) {
  const capture::Rig rig = capture::ReadRig(a.input);
  const calib::PointObservations obs = calib::ReadPointObservations(a.points);
  const calib::ReprojectionCheck check = PrintReprojection(rig, obs);
  for (const std::string& p : check.problems) std::printf("problem: %s\n", p.c_str());
  if (!a.picture.empty()) {
    if (a.images.empty()) throw Error("--picture: needs --images (each camera's image: a pattern with {camera})");
    std::vector<Image8> images;
    std::vector<std::string> names;
    std::vector<std::vector<Eigen::Vector2d>> extra;
    std::optional<capture::Rig> other;
    if (!a.other.empty()) other = capture::ReadRig(a.other);
    for (int k = 0; k < rig.size(); ++k) {
      const capture::Camera& c = rig[k];
      if (!obs.pixels.count(c.name)) continue;
      images.push_back(capture::ReadColorImage(calib::CameraPattern(a.images, c.name, k)));
      names.push_back(c.name);
      std::vector<Eigen::Vector2d> px;
      if (other)
        for (const capture::Camera& oc : other->cameras)
          if (oc.name == c.name)
            for (const auto& [point, uv] : obs.pixels.at(c.name)) {
              Eigen::Vector2d q;
              if (oc.Project(obs.points.at(point), &q)) px.push_back(q);
            }
      extra.push_back(px);
    }
    if (images.empty()) throw Error(a.points + ": none of the rig's cameras sees a point: nothing to draw");
    const Image8 pic = calib::ReprojectionMosaic(images, names, check, a.tile_height, other ? extra : std::vector<std::vector<Eigen::Vector2d>>{},
                                                 other ? "projected through " + a.other : "");
    capture::WritePng(a.picture, pic.width, pic.height, 3, pic.data.data());
    Wrote(a.picture);
  }
  if (!a.json.empty()) {
    BenchReport rep;
    rep.stage = "rig_check";
    rep.scene = a.input;
    rep.SetConfig("points", a.points);
    rep.SetMetric("rms_px", check.rms_all_px);
    rep.SetMetric("rms_inverted_px", check.rms_inverted_px);
    for (const auto& [cam, rms] : check.rms_px) rep.SetMetric("rms_px." + cam, rms);
    for (const calib::PointResidual& r : check.residuals) rep.SetMetric("err_px." + r.camera + "." + r.point, r.error_px);
    WriteJson(rep, a.json);
    Wrote(a.json);
  }
}

void RunImport(RigArgs& a) {
  calib::RigImportOptions options;
  options.metres_per_unit = a.metres_per_unit;
  if (!a.image_size.empty()) {
    int w = 0, h = 0;
    char x = 0;
    if (std::sscanf(a.image_size.c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 1 || h < 1 || w > capture::kMaxImageSide ||
        h > capture::kMaxImageSide)
      throw Error("--image-size: \"" + a.image_size + "\" is not WIDTHxHEIGHT in pixels");
    options.image_width = w;
    options.image_height = h;
  }
  const calib::RigFormat format = calib::ParseRigFormat(a.format);
  std::vector<std::filesystem::path> files(a.files.begin(), a.files.end());
  const capture::Rig rig = calib::ImportRig(format, files, options);
  for (const std::string& n : rig.notes) std::printf("note: %s\n", n.c_str());
  std::printf("%s: %d cameras (%s)\n", a.files[0].c_str(), rig.size(), calib::RigFormatName(format));
  for (const auto& c : rig.cameras) {
    const Eigen::Vector3d o = c.CenterInWorld();
    std::printf("  %-10s %dx%d  f %.2f %.2f  c %.2f %.2f  centre %.4f %.4f %.4f m\n", c.name.c_str(), c.width, c.height, c.fx, c.fy, c.cx, c.cy,
                o.x(), o.y(), o.z());
  }
  CheckImported(rig, a);
  capture::WriteRig(rig, a.out);
  Wrote(a.out);
}

// Two calibrations of the same cameras side by side: intrinsics, what the lens does at the image's
// corners, where B puts what A sees at each corner, and (when both are posed) the poses.
void RunCompare(const RigArgs& a) {
  auto files = [](const std::string& list) {
    std::vector<std::string> out;
    for (const std::string_view f : SplitFields(list, ',')) out.emplace_back(f);
    return out;
  };
  const capture::Rig ra = ReadCameraFiles(files(a.input)), rb = ReadCameraFiles(files(a.other));
  BenchReport rep;
  rep.stage = "rig_compare";
  rep.scene = a.input + " vs " + a.other;
  std::printf("%-8s %8s %8s %8s %8s %10s %10s %10s %9s %9s\n", "camera", "dfx_px", "dfy_px", "dcx_px", "dcy_px", "lensA_px", "lensB_px", "corner_px",
              "rot_deg", "centre_mm");
  int matched = 0;
  for (const capture::Camera& ca : ra.cameras) {
    const capture::Camera* found = nullptr;
    for (const capture::Camera& c : rb.cameras) found = c.name == ca.name ? &c : found;
    if (!found) continue;
    const capture::Camera& cb = *found;
    if (ca.width != cb.width || ca.height != cb.height)
      throw Error("rig compare: " + ca.name + " is " + std::to_string(ca.width) + "x" + std::to_string(ca.height) + " in one and " +
                  std::to_string(cb.width) + "x" + std::to_string(cb.height) + " in the other");
    ++matched;
    // At each image corner: how far the lens moves it (undistorted against distorted), and how far B
    // puts the ray A sees there (intrinsics only: the pose left out).
    double lens_a = 0, lens_b = 0, corner = 0;
    for (const Eigen::Vector2d& p :
         {Eigen::Vector2d(0, 0), Eigen::Vector2d(ca.width - 1, 0), Eigen::Vector2d(0, ca.height - 1), Eigen::Vector2d(ca.width - 1, ca.height - 1)}) {
      const Eigen::Vector2d na = ca.Undistort(ca.DistortedOf(p)), nb = cb.Undistort(cb.DistortedOf(p));
      lens_a = std::max(lens_a, (ca.PixelOf(na) - p).norm());
      lens_b = std::max(lens_b, (cb.PixelOf(nb) - p).norm());
      corner = std::max(corner, (cb.PixelOf(cb.Distort(na)) - p).norm());
    }
    // Poses only when both files give one (a camera file of mmt calibrate intrinsics has none).
    auto posed = [](const capture::Camera& c) { return !c.cam_from_world.rotation.isIdentity(0) || !c.cam_from_world.translation.isZero(0); };
    const bool both = posed(ca) && posed(cb);
    const double rot = both ? RotationAngleBetween(ca.cam_from_world.rotation, cb.cam_from_world.rotation) * 180 / M_PI : NAN;
    const double centre = both ? 1000 * (ca.CenterInWorld() - cb.CenterInWorld()).norm() : NAN;
    std::printf("%-8s %8.2f %8.2f %8.2f %8.2f %10.2f %10.2f %10.2f %9.3f %9.1f\n", ca.name.c_str(), ca.fx - cb.fx, ca.fy - cb.fy, ca.cx - cb.cx,
                ca.cy - cb.cy, lens_a, lens_b, corner, rot, centre);
    const std::string& n = ca.name;
    rep.SetMetric("dfx_px." + n, ca.fx - cb.fx);
    rep.SetMetric("dfy_px." + n, ca.fy - cb.fy);
    rep.SetMetric("dcx_px." + n, ca.cx - cb.cx);
    rep.SetMetric("dcy_px." + n, ca.cy - cb.cy);
    rep.SetMetric("lens_a_corner_px." + n, lens_a);
    rep.SetMetric("lens_b_corner_px." + n, lens_b);
    rep.SetMetric("corner_px." + n, corner);
    if (both) {
      rep.SetMetric("rot_deg." + n, rot);
      rep.SetMetric("centre_mm." + n, centre);
    }
  }
  if (matched == 0) throw Error("rig compare: no camera name is in both (" + a.input + ", " + a.other + ")");
  std::printf("lensA/B: the most the lens moves an image corner; corner: the most B misplaces what A sees at a corner (intrinsics only)\n");
  if (!a.json.empty()) {
    WriteJson(rep, a.json);
    Wrote(a.json);
  }
}

void RunExport(const RigArgs& a) {
  const capture::Rig rig = capture::ReadRig(a.input);
  for (const std::filesystem::path& f : calib::ExportRig(rig, calib::ParseRigFormat(a.format), a.out)) Wrote(f.string());
}

void RunGenerate(RigArgs& a) {
  if (a.look_at.size() != 3) throw Error("--look-at: expected three numbers x y z");
  a.gen.look_at = Eigen::Vector3d(a.look_at[0], a.look_at[1], a.look_at[2]);
  const capture::Rig rig = capture::GenerateRig(a.gen);
  capture::WriteRig(rig, a.out);
  std::printf("%d cameras at %dx%d on a %.3g m circle, %.3g m high, f = %.4g px\n", rig.size(), a.gen.width, a.gen.height, a.gen.radius_m,
              a.gen.height_m, a.gen.focal_px);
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
    std::printf("%-8s %9.4f %9.4f %9.4f %9.2f %9.2f %9.2f %7s %dx%d\n", c.name.c_str(), o.x(), o.y(), o.z(), c.fx, c.fy, hfov,
                c.HasDistortion() ? "yes" : "no", c.width, c.height);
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

capture::Rig ReadCameraFiles(const std::vector<std::string>& files) {
  capture::Rig rig;
  for (const std::string& f : files) {
    const capture::Rig r = capture::ReadRig(f);
    for (const std::string& n : r.notes) std::printf("note: %s\n", n.c_str());
    rig.cameras.insert(rig.cameras.end(), r.cameras.begin(), r.cameras.end());
  }
  rig.Check();
  return rig;
}

void AddRigCommands(CLI::App& app) {
  auto* rig = app.add_subcommand("rig", "Camera rigs: generate the studio, inspect a rig file, import and export other tools' calibrations");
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

  auto* imp = rig->add_subcommand("import", "A calibration from another tool as an mmt rig, checked (conventions: docs/formats.md)");
  imp->add_option("--from", a->format,
                  "the tool: qualisys (.qca XML), pose2sim (Calib.toml), anipose (calibration.toml), colmap (cameras.txt images.txt), "
                  "easymocap (intri.yml extri.yml)")
      ->required();
  imp->add_option("FILE", a->files, "the calibration's file(s), or for colmap and easymocap the folder holding them")->required();
  imp->add_option("--out", a->out, "rig file to write")->required();
  imp->add_option("--units", a->metres_per_unit, "metres per length unit of the file (default: the format's: qualisys, anipose 0.001; others 1)")
      ->check(Bounded(1e-9, 1e9));
  imp->add_option("--image-size", a->image_size, "WIDTHxHEIGHT when the file does not say (easymocap without H_/W_)");
  imp->add_option("--points", a->points, "points of known coordinates and their pixels (points.yaml): reprojected through the rig, per point");
  imp->add_flag("--no-check", a->no_check, "write the rig even when its checks fail (reported as a warning)");
  imp->callback([a] { RunImport(*a); });

  auto* chk = rig->add_subcommand("check", "A rig against points of known coordinates (points.yaml): the error per point, and a picture");
  chk->add_option("FILE", a->input, "rig file")->required();
  chk->add_option("--points", a->points, "points of known world coordinates and their pixels (docs/formats.md)")->required();
  chk->add_option("--images", a->images, "each camera's image, a pattern with {camera}: 'floor/{camera}_ext.png'");
  chk->add_option("--picture", a->picture, "PNG of every camera's image with its points observed (green) and projected (red)");
  chk->add_option("--compare", a->other, "another rig whose projections are drawn too (blue)");
  chk->add_option("--tile-height", a->tile_height, "height of each camera's image in the picture, pixels")
      ->capture_default_str()
      ->check(Bounded(64, 4096));
  chk->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  chk->callback([a] { RunCheck(*a); });

  auto* cmp =
      rig->add_subcommand("compare", "Two calibrations of the same cameras side by side (matched by name): intrinsics, lens at the corners, poses");
  cmp->add_option("A", a->input, "rig file(s), comma-separated")->required();
  cmp->add_option("B", a->other, "rig file(s), comma-separated")->required();
  cmp->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  cmp->callback([a] { RunCompare(*a); });

  auto* exp = rig->add_subcommand("export", "An mmt rig in another tool's format");
  exp->add_option("FILE", a->input, "rig file")->required();
  exp->add_option("--to", a->format, "qualisys, pose2sim, anipose (one file) or colmap, easymocap (a folder)")->required();
  exp->add_option("--out", a->out, "file or folder to write")->required();
  exp->callback([a] { RunExport(*a); });
}

}  // namespace mmt::cli
