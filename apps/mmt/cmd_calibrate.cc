// mmt calibrate intrinsics | rig: one camera's lens from images of a calibration board; a rig's poses
// from a board seen by several cameras and/or points of known coordinates.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands.h"
#include "mmt/calib/intrinsics.h"
#include "mmt/calib/rig_calibration.h"
#include "mmt/calib/rig_import.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/png.h"
#include "mmt/capture/rig.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/progress.h"
#include "mmt/core/report.h"
#include "mmt/core/text.h"

namespace mmt::cli {
namespace {

namespace fs = std::filesystem;

struct IntrinsicsArgs {
  std::string images, board, out, json, coverage, name, distortion = "k1k2p1p2k3";
  calib::IntrinsicsOptions options;
};

void RunIntrinsics(IntrinsicsArgs& a) {
  a.options.board = calib::ParseBoardSpec(a.board);
  a.options.model = calib::ParseDistortionModel(a.distortion);
  const std::vector<fs::path> files = calib::GlobFiles(a.images);
  const calib::IntrinsicsResult r = calib::CalibrateIntrinsicsFromFiles(files, a.options);
  std::printf("%-40s %8s  %s\n", "image", "RMS px", "");
  for (const calib::CalibrationImage& im : r.images) {
    const std::string name = fs::path(im.name).filename().string();
    if (im.used)
      std::printf("%-40s %8.3f  used, %zu corners\n", name.c_str(), im.rms_px, im.corners.size());
    else
      std::printf("%-40s %8s  dropped: %s\n", name.c_str(), "", im.reason.c_str());
  }
  const capture::Camera& c = r.camera;
  std::printf("intrinsics (%s, %d of %zu images, %.3f px RMS, coverage %.0f %% of the view):\n", calib::DistortionModelName(a.options.model),
              r.images_used, r.images.size(), r.rms_px, 100 * r.coverage);
  std::printf("  fx %.3f +- %.3f  fy %.3f +- %.3f  cx %.3f +- %.3f  cy %.3f +- %.3f px\n", c.fx, r.std_dev[0], c.fy, r.std_dev[1], c.cx, r.std_dev[2],
              c.cy, r.std_dev[3]);
  const char* names[] = {"k1", "k2", "p1", "p2", "k3"};
  std::printf("  distortion");
  for (size_t i = 4; i < r.std_dev.size(); ++i) std::printf("  %s %.5f +- %.5f", names[i - 4], c.distortion[i - 4], r.std_dev[i]);
  std::printf("\n");
  capture::Rig rig;
  rig.cameras.push_back(c);
  rig.cameras[0].name = a.name.empty() ? fs::path(a.out).stem().string() : a.name;
  capture::WriteRig(rig, a.out);
  Wrote(a.out);
  const fs::path coverage = a.coverage.empty() ? fs::path(fs::path(a.out).replace_extension().string() + "_coverage.png") : fs::path(a.coverage);
  const Image8 pic = calib::CoverageImage(r);
  capture::WritePng(coverage, pic.width, pic.height, 3, pic.data.data());
  Wrote(coverage.string());
  if (!a.json.empty()) {
    BenchReport rep;
    rep.stage = "calibrate_intrinsics";
    rep.scene = a.images;
    rep.SetConfig("board", a.options.board.Text());
    rep.SetConfig("distortion", std::string(calib::DistortionModelName(a.options.model)));
    rep.SetConfig("outlier_factor", a.options.outlier_factor);
    rep.SetMetric("rms_px", r.rms_px);
    rep.SetMetric("images_used", r.images_used);
    rep.SetMetric("images", static_cast<double>(r.images.size()));
    rep.SetMetric("coverage", r.coverage);
    rep.SetMetric("fx", c.fx);
    rep.SetMetric("fy", c.fy);
    rep.SetMetric("cx", c.cx);
    rep.SetMetric("cy", c.cy);
    const char* std_names[] = {"fx_std", "fy_std", "cx_std", "cy_std"};
    for (int i = 0; i < 4; ++i) rep.SetMetric(std_names[i], r.std_dev[i]);
    for (int i = 0; i < 5; ++i) rep.SetMetric(names[i], c.distortion[i]);
    for (size_t i = 4; i < r.std_dev.size(); ++i) rep.SetMetric(std::string(names[i - 4]) + "_std", r.std_dev[i]);
    for (const calib::CalibrationImage& im : r.images)
      if (im.used || im.rms_px > 0) rep.SetMetric("rms_px." + fs::path(im.name).stem().string(), im.rms_px);
    rep.SetTiming("detect", r.ms_detect);
    rep.SetTiming("calibrate", r.ms_calibrate);
    WriteJson(rep, a.json);
    Wrote(a.json);
  }
}

struct RigArgs {
  std::vector<std::string> cameras;
  std::string out, board, board_images, points, floor_board, json;
  calib::RigCalibrationOptions options;
  int threads = 0;
};

void RunRig(RigArgs& a) {
  const capture::Rig cams = ReadCameraFiles(a.cameras);
  std::optional<calib::BoardObservations> boards;
  std::optional<calib::PointObservations> points;
  if (a.board_images.empty() && a.points.empty()) throw Error("calibrate rig: give --board-images (with --board) and/or --points");
  if (!a.floor_board.empty() && a.board_images.empty()) throw Error("--floor-board: needs --board-images");
  if (!a.floor_board.empty() && a.options.floor_view < 0)
    throw Error("--floor-board: needs --floor-view, the image (0-based) where it lies on the floor");
  std::optional<calib::BoardSpec> floor_board;
  if (!a.floor_board.empty()) floor_board = calib::ParseBoardSpec(a.floor_board);
  std::vector<calib::BoardDetection> floor_found(cams.size());  // --floor-board in the floor view, per camera
  if (!a.board_images.empty()) {
    if (a.board.empty()) throw Error("--board-images: needs --board (the board in the images)");
    boards.emplace();
    boards->board = calib::ParseBoardSpec(a.board);
    std::vector<std::vector<fs::path>> files(cams.size());
    for (int k = 0; k < cams.size(); ++k) {
      const std::string pattern = calib::CameraPattern(a.board_images, cams[k].name, k);
      if (pattern == a.board_images && cams.size() > 1)
        throw Error("--board-images: '" + a.board_images + "' names the same images for every camera (put {camera} or NN in it)");
      files[k] = calib::GlobFiles(pattern);
      if (files[k].size() != files[0].size())
        throw Error("--board-images: " + std::to_string(files[k].size()) + " images for " + cams[k].name + ", " + std::to_string(files[0].size()) +
                    " for " + cams[0].name + ": synchronised views are matched by their order, so every camera needs as many");
    }
    const int nv = static_cast<int>(files[0].size());
    const int floor_view = floor_board ? a.options.floor_view : -1;
    if (floor_view >= nv) throw Error("--floor-view: " + std::to_string(floor_view) + ", but there are " + std::to_string(nv) + " images a camera");
    for (const fs::path& f : files[0]) boards->view_names.push_back(f.stem().string());
    boards->detections.assign(cams.size(), std::vector<calib::BoardDetection>(nv));
    Progress progress("board detection", cams.size() * nv);
    ParallelFor(
        cams.size() * nv,
        [&](int i) {
          const int k = i / nv, v = i % nv;
          const Image8 im = capture::ReadColorImage(files[k][v]);
          if (im.width != cams[k].width || im.height != cams[k].height)
            throw InputError(files[k][v].string(), 0, "",
                             "is " + std::to_string(im.width) + "x" + std::to_string(im.height) + ", camera " + cams[k].name + " " +
                                 std::to_string(cams[k].width) + "x" + std::to_string(cams[k].height));
          // The floor view of a --floor-board shows that board instead: it leaves the carried board's views.
          if (v == floor_view) {
            floor_found[k] = calib::DetectBoard(im, *floor_board);
            boards->detections[k][v].reason = "the floor board's view";
          } else {
            boards->detections[k][v] = calib::DetectBoard(im, boards->board);
          }
          progress.Advance();
        },
        a.threads);
    progress.Finish();
    for (int k = 0; k < cams.size(); ++k) {
      int n = 0;
      for (int v = 0; v < nv; ++v) n += boards->detections[k][v].found();
      std::printf("%s: board found in %d of %d images\n", cams[k].name.c_str(), n, nv);
      if (floor_board)
        std::printf("%s: floor board %s in %s\n", cams[k].name.c_str(),
                    floor_found[k].found() ? "found" : ("not found (" + floor_found[k].reason + ")").c_str(), files[k][floor_view].string().c_str());
    }
  }
  if (!a.points.empty()) points = calib::ReadPointObservations(a.points);
  if (floor_board) {
    // Its corners become points of known world coordinates, beside any --points.
    std::vector<std::string> names;
    for (const capture::Camera& c : cams.cameras) names.push_back(c.name);
    const calib::PointObservations floor = calib::FloorBoardPoints(*floor_board, names, floor_found);
    if (floor.pixels.empty())
      throw Error("--floor-board: " + floor_board->Text() + " found by no camera in view " + std::to_string(a.options.floor_view));
    if (!points) points.emplace();
    for (const auto& [name, x] : floor.points) points->points[name] = x;
    for (const auto& [camera, pixels] : floor.pixels)
      for (const auto& [name, uv] : pixels) points->pixels[camera][name] = uv;
  }
  const calib::RigCalibrationResult r = calib::CalibrateRig(cams, boards ? &*boards : nullptr, points ? &*points : nullptr, a.options);
  for (const std::string& n : r.notes) std::printf("note: %s\n", n.c_str());
  std::printf("%-10s %6s %9s %9s %10s %10s %10s %10s %10s %10s\n", "camera", "obs", "PnP px", "BA px", "rx_std_deg", "ry_std_deg", "rz_std_deg",
              "x_std_mm", "y_std_mm", "z_std_mm");
  for (int k = 0; k < cams.size(); ++k) {
    const std::string& n = cams[k].name;
    const calib::CameraUncertainty& u = r.uncertainty[k];
    std::printf("%-10s %6d %9.3f %9.3f %10.4f %10.4f %10.4f %10.2f %10.2f %10.2f\n", n.c_str(), r.observations.at(n), r.rms_pnp_px.at(n),
                r.rms_px.at(n), u.rotation_deg(0), u.rotation_deg(1), u.rotation_deg(2), u.centre_mm(0), u.centre_mm(1), u.centre_mm(2));
  }
  std::printf("all cameras: %.3f px RMS after the bundle adjustment%s\n", r.rms_all_px, a.options.refine_intrinsics ? " (intrinsics refined)" : "");
  if (points) {
    const calib::ReprojectionCheck check = calib::CheckReprojection(r.rig, *points);
    if (check.residuals.size() <= 60)
      for (const calib::PointResidual& p : check.residuals) std::printf("  %s %s: %.2f px\n", p.camera.c_str(), p.point.c_str(), p.error_px);
    for (const auto& [camera, rms] : check.rms_px) std::printf("  %s: the points %.3f px RMS\n", camera.c_str(), rms);
  }
  capture::WriteRig(r.rig, a.out);
  Wrote(a.out);
  // What posed the cameras, in the world, for mmt view: the points and every used view's corners.
  calib::PointObservations targets;
  if (points) targets.points = points->points;
  if (boards) {
    const std::vector<Eigen::Vector3d> corners = boards->board.Corners();
    for (size_t v = 0; v < r.view_used.size(); ++v)
      if (r.view_used[v])
        for (size_t i = 0; i < corners.size(); ++i)
          targets.points["board" + std::to_string(v) + "." + std::to_string(i)] = r.world_from_board[v] * corners[i];
  }
  const fs::path targets_file = fs::path(a.out).replace_extension().string() + "_targets.yaml";
  calib::WritePointObservations(targets, targets_file);
  Wrote(targets_file.string());
  if (!a.json.empty()) {
    BenchReport rep;
    rep.stage = "calibrate_rig";
    rep.scene = a.board_images.empty() ? a.points : a.board_images;
    rep.SetConfig("board", boards ? boards->board.Text() : std::string());
    rep.SetConfig("points", a.points);
    rep.SetConfig("refine_intrinsics", a.options.refine_intrinsics ? 1.0 : 0.0);
    rep.SetMetric("cameras", cams.size());
    rep.SetMetric("rms_px", r.rms_all_px);
    int used = 0;
    for (bool u : r.view_used) used += u;
    rep.SetMetric("views_used", used);
    for (int k = 0; k < cams.size(); ++k) {
      const std::string& n = cams[k].name;
      const calib::CameraUncertainty& u = r.uncertainty[k];
      rep.SetMetric("rms_px." + n, r.rms_px.at(n));
      rep.SetMetric("rms_pnp_px." + n, r.rms_pnp_px.at(n));
      rep.SetMetric("rot_std_deg." + n, u.rotation_deg.norm());
      rep.SetMetric("pos_std_mm." + n, u.centre_mm.norm());
    }
    rep.SetTiming("pnp", r.ms_pnp);
    rep.SetTiming("adjust", r.ms_adjust);
    rep.SetTiming("covariance", r.ms_covariance);
    WriteJson(rep, a.json);
    Wrote(a.json);
  }
}

}  // namespace

void AddCalibrateCommands(CLI::App& app) {
  auto* cal =
      app.add_subcommand("calibrate", "Camera calibration: one camera's intrinsics from board images, a rig's poses from boards or known points");
  cal->require_subcommand(1);
  auto a = std::make_shared<IntrinsicsArgs>();
  auto* in =
      cal->add_subcommand("intrinsics", "A camera's focal lengths, principal point and distortion from images of a checkerboard or ChArUco board");
  in->add_option("--images", a->images, "the board's images, a quoted shell pattern: 'DIR/*.jpg'")->required();
  in->add_option("--board", a->board,
                 "checkerboard:COLSxROWS:SQUARE (inner corners, e.g. checkerboard:4x7:60mm) or charuco:COLSxROWS:SQUARE:MARKER:DICT "
                 "(squares, e.g. charuco:5x7:40mm:30mm:DICT_4X4_50)")
      ->required();
  in->add_option("--out", a->out, "the camera (a one-camera rig file, OpenCV FileStorage YAML, its pose the identity)")->required();
  in->add_option("--distortion", a->distortion, "distortion model: k1k2, k1k2p1p2 or k1k2p1p2k3")->capture_default_str();
  in->add_option("--name", a->name, "the camera's name in the file (default: --out's stem)");
  in->add_option("--coverage", a->coverage, "where the corners fell, PNG (default: <out stem>_coverage.png)");
  in->add_option("--outlier-factor", a->options.outlier_factor, "an image whose RMS error exceeds this times the median's is dropped")
      ->capture_default_str()
      ->check(Bounded(1.5, 100));
  in->add_option("--threads", a->options.threads, "worker threads (0: all)")->capture_default_str()->check(Bounded(0, 256));
  in->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  in->callback([a] { RunIntrinsics(*a); });

  auto r = std::make_shared<RigArgs>();
  auto* rig = cal->add_subcommand(
      "rig", "The cameras' poses (and optionally their intrinsics) from a board seen by several cameras and/or points of known coordinates");
  rig->add_option("--cameras", r->cameras, "the cameras' intrinsics, comma-separated rig files (mmt calibrate intrinsics writes one per camera)")
      ->required()
      ->delimiter(',');
  rig->add_option("--out", r->out, "the rig file to write (and <stem>_targets.yaml: the points and board corners that posed it, for mmt view)")
      ->required();
  rig->add_option("--board-images", r->board_images,
                  "synchronised board images, a quoted pattern with {camera} (the camera's name) or NN (its number, 01...): 'camNN/*.png'; "
                  "the i-th image of every camera is one moment");
  rig->add_option("--board", r->board, "the board in --board-images (as for calibrate intrinsics)");
  rig->add_option("--floor-board", r->floor_board,
                  "another board, lying on the floor in --floor-view's images, that fixes the world (a coarse one where --board is too fine to "
                  "be found lying there); its corners become known points");
  rig->add_option("--points", r->points, "points of known world coordinates and their pixels per camera (points.yaml: docs/formats.md)");
  rig->add_flag("--refine-intrinsics", r->options.refine_intrinsics, "refine fx fy cx cy and the distortion with the poses");
  rig->add_option("--floor-view", r->options.floor_view,
                  "board only: the view (0-based) whose board lies on the floor and fixes the world (default: the one most cameras saw)")
      ->check(Bounded(-1, 1000000));
  rig->add_option("--huber", r->options.huber_px, "robust loss scale, pixels (0: least squares)")->capture_default_str()->check(Bounded(0, 1000));
  rig->add_option("--threads", r->threads, "worker threads for detection (0: all)")->capture_default_str()->check(Bounded(0, 256));
  rig->add_option("--json", r->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  rig->callback([r] { RunRig(*r); });
}

}  // namespace mmt::cli
