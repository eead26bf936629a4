#include "mmt/pipeline/transfer.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "mmt/body/model_io.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/finite.h"
#include "mmt/core/timer.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/ibr/settings.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/foot_plants.h"
#include "mmt/motion/model_clip.h"
#include "mmt/motion/motion_io.h"
#include "mmt/motion/retarget.h"
#include "mmt/pipeline/render_job.h"
#include "mmt/viz/chart.h"
#include "mmt/viz/display.h"
#include "mmt/viz/video.h"
#include "pictures.h"

namespace mmt::pipeline {
namespace fs = std::filesystem;

namespace {

// A folder-safe name of a virtual camera spec: rig:0 -> rig0, orbit, path/to/cam.yaml -> cam.
std::string CameraName(const std::string& spec) {
  if (spec.rfind("rig:", 0) == 0) return "rig" + spec.substr(4);
  if (spec == "orbit") return spec;
  return fs::path(spec).stem().string();
}

cv::Mat Label(cv::Mat img, const std::string& text) {
  cv::putText(img, text, cv::Point(8, 22), cv::FONT_HERSHEY_SIMPLEX, 0.3 + 0.3 * img.cols / 320.0, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return img;
}

// Horizontal travel of each foot's centre (mean of heel and toe) from the previous frame, mm.
std::array<std::vector<double>, 2> FootTravel(const body::BodyModel& m, const std::vector<body::Pose>& poses) {
  const auto c = motion::FootCentres(m, poses);
  std::array<std::vector<double>, 2> t;
  for (int k = 0; k < 2; ++k)
    for (size_t f = 0; f < poses.size(); ++f)
      t[k].push_back(f == 0 ? 0.0 : 1e3 * std::hypot(c[k][f].x() - c[k][f - 1].x(), c[k][f].y() - c[k][f - 1].y()));
  return t;
}

}  // namespace

// Every input and option a transfer uses, read or checked before it writes anything: a bad camera,
// a performer's capture that is not there, a missing X display end the run with nothing written.
void CheckTransferInputs(const TransferOptions& o, int frames) {
  o.render.Check();
  const capture::CaptureFolder source(o.capture);
  const int source_total = source.Sequence(o.sequence).frames;
  if (source_total < 1) ThrowInputError(o.capture.string(), 0, "sequence", "'" + o.sequence + "' has no frames");
  raster::ReadSkinnedMesh(o.truth ? capture::TruthDir(o.capture) / "subject.ply" : o.model_dir / "mesh.ply", "make it with mmt mesh --model DIR");
  for (const std::string& spec : o.cameras) VirtualCamera(spec, source.rig(), Eigen::Vector3d::Zero(), 0, frames);
  if (!o.performer_model.empty()) body::ReadBodyModel(o.performer_model / "model.yaml");
  if (!o.performance.empty()) {
    const capture::CaptureFolder perf(o.performance);
    const int perf_frames = perf.Sequence(o.performance_sequence).frames;
    bool known = false;
    std::string names;
    for (const capture::Camera& c : perf.rig().cameras) {
      known = known || c.name == o.performance_camera;
      names += (names.empty() ? "" : ", ") + c.name;
    }
    if (!known)
      ThrowInputError(capture::RigPath(o.performance).string(), 0, "--performance-camera",
                      "no camera '" + o.performance_camera + "' (there are: " + names + ")");
    if (perf_frames < frames) {
      ThrowInputError(o.performance.string(), 0, "--performance",
                      "sequence '" + o.performance_sequence + "' has " + std::to_string(perf_frames) + " frames, the motion " +
                          std::to_string(frames) + " (--frames to render fewer)");
    }
  }
  if (o.charts) viz::RequireDisplay();  // skate.png (or --no-charts)
}

TransferResult RunTransfer(const TransferOptions& in) {
  TransferOptions o = in;
  if (o.out.empty()) throw Error("transfer: --out is needed");
  if (o.cameras.empty()) throw Error("transfer: --camera: at least one virtual camera");
  if (o.model_dir.empty() && !o.truth) throw Error("transfer: --model MODELDIR or --truth is needed");
  if (o.motion.empty()) throw Error("transfer: --motion is needed");
  if (!fs::exists(o.motion)) throw InputError(o.motion.string(), 0, "", "missing");
  if (o.max_frames < 0) throw Error("transfer: --frames must be 0 (all) or more");
  if (o.performance_sequence.empty()) o.performance_sequence = o.motion.stem().string();
  Timer total, t;
  TransferResult res;
  BenchReport& rep = res.report;
  rep.stage = "transfer";
  rep.scene = o.capture.string() + "/" + o.sequence;
  rep.SetConfig("model", o.truth ? std::string("truth") : o.model_dir.string());
  rep.SetConfig("motion", o.motion.string());
  rep.SetConfig("performer_model", o.performer_model.string());
  rep.SetConfig("performance", o.performance.string());
  rep.SetConfig("retarget", o.retarget);
  rep.requested = ibr::RequestedRenderSettings(o.render);
  for (const auto& [name, value] : ibr::UsedRenderSettings(o.render)) rep.SetConfig(name, ConfigValueOfText(value));

  // 1. The performer's angles on the target's bones (root scaled by the leg lengths): the paper's
  //    transfer, feet sliding; then the same with planted feet kept planted.
  const body::BodyModel target = body::ReadBodyModel(o.truth ? capture::TruthDir(o.capture) / "model.yaml" : o.model_dir / "model.yaml");
  if (!o.truth) capture::CheckModelSubject(target.name, o.model_dir / "model.yaml", capture::CaptureFolder(o.capture));
  const motion::MotionClip clip = motion::LoadMotion(o.motion);
  const double dt = clip.frame_time_s > 0 ? clip.frame_time_s : 1.0 / 30;
  std::vector<body::Pose> direct = motion::RetargetToModel(clip, target);
  if (o.max_frames > 0 && static_cast<int>(direct.size()) > o.max_frames) direct.resize(o.max_frames);
  if (direct.empty()) throw InputError(o.motion.string(), 0, "", "no frames");
  CheckAllFinite(direct, "transfer: " + o.motion.string(), "frame");
  CheckTransferInputs(o, static_cast<int>(direct.size()));
  // Under several ranks (docs/scale.md) every rank reads the inputs and retargets (milliseconds);
  // rank 0 alone writes, and each camera's frames are spread over the ranks (RunRenderJob).
  const bool writer = dist::WritesOutputs();
  if (writer) fs::create_directories(o.out);  // only once the inputs have been read: bad input leaves no folder behind
  motion::FootContacts contacts;
  if (!o.performer_model.empty()) {
    const body::BodyModel performer = body::ReadBodyModel(o.performer_model / "model.yaml");
    std::vector<body::Pose> own = motion::RetargetToModel(clip, performer);
    own.resize(direct.size());
    contacts = motion::DetectFootContacts(performer, own, dt);
    rep.SetConfig("contacts_from", std::string("performer"));
  } else {
    contacts = motion::DetectFootContacts(target, direct, dt);
    rep.SetConfig("contacts_from", std::string("direct"));
  }
  const motion::FootSkate before = motion::MeasureFootSkate(target, direct, dt, contacts);
  motion::FootPlantReport plant;
  const std::vector<body::Pose> retargeted = motion::RetargetFootPlants(target, direct, contacts, {}, &plant);
  const motion::FootSkate after = motion::MeasureFootSkate(target, retargeted, dt, contacts);
  rep.SetMetric("frames", static_cast<double>(direct.size()));
  rep.SetMetric("planted_s", before.planted_s);
  rep.SetMetric("foot_skate_mm_s", before.mm_per_s);
  rep.SetMetric("foot_skate_mm_s_retargeted", after.mm_per_s);
  rep.SetMetric("foot_skate_ratio", before.mm_per_s > 0 ? after.mm_per_s / before.mm_per_s : 0.0);
  rep.SetMetric("plant_residual_mm_max", plant.residual_mm_max);
  rep.SetTiming("retarget", t.ElapsedMs());
  if (writer)
    std::printf("transfer: %zu frames, planted %.1f s; foot skate %.1f mm/s as captured, %.1f mm/s retargeted\n", direct.size(), before.planted_s,
                before.mm_per_s, after.mm_per_s);
  const fs::path direct_bvh = o.out / "motion_direct.bvh", retargeted_bvh = o.out / "motion_retargeted.bvh";
  if (writer) {
    motion::WriteBvh(motion::ModelMotionToClip(target, direct, dt), direct_bvh);
    motion::WriteBvh(motion::ModelMotionToClip(target, retargeted, dt), retargeted_bvh);
    res.written = {direct_bvh, retargeted_bvh};
  }
  if (writer) {
    const auto td = FootTravel(target, direct), tr = FootTravel(target, retargeted);
    std::ostringstream csv;
    csv << "frame,time_s,left_planted,right_planted,left_travel_direct_mm,left_travel_retargeted_mm,right_travel_direct_mm,right_travel_retargeted_"
           "mm\n";
    for (size_t f = 0; f < direct.size(); ++f) {
      csv << f << "," << f * dt << "," << int(contacts[0][f]) << "," << int(contacts[1][f]) << "," << td[0][f] << "," << tr[0][f] << "," << td[1][f]
          << "," << tr[1][f] << "\n";
    }
    WriteFileAtomic(o.out / "contacts.csv", csv.str());
    res.written.push_back(o.out / "contacts.csv");
    if (o.charts) {
      // Cumulative planted-foot travel against time: what skating looks like.
      viz::ChartSpec chart;
      chart.title = "planted-foot travel (foot skate)";
      chart.x_label = "time (s)";
      chart.y_label = "travel while planted (mm)";
      const char* names[2] = {"left", "right"};
      const Eigen::Vector3d colors[4] = {{0.84, 0.15, 0.16}, {0.12, 0.47, 0.71}, {1.0, 0.6, 0.6}, {0.55, 0.75, 0.95}};
      for (int k = 0; k < 2; ++k)
        for (int v = 0; v < 2; ++v) {
          viz::ChartSeries s;
          s.name = std::string(names[k]) + (v == 0 ? ", as captured" : ", retargeted");
          s.color = colors[2 * v + k];
          double sum = 0;
          for (size_t f = 0; f < direct.size(); ++f) {
            if (f > 0 && contacts[k][f] && contacts[k][f - 1]) sum += (v == 0 ? td : tr)[k][f];
            s.x.push_back(f * dt);
            s.y.push_back(sum);
          }
          chart.series.push_back(s);
        }
      viz::RenderChart(chart, 800, 500, o.out / "skate.png");
      res.written.push_back(o.out / "skate.png");
    }
  }

  // 2. The target subject rendered from its own source images, per virtual camera, beside the
  //    performer's images.
  dist::SyncRanks();  // the motions the render jobs read are written
  std::vector<std::vector<cv::Mat>> stills;  // per row: performer, then each camera
  const int n_stills = 4;
  const int frames = static_cast<int>(direct.size());
  auto still_frame = [&](int i) { return static_cast<int>(std::lround((frames - 1) * (i + 0.5) / n_stills)); };
  const bool have_performance = !o.performance.empty();  // checked above: its sequence has every frame
  auto performance_frame = [&](int f) { return ReadBgr(capture::ColorPath(o.performance, o.performance_sequence, o.performance_camera, f)); };
  if (have_performance && writer) {
    std::vector<cv::Mat> row;
    for (int i = 0; i < n_stills; ++i) row.push_back(performance_frame(still_frame(i)));
    stills.push_back(row);
  }
  double psnr_sum = 0;
  int psnr_n = 0;
  for (const std::string& spec : o.cameras) {
    t.Reset();
    const std::string name = CameraName(spec);
    RenderJobOptions ro;
    ro.model_dir = o.model_dir;
    ro.truth = o.truth;
    ro.capture = o.capture;
    ro.sequence = o.sequence;
    ro.motion = o.retarget ? retargeted_bvh : direct_bvh;
    ro.camera = spec;
    ro.source_frames = o.source_frames;
    ro.render = o.render;
    ro.out = o.out / ("render_" + name);
    const RenderJobResult rr = RunRenderJob(ro);
    if (!writer) continue;  // rank 0 has the render's figures and writes the video
    rep.SetMetric("hole_fraction." + name, rr.hole_fraction);
    rep.SetMetric("ms_per_frame." + name, rr.ms_per_frame);
    // What the render job spent around the render, a frame (medians; docs/rendering.md, "Speed").
    rep.SetMetric("ms_wall_per_frame." + name, rr.ms_wall_per_frame);
    rep.SetMetric("ms_write_per_frame." + name, rr.ms_write_per_frame);
    rep.SetMetric("ms_truth_per_frame." + name, rr.ms_truth_per_frame);
    rep.SetMetric("ms_video_per_frame." + name, rr.ms_video_per_frame);
    if (rr.psnr_db >= 0) {
      rep.SetMetric("psnr_db." + name, rr.psnr_db);
      rep.SetMetric("ssim." + name, rr.ssim);
      psnr_sum += rr.psnr_db;
      ++psnr_n;
    }
    res.written.push_back(ro.out);
    // Figure 6 as a video: the performer (its camera) | the rendering.
    Timer tv;
    const fs::path mp4 = o.out / ("transfer_" + name + ".mp4");
    std::unique_ptr<viz::VideoWriter> video;
    std::vector<cv::Mat> row;
    for (int f = 0; f < rr.frames; ++f) {
      cv::Mat render = ReadBgr(ro.out / "frames" / (capture::FrameName(f) + ".png"));
      cv::Mat tile = Label(render.clone(), target.name + " (" + name + ")");
      if (have_performance) {
        cv::Mat perf = performance_frame(f);
        if (perf.size() != render.size()) cv::resize(perf, perf, render.size(), 0, 0, cv::INTER_AREA);
        cv::hconcat(Label(perf, "performer " + o.performance_camera), tile, tile);
      }
      if (!video) video = std::make_unique<viz::VideoWriter>(mp4, tile.cols, tile.rows, 1.0 / dt);
      cv::Mat rgb;
      cv::cvtColor(tile, rgb, cv::COLOR_BGR2RGB);
      video->Add(viz::RgbImage{rgb.cols, rgb.rows, std::vector<uint8_t>(rgb.data, rgb.data + rgb.total() * 3)});
      for (int i = 0; i < n_stills; ++i)
        if (still_frame(i) == f) row.push_back(render.clone());
    }
    if (video) video->Close();
    if (rr.frames > 0) rep.SetMetric("ms_figure_video_per_frame." + name, tv.ElapsedMs() / rr.frames);
    res.written.push_back(mp4);
    stills.push_back(row);
    rep.SetTiming("render_" + name, t.ElapsedMs());
  }
  if (!writer) return {};
  if (psnr_n) rep.SetMetric("psnr_db", psnr_sum / psnr_n);

  // 3. Figure 6 as a still: rows performer and each camera, columns four frames, the middle half
  //    of each image (where the subject stands).
  {
    std::vector<cv::Mat> rows;
    for (auto& row : stills) {
      if (row.size() != static_cast<size_t>(n_stills)) continue;
      std::vector<cv::Mat> tiles;
      for (cv::Mat& m : row) tiles.push_back(MiddleHalf(m));
      cv::Mat r;
      cv::hconcat(tiles, r);
      if (!rows.empty() && r.cols != rows.front().cols) continue;
      rows.push_back(r);
    }
    if (!rows.empty()) {
      cv::Mat fig;
      cv::vconcat(rows, fig);
      WritePngAtomic(o.out / "figure6.png", fig);
      res.written.push_back(o.out / "figure6.png");
    }
  }
  rep.SetTiming("total", total.ElapsedMs());
  WriteJson(rep, o.out / "transfer.json");
  res.written.push_back(o.out / "transfer.json");
  return res;
}

}  // namespace mmt::pipeline
