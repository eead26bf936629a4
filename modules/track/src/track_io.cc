// Models in, motions out, and a whole sequence tracked with a progress bar.

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>

#include "cues_internal.h"
#include "mmt/body/model_io.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/progress.h"
#include "mmt/core/resume.h"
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
    if (m.parts[i] >= body::kNumParts)
      ThrowInputError(ply.string(), 0, part_field, "part " + std::to_string(m.parts[i]) + " out of range at point " + std::to_string(i));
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

namespace {

std::string Frame6(int f) {
  char b[16];
  std::snprintf(b, sizeof(b), "%06d", f);
  return b;
}

// Every setting that changes a fitted frame (not the threads: the fit does not depend on them).
ResumeStamp TrackStamp(const TrackModel& model, const capture::CaptureFolder& capture, const std::string& sequence, const TrackOptions& o,
                       const std::vector<std::pair<std::string, std::string>>& used, int first, const body::Pose* initial) {
  ResumeStamp st;
  st.Add("stage", "track");
  st.AddFile("capture", capture::RigPath(capture.dir()));
  st.AddFile("capture.json", capture.dir() / "capture.json");
  st.Add("sequence", sequence);
  st.Add("frames", std::to_string(capture.Sequence(sequence).frames));
  st.Add("model.body", body::FormatBodyModel(model.body));
  auto bytes = [](const auto& v) { return std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0])); };
  st.AddContent("model.points", bytes(model.points));
  st.AddContent("model.normals", bytes(model.normals));
  st.AddContent("model.colors", bytes(model.colors));
  st.AddContent("model.parts", bytes(model.parts));
  for (const auto& [k, v] : used) st.Add("used." + k, v);
  st.Add("schedule", o.schedule);
  st.Add("solver", o.solver);
  st.Add("correspondence", o.correspondence);
  st.Add("use_color", std::to_string(o.use_color));
  for (const auto& [k, v] : {std::pair<const char*, double>{"silhouette_weight", o.silhouette_weight},
                             {"hull_weight", o.hull_weight},
                             {"color_weight", o.color_weight},
                             {"color_sigma", o.color_sigma},
                             {"hull_trim_m", o.hull_trim_m},
                             {"prior_weight", o.prior_weight},
                             {"twist_prior_weight", o.twist_prior_weight},
                             {"prediction_damping", o.prediction_damping},
                             {"fail_silhouette_px", o.fail_silhouette_px},
                             {"fail_unexplained", o.fail_unexplained},
                             {"recover", o.recover ? 1.0 : 0.0}})
    st.Add(k, v);
  for (int a = 0; a < 3; ++a) {
    st.Add("volume.min", o.volume.min[a]);
    st.Add("volume.max", o.volume.max[a]);
  }
  st.Add("first", std::to_string(first));
  if (initial) {
    for (int d = 0; d < body::kNumDof; ++d) st.Add("initial", (*initial)[d]);
  } else {
    st.Add("initial", "search");
  }
  return st;
}

nlohmann::json FrameToJson(const FrameFit& f) {
  nlohmann::json j;
  j["frame"] = f.frame;
  j["pose"] = std::vector<double>(f.pose.data(), f.pose.data() + f.pose.size());
  j["silhouette_px"] = f.silhouette_px;
  j["hull_rms_m"] = f.hull_rms_m;
  j["unexplained"] = f.unexplained;
  j["color_rms"] = f.color_rms;
  j["color_agree"] = f.color_agree;
  j["cost"] = f.cost;
  j["failed"] = f.failed;
  j["recovered"] = f.recovered;
  j["lost"] = f.lost;
  j["starts"] = f.starts;
  j["iterations"] = f.iterations;
  j["confidence"] = std::vector<double>(f.confidence.begin(), f.confidence.end());
  j["ms_prepare"] = f.ms_prepare;
  j["ms_fit"] = f.ms_fit;
  return j;
}

// False when the file is not a complete record of frame `frame` (then it is fitted again).
bool ReadFrameRecord(const fs::path& file, int frame, FrameFit* f) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return false;
  try {
    if (j.at("frame").get<int>() != frame) return false;
    const auto pose = j.at("pose").get<std::vector<double>>();
    const auto conf = j.at("confidence").get<std::vector<double>>();
    if (pose.size() != static_cast<size_t>(body::kNumDof) || conf.size() != f->confidence.size()) return false;
    f->frame = frame;
    for (int d = 0; d < body::kNumDof; ++d) f->pose[d] = pose[d];
    for (size_t p = 0; p < conf.size(); ++p) f->confidence[p] = conf[p];
    f->silhouette_px = j.at("silhouette_px").get<double>();
    f->hull_rms_m = j.at("hull_rms_m").get<double>();
    f->unexplained = j.at("unexplained").get<double>();
    f->color_rms = j.at("color_rms").get<double>();
    f->color_agree = j.at("color_agree").get<double>();
    f->cost = j.at("cost").get<double>();
    f->failed = j.at("failed").get<bool>();
    f->recovered = j.at("recovered").get<bool>();
    f->lost = j.at("lost").get<bool>();
    f->starts = j.at("starts").get<int>();
    f->iterations = j.at("iterations").get<int>();
    f->ms_prepare = j.at("ms_prepare").get<double>();
    f->ms_fit = j.at("ms_fit").get<double>();
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  return f->pose.allFinite();
}

}  // namespace

TrackSummary TrackSequence(const TrackModel& model, const capture::CaptureFolder& capture, const std::string& sequence, const TrackOptions& options,
                           int first, int count, const body::Pose* initial) {
  const capture::SequenceInfo& seq = capture.Sequence(sequence);
  if (first < 0 || first >= seq.frames)
    throw Error("track: first frame " + std::to_string(first) + " is not in " + sequence + " (" + std::to_string(seq.frames) + " frames)");
  if (count == 0 || count < -1)
    throw Error("track: --count " + std::to_string(count) + ": no frames to track (a number of frames, or -1: to the end)");
  const int last = count < 0 ? seq.frames : std::min(seq.frames, first + count);
  TrackOptions o = options;
  if (capture.has_volume()) {
    o.volume.min = capture.volume_min();
    o.volume.max = capture.volume_max();
  }
  Tracker tracker(model, o);
  TrackSummary summary;
  summary.strategy = o.strategy;
  summary.requested = RequestedTrackSettings(o);
  summary.used = tracker.Used();
  // Frames a killed (or shorter) run of the same settings completed are read back, not fitted.
  int start = first;
  if (!o.record_dir.empty()) {
    RemoveStaleTemporaries(o.record_dir);
    const ResumeStamp stamp = TrackStamp(model, capture, sequence, o, summary.used, first, initial);
    if (ResumeOrStartOver(o.record_dir / "stamp.txt", stamp, {o.record_dir})) {
      std::vector<body::Pose> fitted;
      FrameFit fit;
      while (start < last && ReadFrameRecord(o.record_dir / (Frame6(start) + ".json"), start, &fit)) {
        summary.ms_prepare += fit.ms_prepare;
        summary.ms_fit += fit.ms_fit;
        summary.lost_frames += fit.lost;
        summary.recovered_frames += fit.recovered;
        summary.frames.push_back(fit);
        fitted.push_back(fit.pose);
        ++start;
      }
      summary.resumed_frames = start - first;
      if (!fitted.empty()) {
        tracker.Continue(fitted);
        if (o.progress) {
          std::printf("track %s: resuming at frame %d (%d frames complete in %s)\n", sequence.c_str(), start, start - first, o.record_dir.c_str());
        }
      }
    }
  }
  std::optional<Progress> progress;
  if (o.progress && start < last) progress.emplace("track " + sequence, last - start);
  const bool color = tracker.uses_color();
  for (int f = start; f < last; ++f) {
    Timer t;
    const capture::FrameImages images = capture.LoadFrame(sequence, f, color);
    summary.ms_load += t.ElapsedMs();
    double ms_prepare = 0;
    std::shared_ptr<const FrameCues> cues;
    try {
      cues = PrepareCues(capture.rig().cameras, images, o, &ms_prepare);
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {  // which frame's images
      throw Error(std::string(e.what()) + " (frame " + std::to_string(f) + " of " + sequence + ", " + capture.dir().string() + ")");
    }
    FrameFit fit = tracker.Track(*cues, f, f == first ? initial : nullptr);
    fit.ms_prepare = ms_prepare;
    summary.ms_prepare += ms_prepare;
    summary.ms_fit += fit.ms_fit;
    summary.lost_frames += fit.lost;
    summary.recovered_frames += fit.recovered;
    if (!fit.pose.allFinite()) throw Error("track: frame " + std::to_string(f) + " of " + sequence + ": the pose is not finite");
    if (!o.record_dir.empty()) WriteFileAtomic(o.record_dir / (Frame6(f) + ".json"), FrameToJson(fit).dump() + "\n");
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
        << FormatDouble(f.color_rms) << ',' << f.failed << ',' << f.recovered << ',' << f.lost << ',' << f.starts << ',' << f.iterations;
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
  for (const auto& [k, v] : summary.requested) j["requested"][k] = v;
  for (const auto& [k, v] : summary.used) j["config"][k] = v;
  j["model"] = model.source;
  j["frames"] = summary.frames.size();
  j["lost_frames"] = summary.lost_frames;
  j["recovered_frames"] = summary.recovered_frames;
  j["resumed_frames"] = summary.resumed_frames;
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
