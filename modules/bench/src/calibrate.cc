#include "mmt/bench/calibrate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <sstream>

#include "mmt/bench/common.h"
#include "mmt/calib/board.h"
#include "mmt/calib/intrinsics.h"
#include "mmt/calib/rig_calibration.h"
#include "mmt/capture/png.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/progress.h"
#include "mmt/core/rotation.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/synth/effects.h"

namespace mmt::bench {
namespace {

namespace fs = std::filesystem;
using capture::Camera;

const synth::SequenceSpec& BoardSequence(const synth::Scene& scene) {
  for (const synth::SequenceSpec& s : scene.sequences)
    if (s.type == "board") return s;
  throw InputError(scene.path.string(), 0, "sequences",
                   "no sequence of type board (the calibration board: {name: board, type: board, frames: 80, board: ...})");
}

// The board's poses: view 0 on the floor, printed side up, its first inner corner at the world's
// origin (the world mmt calibrate rig fixes by it); then, as someone carrying it about the studio
// shows it to each camera in turn: 1.3 to 2.6 m in front of camera v mod K, anywhere in its view
// (the centre within the middle 70 % of the image), facing it tilted by up to 40 degrees and turned
// in its plane by up to 30. Neighbouring cameras see the same poses obliquely, which links them.
std::vector<Rigid3d> BoardPoses(const synth::Scene& scene, const capture::Rig& rig, const calib::BoardSpec& board, int views) {
  std::mt19937_64 rng = synth::Stream(scene.seed, {synth::HashString("calibration board")});
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d half(0.5 * (board.cols - 1) * board.square_m, 0.5 * (board.rows - 1) * board.square_m, 0);
  std::vector<Rigid3d> poses;
  poses.push_back(calib::WorldFromFloorBoard());
  const std::vector<Eigen::Vector3d> corners = board.Corners();
  for (int v = 1; v < views; ++v) {
    const Camera& cam = rig[(v - 1) % rig.size()];
    // Drawn again until the whole board, with a square's margin, is in the camera's image.
    for (int tries = 0;; ++tries) {
      if (tries > 10000)
        throw Error("bench calibrate: no pose of " + board.Text() + " fits in " + cam.name + "'s view at 1.3 to 2.6 m (a board too large)");
      const Eigen::Vector2d px(0.5 * (cam.width - 1) * (1 + 0.7 * u(rng)), 0.5 * (cam.height - 1) * (1 + 0.7 * u(rng)));
      const capture::Ray ray = cam.RayThrough(px);
      const Eigen::Vector3d centre = ray.origin + (1.3 + 0.65 * (1 + u(rng))) * ray.direction;
      // Facing the camera: the board's axes its (x right, y down, z away), then tilted and turned.
      const Eigen::Matrix3d cam_to_world = cam.cam_from_world.rotation.transpose();
      const double tilt = 40 * M_PI / 180 * std::sqrt(0.5 * (1 + u(rng))), tilt_dir = M_PI * u(rng), roll = 30 * M_PI / 180 * u(rng);
      const Eigen::Vector3d tilt_axis = cam_to_world * Eigen::Vector3d(std::cos(tilt_dir), std::sin(tilt_dir), 0);
      const Eigen::Matrix3d r = AngleAxisToRotation<double>(Eigen::Vector3d(tilt * tilt_axis)) *
                                AngleAxisToRotation<double>(Eigen::Vector3d(roll * ray.direction)) * cam_to_world;
      const Rigid3d pose(r, centre - r * half);
      bool inside = true;
      for (size_t i = 0; i < corners.size() && inside; ++i)
        for (double dx : {-1.0, 1.0})
          for (double dy : {-1.0, 1.0}) {
            Eigen::Vector2d p;
            inside = inside && cam.Project(pose * (corners[i] + board.square_m * Eigen::Vector3d(dx, dy, 0)), &p) && cam.InImage(p);
          }
      if (!inside) continue;
      poses.push_back(pose);
      break;
    }
  }
  return poses;
}

// Whether a camera sees the board's printed side, at under 75 degrees from its normal.
bool Faces(const Camera& c, const Rigid3d& world_from_board) {
  const Eigen::Vector3d in_board = world_from_board.Inverse() * c.CenterInWorld();
  return -in_board.z() / in_board.norm() > std::cos(75 * M_PI / 180);
}

}  // namespace

BoardSequenceCapture RenderBoardSequence(const synth::Scene& scene, const BoardRenderOptions& o) {
  const fs::path& write_images = o.write_images;
  if (o.projected_corners && !write_images.empty()) throw Error("bench calibrate: projected corners have no images to write");
  const synth::SequenceSpec& seq = BoardSequence(scene);
  BoardSequenceCapture cap;
  cap.truth = synth::TrueRig(scene);
  cap.observations.board = calib::ParseBoardSpec(seq.board);
  const calib::BoardSpec& board = cap.observations.board;
  if (!seq.floor_board.empty()) cap.floor_board = calib::ParseBoardSpec(seq.floor_board);
  // View 0 lies on the floor: the floor board if the scene has one, else the carried board.
  const auto board_of = [&](int v) -> const calib::BoardSpec& { return v == 0 && cap.floor_board ? *cap.floor_board : board; };
  const int nv = o.views > 0 ? std::min(o.views, seq.frames) : seq.frames;
  cap.world_from_board = BoardPoses(scene, cap.truth, board, nv);
  const int nc = cap.truth.size();
  cap.observations.detections.assign(nc, std::vector<calib::BoardDetection>(nv));
  for (int v = 0; v < nv; ++v) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d", v);
    cap.observations.view_names.push_back(name);
  }
  if (!write_images.empty()) {
    fs::create_directories(write_images);
    capture::WriteRig(cap.truth, write_images / "rig.yaml");
    for (const Camera& c : cap.truth.cameras) {
      capture::Rig one;
      one.cameras = {c};
      one.cameras[0].cam_from_world = Rigid3d();
      capture::WriteRig(one, write_images / (c.name + ".yaml"));
      fs::create_directories(write_images / c.name);
    }
  }
  // Motion blur: the board moving at walking speed (0.3 m/s, 20 degrees/s about a random axis)
  // while the shutter is open, rendered at `samples` instants and averaged.
  const int blur_samples = scene.effects.motion_blur ? std::max(1, scene.effects.motion_blur->samples) : 1;
  const double exposure_s = scene.effects.motion_blur ? scene.effects.motion_blur->shutter / scene.fps : 0.0;
  const std::vector<Eigen::Vector3d> corners = board.Corners();
  const std::vector<Eigen::Vector3d> floor_corners = cap.floor_board ? cap.floor_board->Corners() : corners;
  const auto corners_of = [&](int v) -> const std::vector<Eigen::Vector3d>& { return v == 0 ? floor_corners : corners; };
  std::optional<Progress> bar;
  if (o.progress && !o.projected_corners) bar.emplace("board views", static_cast<int64_t>(nc) * nv);
  double err2 = 0;
  int err_n = 0;
  for (int k = 0; k < nc; ++k) {
    const Camera& cam = cap.truth[k];
    if (o.projected_corners) {
      for (int v = 0; v < nv; ++v) {
        if (!Faces(cam, cap.world_from_board[v])) continue;
        const std::vector<Eigen::Vector3d>& view_corners = corners_of(v);
        calib::BoardDetection d;
        for (size_t i = 0; i < view_corners.size(); ++i) {
          Eigen::Vector2d p;
          if (!cam.Project(cap.world_from_board[v] * view_corners[i], &p) || !cam.InImage(p)) break;
          d.ids.push_back(static_cast<int>(i));
          d.pixels.push_back(p);
        }
        if (d.ids.size() == view_corners.size()) cap.observations.detections[k][v] = d;
      }
      continue;
    }
    const calib::BoardViewRenderer renderer(cam);
    std::vector<Image8> images(nv);
    Timer t;
    for (int v = 0; v < nv; ++v) {
      const Rigid3d& pose = cap.world_from_board[v];
      if (!Faces(cam, pose)) continue;
      std::mt19937_64 rng = synth::Stream(scene.seed, {synth::HashString("calibration board"), static_cast<uint64_t>(k), static_cast<uint64_t>(v)});
      if (blur_samples == 1 || v == 0) {
        images[v] = renderer.Render(board_of(v), pose);
      } else {
        std::normal_distribution<double> g(0.0, 1.0);
        Eigen::Vector3d vel(g(rng), g(rng), g(rng)), omega(g(rng), g(rng), g(rng));
        vel *= 0.3 / vel.norm();
        omega *= (20 * M_PI / 180) / omega.norm();
        std::vector<int> sum(static_cast<size_t>(cam.width) * cam.height, 0);
        for (int s = 0; s < blur_samples; ++s) {
          const double dt = exposure_s * ((s + 0.5) / blur_samples - 0.5);
          const Eigen::Vector3d centre = pose * (0.5 * (corners.front() + corners.back()));
          const Eigen::Matrix3d dr = AngleAxisToRotation<double>(Eigen::Vector3d(omega * dt));
          // Turned about the board's centre, and moved.
          const Rigid3d moved(dr * pose.rotation, dr * (pose.translation - centre) + centre + vel * dt);
          const Image8 im = renderer.Render(board, moved);
          for (size_t i = 0; i < sum.size(); ++i) sum[i] += im.data[i];
        }
        images[v] = Image8(cam.width, cam.height, 1);
        for (size_t i = 0; i < sum.size(); ++i) images[v].data[i] = static_cast<uint8_t>((sum[i] + blur_samples / 2) / blur_samples);
      }
      if (scene.effects.noise) synth::ApplyNoise(*scene.effects.noise, rng, &images[v].data);
    }
    cap.ms_render += t.ElapsedMs();
    t.Reset();
    ParallelFor(
        nv,
        [&](int v) {
          if (!images[v].data.empty()) cap.observations.detections[k][v] = calib::DetectBoard(images[v], board_of(v), 6);
          if (bar) bar->Advance();
        },
        o.threads);
    cap.ms_detect += t.ElapsedMs();
    for (int v = 0; v < nv; ++v) {
      const calib::BoardDetection& d = cap.observations.detections[k][v];
      const std::vector<Eigen::Vector3d>& view_corners = corners_of(v);
      for (size_t i = 0; i < d.ids.size(); ++i) {
        Eigen::Vector2d p;
        if (cam.Project(cap.world_from_board[v] * view_corners[d.ids[i]], &p)) {
          err2 += (p - d.pixels[i]).squaredNorm();
          ++err_n;
        }
      }
      if (!write_images.empty()) {
        Image8 out = images[v].data.empty() ? Image8(cam.width, cam.height, 1, 128) : images[v];
        capture::WritePng(write_images / cam.name / (cap.observations.view_names[v] + ".png"), out.width, out.height, 1, out.data.data(),
                          {.filter = capture::PngFilter::kSub});  // grey photographs of the board
      }
    }
  }
  if (bar) bar->Finish();
  cap.detection_rms_px = err_n ? std::sqrt(err2 / err_n) : 0;
  // A floor board's corners found in view 0 become points of known world coordinates (the points
  // of mmt calibrate rig --points), and view 0 leaves the carried board's observations.
  if (cap.floor_board) {
    std::vector<std::string> names;
    std::vector<calib::BoardDetection> floor(nc);
    for (int k = 0; k < nc; ++k) {
      names.push_back(cap.truth[k].name);
      std::swap(floor[k], cap.observations.detections[k][0]);
      cap.observations.detections[k][0].reason = "the floor board's view";
    }
    cap.floor_points = calib::FloorBoardPoints(*cap.floor_board, names, floor);
    if (!write_images.empty()) calib::WritePointObservations(cap.floor_points, write_images / "floor_points.yaml");
  }
  return cap;
}

CalibrationTrial RunCalibrationTrial(const BoardSequenceCapture& cap, const CalibrationTrialOptions& o) {
  const int nc = cap.truth.size();
  const int all = static_cast<int>(cap.world_from_board.size());
  const int nv = o.views > 0 ? std::min(o.views, all) : all;
  calib::BoardObservations obs;
  obs.board = cap.observations.board;
  obs.view_names.assign(cap.observations.view_names.begin(), cap.observations.view_names.begin() + nv);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.corner_noise_px);
  obs.detections.assign(nc, {});
  for (int k = 0; k < nc; ++k)
    for (int v = 0; v < nv; ++v) {
      calib::BoardDetection d = cap.observations.detections[k][v];
      if (o.corner_noise_px > 0)
        for (Eigen::Vector2d& p : d.pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
      obs.detections[k].push_back(d);
    }
  calib::PointObservations floor = cap.floor_points;
  if (o.corner_noise_px > 0)
    for (auto& [camera, pixels] : floor.pixels)
      for (auto& [name, p] : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
  CalibrationTrial trial;
  Timer total;
  // Each camera's intrinsics from the views it saw.
  capture::Rig intrinsics = cap.truth;
  calib::IntrinsicsOptions io;
  io.board = obs.board;
  io.model = o.model;
  io.min_images = 3;
  if (o.refine_intrinsics) io.max_images = o.intrinsics_views;
  Timer t;
  for (int k = 0; k < nc; ++k) {
    const Camera& c = cap.truth[k];
    const calib::IntrinsicsResult r = calib::CalibrateIntrinsicsFromDetections(obs.detections[k], c.width, c.height, obs.view_names, io);
    Camera& e = intrinsics.cameras[k];
    e.fx = r.camera.fx;
    e.fy = r.camera.fy;
    e.cx = r.camera.cx;
    e.cy = r.camera.cy;
    e.skew = 0;
    e.distortion = r.camera.distortion;
    e.cam_from_world = Rigid3d();
  }
  trial.ms_intrinsics = t.ElapsedMs();
  t.Reset();
  calib::RigCalibrationOptions ro;
  ro.refine_intrinsics = o.refine_intrinsics;
  ro.floor_view = 0;  // without a floor board; with one, its points fix the world
  const calib::RigCalibrationResult r = calib::CalibrateRig(intrinsics, &obs, cap.floor_board ? &floor : nullptr, ro);
  trial.ms_rig = t.ElapsedMs();
  trial.ms_total = total.ElapsedMs();
  trial.rig = r.rig;
  trial.rms_px = r.rms_all_px;
  trial.uncertainty = r.uncertainty;
  trial.relative = calib::CompareRigs(r.rig, cap.truth, true);
  trial.world = calib::CompareRigs(r.rig, cap.truth, false);
  return trial;
}

calib::DistortionModel LensModelOf(const synth::Scene& scene) {
  if (!scene.effects.lens_distortion) return calib::DistortionModel::kK1K2;
  const auto& d = scene.effects.lens_distortion->coefficients;
  if (d[4] != 0) return calib::DistortionModel::kK1K2P1P2K3;
  return d[2] != 0 || d[3] != 0 ? calib::DistortionModel::kK1K2P1P2 : calib::DistortionModel::kK1K2;
}

BenchReport BenchCalibrate(const BenchCalibrateOptions& options) {
  const fs::path scene_path = options.scene.empty() ? synth::DefaultScenePath("calibration") : options.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  BenchCalibrateOptions o = options;
  if (o.model_from_lens) o.trial.model = LensModelOf(scene);
  // The whole sequence (0), or as many poses as the run and its sweep use.
  int max_views = o.trial.views;
  if (max_views > 0 && !o.sweep_dir.empty())
    for (int v : o.sweep_views) max_views = std::max(max_views, v);
  o.render.views = max_views;
  const BoardSequenceCapture cap = RenderBoardSequence(scene, o.render);
  const CalibrationTrial trial = RunCalibrationTrial(cap, o.trial);

  BenchReport rep;
  rep.stage = "calibrate";
  rep.scene = scene_path.string();
  rep.SetConfig("board", cap.observations.board.Text());
  rep.SetConfig("floor_board", cap.floor_board ? cap.floor_board->Text() : std::string("none (the board itself, view 0)"));
  rep.SetConfig("corner_noise_px", o.trial.corner_noise_px);
  rep.SetConfig("refine_intrinsics", o.trial.refine_intrinsics ? std::string("yes") : std::string("no"));
  rep.SetConfig("distortion", std::string(calib::DistortionModelName(o.trial.model)));
  rep.SetConfig("corners", o.render.projected_corners ? std::string("projected") : std::string("detected"));
  std::string effects;
  for (const auto& n : scene.effects.Names()) effects += (effects.empty() ? "" : ",") + n;
  rep.SetConfig("effects", effects.empty() ? std::string("none") : effects);
  int views =
      o.trial.views > 0 ? std::min<int>(o.trial.views, static_cast<int>(cap.world_from_board.size())) : static_cast<int>(cap.world_from_board.size());
  int seen = 0;
  for (const auto& cam : cap.observations.detections)
    for (int v = 0; v < views; ++v) seen += cam[v].found();
  rep.SetMetric("focal_err_pct", trial.relative.max_focal_err_pct);
  rep.SetMetric("principal_err_px", trial.relative.max_principal_err_px);
  rep.SetMetric("rot_err_deg", trial.relative.max_rot_err_deg);
  rep.SetMetric("pos_err_mm", trial.relative.max_pos_err_mm);
  rep.SetMetric("rot_err_deg_median", trial.relative.median_rot_err_deg);
  rep.SetMetric("ray_err_deg", trial.relative.max_ray_err_deg);
  rep.SetMetric("pos_err_mm_median", trial.relative.median_pos_err_mm);
  rep.SetMetric("world_rot_err_deg", trial.world.max_rot_err_deg);
  rep.SetMetric("world_pos_err_mm", trial.world.max_pos_err_mm);
  // What the adjustment's covariance predicts (one standard deviation, worst camera), in the world
  // the floor board fixes (so with the floor board's own uncertainty, which the relative errors
  // leave out): errors far beyond it would be a bias, not the noise.
  double rot_std = 0, principal_std = 0;
  for (const calib::CameraUncertainty& u : trial.uncertainty) {
    rot_std = std::max(rot_std, u.rotation_deg.norm());
    principal_std = std::max(principal_std, std::hypot(u.intrinsics_px(2), u.intrinsics_px(3)));
  }
  rep.SetMetric("world_rot_std_deg", rot_std);
  rep.SetMetric("principal_std_px", principal_std);
  rep.SetMetric("rms_px", trial.rms_px);
  rep.SetMetric("detection_rms_px", cap.detection_rms_px);
  rep.SetMetric("views", views);
  rep.SetMetric("cameras", cap.truth.size());
  rep.SetMetric("boards_found", seen);
  if (cap.floor_board) rep.SetMetric("floor_board_cameras", static_cast<double>(cap.floor_points.pixels.size()));
  rep.SetMetric("ms_total", trial.ms_total);
  // Other draws of the corner noise over the same images: the worst camera's figures vary by up
  // to a factor of two between draws, so one run says little below that.
  if (o.trials > 1) {
    std::vector<CalibrationTrial> trials = {trial};
    for (int t = 1; t < o.trials; ++t) {
      CalibrationTrialOptions to = o.trial;
      to.seed = o.trial.seed + t;
      trials.push_back(RunCalibrationTrial(cap, to));
    }
    const auto spread = [&](const std::string& key, double calib::RigErrors::*field) {
      std::vector<double> v;
      for (const CalibrationTrial& t : trials) v.push_back(t.relative.*field);
      rep.SetMetric(key + "_trials_median", Median(v));
      rep.SetMetric(key + "_trials_worst", *std::max_element(v.begin(), v.end()));
    };
    spread("focal_err_pct", &calib::RigErrors::max_focal_err_pct);
    spread("rot_err_deg", &calib::RigErrors::max_rot_err_deg);
    spread("pos_err_mm", &calib::RigErrors::max_pos_err_mm);
    rep.SetMetric("trials", o.trials);
  }
  for (int k = 0; k < cap.truth.size(); ++k) {
    const std::string& n = cap.truth[k].name;
    rep.SetMetric("rot_err_deg." + n, trial.relative.rot_err_deg[k]);
    rep.SetMetric("pos_err_mm." + n, trial.relative.pos_err_mm[k]);
    rep.SetMetric("focal_err_pct." + n, trial.relative.focal_err_pct[k]);
    rep.SetMetric("principal_err_px." + n, trial.relative.principal_err_px[k]);
    rep.SetMetric("ray_err_deg." + n, trial.relative.ray_err_deg[k]);
    if (k < static_cast<int>(trial.uncertainty.size())) rep.SetMetric("world_rot_std_deg." + n, trial.uncertainty[k].rotation_deg.norm());
  }
  rep.SetTiming("render", cap.ms_render);
  rep.SetTiming("detect", cap.ms_detect);
  rep.SetTiming("intrinsics", trial.ms_intrinsics);
  rep.SetTiming("rig", trial.ms_rig);
  rep.SetTiming("total", trial.ms_total);

  if (!o.sweep_dir.empty()) {
    std::ostringstream csv;
    csv << "views,corner_noise_px,rot_err_deg,pos_err_mm,focal_err_pct,principal_err_px,rms_px,ms_total,note\n";
    viz::ChartSpec chart;
    chart.title = "mmt bench calibrate: worst camera's rotation error against time (" + cap.observations.board.Text() + ")";
    chart.x_label = "calibration time, ms (intrinsics + PnP + bundle adjustment)";
    chart.y_label = "rotation error, degrees (worst camera)";
    chart.log_x = true;
    chart.log_y = true;
    std::optional<Progress> bar;
    if (o.render.progress) bar.emplace("calibration sweep", static_cast<int64_t>(o.sweep_views.size() * o.sweep_noise_px.size()));
    int colour = 0;
    for (double sigma : o.sweep_noise_px) {
      viz::ChartSeries series;
      std::ostringstream name;
      name << "corner noise " << sigma << " px";
      series.name = name.str();
      const double hue = colour++ / std::max<double>(1, o.sweep_noise_px.size() - 1);
      series.color = Eigen::Vector3d(0.15 + 0.75 * hue, 0.35, 0.85 - 0.7 * hue);
      for (int v : o.sweep_views) {
        CalibrationTrialOptions to = o.trial;
        to.views = v;
        to.corner_noise_px = sigma;
        CalibrationTrial t;
        try {
          t = RunCalibrationTrial(cap, to);
        } catch (const Error& e) {
          // Too few poses for some camera: the row says so, the chart leaves the point out.
          csv << v << "," << sigma << ",,,,,,,\"" << e.what() << "\"\n";
          if (bar) bar->Advance();
          continue;
        }
        csv << v << "," << sigma << "," << t.relative.max_rot_err_deg << "," << t.relative.max_pos_err_mm << "," << t.relative.max_focal_err_pct
            << "," << t.relative.max_principal_err_px << "," << t.rms_px << "," << t.ms_total << ",\n";
        series.x.push_back(t.ms_total);
        series.y.push_back(t.relative.max_rot_err_deg);
        if (bar) bar->Advance();
      }
      chart.series.push_back(series);
    }
    if (bar) bar->Finish();
    std::vector<std::string> wrote;
    WriteSweep(o.sweep_dir, "calibrate_sweep", csv.str(), chart, "calibrate", &wrote);
    for (const auto& w : wrote) std::printf("wrote %s\n", w.c_str());
  }
  return rep;
}

capture::Rig CalibratedRigFor(const synth::Scene& scene, const fs::path& calibration_scene, int threads, bool progress, CalibrationTrial* out) {
  synth::Scene cal = synth::LoadScene(calibration_scene.empty() ? synth::DefaultScenePath("calibration") : calibration_scene);
  cal.rig = scene.rig;  // the cameras of `scene`, with its lens
  cal.effects.lens_distortion = scene.effects.lens_distortion;
  BoardRenderOptions ro;
  ro.threads = threads;
  ro.progress = progress;
  const BoardSequenceCapture cap = RenderBoardSequence(cal, ro);
  CalibrationTrialOptions o;
  o.model = LensModelOf(cal);  // as bench calibrate's --distortion lens
  const CalibrationTrial trial = RunCalibrationTrial(cap, o);
  if (out) *out = trial;
  return trial.rig;
}

}  // namespace mmt::bench
