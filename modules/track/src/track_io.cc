// Models in, motions out, and a whole sequence tracked with a progress bar.

#include <nlohmann/json.hpp>

#include <cstdio>
#include <optional>
#include <sstream>

#include "cues_internal.h"
#include "mmt/body/model_io.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/progress.h"
#include "mmt/core/stats.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::track {

namespace fs = std::filesystem;

namespace {

TrackModel FromPly(body::BodyModel body, const fs::path& ply, const std::string& part_field) {
  raster::MeshAttributes a;
  const raster::TriangleMesh mesh = raster::ReadPly(ply, &a);
  const size_t n = mesh.vertices.size();
  if (n == 0) ThrowInputError(ply.string(), 0, "vertex", "no points");
  if (a.normals.size() != n) ThrowInputError(ply.string(), 0, "nx", "the tracker needs a normal per point");
  const auto it = a.vertex_uchar.find(part_field);
  if (it == a.vertex_uchar.end() || it->second.size() != n) ThrowInputError(ply.string(), 0, part_field, "missing part labels");
  TrackModel m;
  m.body = std::move(body);
  m.points = mesh.vertices;
  m.normals = a.normals;
  m.parts = it->second;
  m.colors.resize(n, Eigen::Vector3f(128, 128, 128));
  if (a.colors.size() == n) {
    for (size_t i = 0; i < n; ++i) m.colors[i] = a.colors[i].cast<float>();
  }
  for (size_t i = 0; i < n; ++i) {
    if (m.parts[i] >= body::kNumParts) ThrowInputError(ply.string(), 0, part_field, "part " + std::to_string(m.parts[i]) + " out of range at point " + std::to_string(i));
    if (!m.points[i].allFinite() || !m.normals[i].allFinite()) ThrowInputError(ply.string(), 0, "x", "not finite at point " + std::to_string(i));
    const float len = m.normals[i].norm();
    m.normals[i] = len > 0 ? Eigen::Vector3f(m.normals[i] / len) : Eigen::Vector3f::UnitZ();
  }
  return m;
}

}  // namespace

TrackModel LoadModelFolder(const fs::path& dir) {
  if (!fs::exists(dir / "model.yaml")) ThrowInputError((dir / "model.yaml").string(), 0, "", "no model.yaml (make one with mmt model build)");
  TrackModel m = FromPly(body::ReadBodyModel(dir / "model.yaml"), dir / "parts.ply", "part");
  m.source = dir.string();
  return m;
}

TrackModel LoadTrueModel(const fs::path& capture_dir) {
  const fs::path truth = capture::TruthDir(capture_dir);
  if (!fs::exists(truth / "model.yaml")) ThrowInputError((truth / "model.yaml").string(), 0, "", "no true model (not a synthetic capture?)");
  TrackModel m = FromPly(body::ReadBodyModel(truth / "model.yaml"), truth / "subject.ply", "part");
  m.source = (truth / "subject.ply").string();
  return m;
}

double TrackSummary::MsPerFrame() const {
  std::vector<double> ms;
  for (const auto& f : frames) ms.push_back(f.ms_prepare + f.ms_fit);
  return Median(ms);
}

double TrackSummary::MeanMsPerFrame() const { return frames.empty() ? 0.0 : (ms_prepare + ms_fit) / frames.size(); }

std::string TrackSummary::BriefReport() const {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s: %zu frames, %d lost, %d recovered, %.1f ms a frame (median; mean %.1f: cues %.1f, fit %.1f; loading %.1f)",
                strategy.c_str(), frames.size(), lost_frames, recovered_frames, MsPerFrame(), MeanMsPerFrame(),
                frames.empty() ? 0.0 : ms_prepare / frames.size(), frames.empty() ? 0.0 : ms_fit / frames.size(),
                frames.empty() ? 0.0 : ms_load / frames.size());
  return buf;
}

TrackSummary TrackSequence(const TrackModel& model, const capture::CaptureFolder& capture, const std::string& sequence,
                           const TrackOptions& options, int first, int count, const body::Pose* initial) {
  const capture::SequenceInfo& seq = capture.Sequence(sequence);
  if (first < 0 || first >= seq.frames) throw Error("track: first frame " + std::to_string(first) + " is not in " + sequence + " (" + std::to_string(seq.frames) + " frames)");
  const int last = count < 0 ? seq.frames : std::min(seq.frames, first + count);
  TrackOptions o = options;
  if (capture.has_volume()) {
    o.volume.min = capture.volume_min();
    o.volume.max = capture.volume_max();
  }
  Tracker tracker(model, o);
  TrackSummary summary;
  summary.strategy = o.strategy;
  summary.used = tracker.Used();
  std::optional<Progress> progress;
  if (o.progress) progress.emplace("track " + sequence, last - first);
  const bool color = tracker.uses_color();
  for (int f = first; f < last; ++f) {
    Timer t;
    const capture::FrameImages images = capture.LoadFrame(sequence, f, color);
    summary.ms_load += t.ElapsedMs();
    double ms_prepare = 0;
    const auto cues = PrepareCues(capture.rig().cameras, images, o, &ms_prepare);
    FrameFit fit = tracker.Track(*cues, f, f == first ? initial : nullptr);
    fit.ms_prepare = ms_prepare;
    summary.ms_prepare += ms_prepare;
    summary.ms_fit += fit.ms_fit;
    summary.lost_frames += fit.lost;
    summary.recovered_frames += fit.recovered;
    if (!fit.pose.allFinite()) throw Error("track: frame " + std::to_string(f) + " of " + sequence + ": the pose is not finite");
    summary.frames.push_back(fit);
    if (progress) progress->Advance();
  }
  return summary;
}

void WriteTrackResult(const TrackModel& model, const TrackSummary& summary, double frame_time_s, const fs::path& bvh_path) {
  std::vector<body::Pose> poses;
  for (const auto& f : summary.frames) poses.push_back(f.pose);
  const motion::MotionClip clip = motion::ModelMotionToClip(model.body, poses, frame_time_s);
  fs::path stem = bvh_path;
  stem.replace_extension();
  std::ostringstream csv;
  csv << "frame,silhouette_px,unexplained,hull_rms_mm,color_rms,failed,recovered,lost,starts,iterations";
  for (int p = 0; p < body::kNumParts; ++p) csv << ",confidence_" << body::PartName(p);
  csv << ",ms_cues,ms_fit\n";
  for (const auto& f : summary.frames) {
    csv << f.frame << ',' << FormatDouble(f.silhouette_px) << ',' << FormatDouble(f.unexplained) << ',' << FormatDouble(1000 * f.hull_rms_m) << ','
        << FormatDouble(f.color_rms) << ',' << f.failed << ',' << f.recovered << ',' << f.lost << ',' << f.starts << ','
        << f.iterations;
    for (double c : f.confidence) csv << ',' << FormatDouble(c);
    csv << ',' << FormatDouble(f.ms_prepare) << ',' << FormatDouble(f.ms_fit) << '\n';
  }
  // The 22 DOFs per frame, as the synthetic world's truth/<seq>/poses.csv has them.
  std::ostringstream poses_csv;
  poses_csv << "frame,time_s";
  for (int d = 0; d < body::kNumDof; ++d) poses_csv << ',' << body::DofName(d);
  poses_csv << '\n';
  for (const auto& f : summary.frames) {
    poses_csv << f.frame << ',' << FormatDouble(f.frame * frame_time_s);
    for (int d = 0; d < body::kNumDof; ++d) poses_csv << ',' << FormatDouble(f.pose[d]);
    poses_csv << '\n';
  }
  nlohmann::json j;
  j["strategy"] = summary.strategy;
  for (const auto& [k, v] : summary.used) j["config"][k] = v;
  j["model"] = model.source;
  j["frames"] = summary.frames.size();
  j["lost_frames"] = summary.lost_frames;
  j["recovered_frames"] = summary.recovered_frames;
  j["ms_per_frame"] = summary.MsPerFrame();
  j["ms_per_frame_mean"] = summary.MeanMsPerFrame();
  j["ms_load_per_frame"] = summary.frames.empty() ? 0.0 : summary.ms_load / summary.frames.size();
  j["bvh"] = bvh_path.filename().string();
  j["residuals"] = stem.filename().string() + ".residuals.csv";
  j["poses"] = stem.filename().string() + ".poses.csv";
  // Residual and BVH files first, the summary last: its presence says the run completed.
  WriteFileAtomic(fs::path(stem.string() + ".residuals.csv"), csv.str());
  WriteFileAtomic(fs::path(stem.string() + ".poses.csv"), poses_csv.str());
  motion::WriteBvh(clip, bvh_path);
  WriteFileAtomic(fs::path(stem.string() + ".json"), j.dump(2) + "\n");
}

}  // namespace mmt::track
