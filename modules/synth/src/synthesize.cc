#include "mmt/synth/synthesize.h"

#include <nlohmann/json.hpp>

#include "mmt/body/model_io.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/png.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/file_lock.h"
#include "mmt/core/parallel.h"
#include "mmt/core/progress.h"
#include "mmt/core/resume.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/core/version.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::synth {
namespace fs = std::filesystem;

namespace {

enum StreamKey : uint64_t { kKeyNoise = 1, kKeySilhouette, kKeyImbalance, kKeyCalibration, kKeyJitter };

// Each kind with its row filter (capture/png.h): colour against the left neighbour, the flat masks
// and labels as they are, depth against the row above.
void WriteRgb(const fs::path& path, int w, int h, const std::vector<uint8_t>& rgb) { capture::WritePng(path, w, h, 3, rgb.data()); }

void WriteGray(const fs::path& path, int w, int h, const std::vector<uint8_t>& g) { capture::WritePng(path, w, h, 1, g.data()); }

// Depth as 16-bit millimetres, 0 where nothing is seen.
void WriteDepth(const fs::path& path, int w, int h, const std::vector<float>& depth) {
  std::vector<uint16_t> mm(depth.size());
  for (size_t i = 0; i < depth.size(); ++i) {
    const float d = depth[i];
    mm[i] = d > 0 ? static_cast<uint16_t>(std::clamp(std::lround(d * 1000.0f), 1L, 65535L)) : 0;
  }
  capture::WritePng16(path, w, h, mm.data());
}

fs::path TruthViewPath(const fs::path& capture, const std::string& seq, const std::string& cam, const char* kind, int frame) {
  return TruthSequenceDir(capture, seq) / cam / kind / (capture::FrameName(frame) + ".png");
}

std::string Csv(double v) { return FormatDouble(v); }

}  // namespace

fs::path TruthSequenceDir(const fs::path& capture, const std::string& sequence) { return capture::TruthDir(capture) / sequence; }

// ---------------------------------------------------------------------------------------------

struct SubjectWorld::CameraState {
  capture::Camera camera;
  Studio studio;
  std::unique_ptr<ViewRenderer> renderer;
  std::vector<uint8_t> plate;  // the clean plate as written (lit when lighting is named)
  std::vector<Eigen::Vector3f> floor_points;  // lighting only
  std::unique_ptr<CeilingLights> lights;  // lighting only
  std::array<float, 3> gain{1, 1, 1}, bias{0, 0, 0};
  std::vector<Eigen::Vector3f> vertices, normals;  // per-camera skinning (jitter)
};

SubjectWorld::SubjectWorld(const Scene& scene, const SubjectSpec& spec, int threads)
    : scene_(scene), subject_(MakeSubject(spec)), threads_(ThreadCount(threads)) {
  true_rig_ = TrueRig(scene);
  written_rig_ = true_rig_;
  if (scene.effects.calibration_error) {
    auto rng = Stream(scene.seed, {HashString(spec.name), kKeyCalibration});
    written_rig_ = PerturbRig(true_rig_, *scene.effects.calibration_error, rng);
  }
}

void SubjectWorld::EnsureCameras(bool platform) {
  auto& list = platform ? cams_platform_ : cams_;
  if (!list.empty()) return;
  const Scene& scene = scene_;
  const Eigen::Vector3d centre(scene.rig.look_at.x(), scene.rig.look_at.y(), 0.0);
  list.resize(true_rig_.size());
  ParallelFor(
      true_rig_.size(),
      [&](int k) {
        auto st = std::make_unique<CameraState>();
        st->camera = true_rig_[k];
        st->studio = scene.studio;
        st->studio.platform = platform;
        st->studio.platform_center = scene.rig.look_at.head<2>();
        if (scene.effects.background) {
          st->studio.textured = true;
          st->studio.walls = true;
        }
        st->renderer = std::make_unique<ViewRenderer>(st->camera, st->studio, scene.sensor);
        st->plate = st->renderer->clean_plate();
        if (scene.effects.lighting) {
          st->lights = std::make_unique<CeilingLights>(*scene.effects.lighting, centre);
          st->floor_points = FloorPoints(st->camera, st->studio);
          st->plate = LitPlate(st->plate, st->floor_points, *st->lights);
        }
        if (scene.effects.color_imbalance) {
          auto rng = Stream(scene.seed, {HashString(subject_.spec.name), kKeyImbalance, static_cast<uint64_t>(k)});
          DrawColorImbalance(*scene.effects.color_imbalance, rng, &st->gain, &st->bias);
        }
        list[k] = std::move(st);
      },
      threads_);
}

SubjectWorld::~SubjectWorld() = default;

SubjectWorld::CameraState& SubjectWorld::Cam(const SequenceSpec& seq, int k) { return seq.type == "turntable" ? *cams_platform_[k] : *cams_[k]; }

Studio SubjectWorld::studio(const SequenceSpec& seq) const {
  Studio st = scene_.studio;
  st.platform = seq.type == "turntable";
  st.platform_center = scene_.rig.look_at.head<2>();
  if (scene_.effects.background) {
    st.textured = true;
    st.walls = true;
  }
  return st;
}

const std::vector<uint8_t>& SubjectWorld::CleanPlate(const SequenceSpec& seq, int camera) {
  EnsureCameras(seq.type == "turntable");
  return Cam(seq, camera).plate;
}

std::unique_ptr<MotionCurve> SubjectWorld::Motion(const SequenceSpec& seq) const {
  const double duration = (seq.frames - 1) / scene_.fps;
  if (seq.type == "turntable") {
    TurntableOptions o;
    o.revolutions = seq.revolutions;
    o.speed_wobble = seq.speed_wobble;
    o.axis = scene_.rig.look_at.head<2>();
    o.platform_height_m = scene_.studio.floor ? Studio().platform_height_m : 0.0;
    // One revolution over the frames: the last frame comes just short of the first again.
    return MakeTurntable(subject_.model, o, duration * seq.frames / std::max(1, seq.frames - 1));
  }
  if (seq.type == "exercise") return MakeExercise(subject_.model, seq.joint, duration);
  if (seq.type == "file") return MakeFileMotion(subject_.model, seq.file, seq.start_s, duration);
  return MakeProceduralMotion(subject_.model, seq.type, duration);
}

double SubjectWorld::CameraTime(const SequenceSpec& seq, int camera, int frame) const {
  double t = FrameTime(frame);
  if (scene_.effects.sync_jitter) {
    auto rng = Stream(
        scene_.seed, {HashString(subject_.spec.name), HashString(seq.name), kKeyJitter, static_cast<uint64_t>(camera), static_cast<uint64_t>(frame)});
    std::normal_distribution<double> n(0.0, scene_.effects.sync_jitter->sigma_ms * 1e-3);
    t += n(rng);
  }
  return t;
}

std::vector<ViewImages> SubjectWorld::RenderFrameBare(const SequenceSpec& seq, const MotionCurve& motion, int frame) {
  EnsureCameras(seq.type == "turntable");
  std::vector<Eigen::Vector3f> v;
  PoseSurface(subject_, motion.At(FrameTime(frame)), &v);
  std::vector<ViewImages> out(true_rig_.size());
  ParallelFor(
      true_rig_.size(), [&](int k) { Cam(seq, k).renderer->Render(subject_, v, nullptr, nullptr, nullptr, &out[k]); }, threads_);
  return out;
}

std::vector<ViewResult> SubjectWorld::RenderFrame(const SequenceSpec& seq, const MotionCurve& motion, int frame) {
  EnsureCameras(seq.type == "turntable");
  const Effects& fx = scene_.effects;
  const int K = true_rig_.size();
  std::vector<ViewResult> out(K);
  const bool lit = fx.lighting.has_value();
  // Without jitter every camera sees the same instant: skin (and light) it once.
  std::vector<Eigen::Vector3f> shared_v, shared_n;
  const bool per_camera = fx.sync_jitter.has_value() || fx.motion_blur.has_value();
  if (!per_camera) PoseSurface(subject_, motion.At(FrameTime(frame)), &shared_v, lit ? &shared_n : nullptr);

  ParallelFor(
      K,
      [&](int k) {
        CameraState& cs = Cam(seq, k);
        ViewResult& r = out[k];
        r.time_s = CameraTime(seq, k, frame);
        auto render_at = [&](double t, ViewImages* img) {
          const std::vector<Eigen::Vector3f>* v = &shared_v;
          const std::vector<Eigen::Vector3f>* n = &shared_n;
          if (per_camera) {
            PoseSurface(subject_, motion.At(t), &cs.vertices, lit ? &cs.normals : nullptr);
            v = &cs.vertices;
            n = &cs.normals;
          }
          std::vector<uint8_t> background;
          if (lit) {
            cs.lights->Update(*v, subject_.rest.faces);
            background = ShadowedBackground(cs.renderer->clean_plate(), cs.plate, cs.floor_points, *cs.lights);
          }
          cs.renderer->Render(subject_, *v, lit ? n : nullptr, lit ? cs.lights.get() : nullptr, lit ? &background : nullptr, img);
        };
        render_at(r.time_s, &r.images);
        if (fx.motion_blur) {
          // Colour averaged over the exposure; silhouette, depth and labels stay those of mid-exposure.
          const int n = fx.motion_blur->samples;
          const double exposure = fx.motion_blur->shutter / scene_.fps;
          std::vector<float> acc(r.images.color.size(), 0.0f);
          ViewImages tmp;
          for (int s = 0; s < n; ++s) {
            render_at(r.time_s + exposure * ((s + 0.5) / n - 0.5), &tmp);
            for (size_t i = 0; i < acc.size(); ++i) acc[i] += tmp.color[i];
          }
          for (size_t i = 0; i < acc.size(); ++i) r.images.color[i] = static_cast<uint8_t>(std::clamp(acc[i] / n + 0.5f, 0.0f, 255.0f));
        }
        if (fx.background || fx.silhouette) r.true_mask = r.images.mask;
        const uint64_t subj = HashString(subject_.spec.name), sq = HashString(seq.name);
        if (fx.color_imbalance) ApplyColorImbalance(cs.gain, cs.bias, &r.images.color);
        if (fx.noise) {
          auto rng = Stream(scene_.seed, {subj, sq, kKeyNoise, static_cast<uint64_t>(k), static_cast<uint64_t>(frame)});
          ApplyNoise(*fx.noise, rng, &r.images.color);
        }
        if (fx.background) r.images.mask = SubtractBackground(*fx.background, cs.camera.width, cs.camera.height, r.images.color, cs.plate);
        if (fx.silhouette) {
          auto rng = Stream(scene_.seed, {subj, sq, kKeySilhouette, static_cast<uint64_t>(k), static_cast<uint64_t>(frame)});
          ApplySilhouetteErrors(*fx.silhouette, rng, cs.camera.width, cs.camera.height, &r.images.mask);
        }
      },
      threads_);
  return out;
}

// ---------------------------------------------------------------------------------------------

namespace {

void WriteSubjectTruth(const Subject& s, const fs::path& truth) {
  raster::SkinnedMesh m;
  m.rest = s.rest;
  m.skin = s.skin;
  m.face_part = s.face_part;
  m.vertex_part = s.vertex_part;
  m.normals = s.rest_normals;
  m.colors.resize(s.rest.vertices.size());
  for (size_t v = 0; v < m.colors.size(); ++v) {
    const Eigen::Vector3f c = s.Albedo(s.rest.vertices[v], s.vertex_part[v]) * 255.0f;
    for (int k = 0; k < 3; ++k) m.colors[v][k] = static_cast<uint8_t>(std::clamp(c[k] + 0.5f, 0.0f, 255.0f));
  }
  raster::WriteSkinnedMesh(truth / "subject.ply", m);
  body::WriteBodyModel(s.model, truth / "model.yaml");
}

void WriteSequenceTruth(const SubjectWorld& world, const Scene& scene, const SequenceSpec& seq, const MotionCurve& motion, const fs::path& capture) {
  const fs::path dir = TruthSequenceDir(capture, seq.name);
  const body::BodyModel& m = world.subject().model;
  std::string poses = "frame,time_s", joints = "frame", parts = "frame,part,r00,r01,r02,r10,r11,r12,r20,r21,r22,tx,ty,tz\n";
  for (int d = 0; d < body::kNumDof; ++d) poses += std::string(",") + body::DofName(d);
  poses += "\n";
  joints += ",root_x,root_y,root_z";
  for (int j = 0; j < body::kNumJoints; ++j) {
    for (const char* a : {"_x", "_y", "_z"}) joints += std::string(",") + body::JointTable(j).name + a;
  }
  joints += "\n";
  std::vector<body::Pose> all;
  for (int f = 0; f < seq.frames; ++f) {
    const double t = world.FrameTime(f);
    const body::Pose p = motion.At(t);
    all.push_back(p);
    poses += std::to_string(f) + "," + Csv(t);
    for (int d = 0; d < body::kNumDof; ++d) poses += "," + Csv(p[d]);
    poses += "\n";
    joints += std::to_string(f);
    for (int k = 0; k < 3; ++k) joints += "," + Csv(p[k]);
    for (const auto& j : body::JointPositions(m, p)) joints += "," + Csv(j.x()) + "," + Csv(j.y()) + "," + Csv(j.z());
    joints += "\n";
    const auto wp = body::WorldFromParts(m, p);
    for (int k = 0; k < body::kNumParts; ++k) {
      parts += std::to_string(f) + "," + body::PartName(k);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) parts += "," + Csv(wp[k].rotation(r, c));
      }
      for (int c = 0; c < 3; ++c) parts += "," + Csv(wp[k].translation[c]);
      parts += "\n";
    }
  }
  WriteFileAtomic(dir / "poses.csv", poses);
  WriteFileAtomic(dir / "joints.csv", joints);
  WriteFileAtomic(dir / "world_from_part.csv", parts);
  motion::WriteBvh(motion::ModelMotionToClip(m, all, 1.0 / scene.fps), dir / "motion.bvh");
  if (seq.type == "turntable") {
    // The platform's rotation about its vertical axis (the transform every turntable frame shares).
    std::string pl = "frame,time_s,angle_rad,axis_x,axis_y\n";
    TurntableOptions o;
    o.revolutions = seq.revolutions;
    o.speed_wobble = seq.speed_wobble;
    const double duration = motion.duration();
    for (int f = 0; f < seq.frames; ++f) {
      const double t = world.FrameTime(f);
      pl += std::to_string(f) + "," + Csv(t) + "," + Csv(TurntableAngle(o, t, duration)) + "," + Csv(scene.rig.look_at.x()) + "," +
            Csv(scene.rig.look_at.y()) + "\n";
    }
    WriteFileAtomic(dir / "platform.csv", pl);
  }
  if (scene.effects.sync_jitter) {
    std::string ct = "frame,camera,time_s\n";
    for (int f = 0; f < seq.frames; ++f) {
      for (int k = 0; k < world.true_rig().size(); ++k) {
        ct += std::to_string(f) + "," + world.true_rig()[k].name + "," + Csv(world.CameraTime(seq, k, f)) + "\n";
      }
    }
    WriteFileAtomic(dir / "camera_times.csv", ct);
  }
  if (scene.truth.surfaces != "none") {
    const int last = scene.truth.surfaces == "all" ? seq.frames : 1;
    for (int f = 0; f < last; ++f) {
      raster::TriangleMesh posed;
      posed.faces = world.subject().rest.faces;
      PoseSurface(world.subject(), all[f], &posed.vertices);
      raster::MeshAttributes a;
      a.face_uchar["part"] = world.subject().face_part;
      raster::WritePly(dir / ("surface_" + capture::FrameName(f) + ".ply"), posed, a);
    }
  }
}

// Whether every file of a view is on disk whole (a full disk or a kill can leave none cut short
// under its final name since writes are atomic and checked, but a resumed run verifies what it keeps
// rather than trusting a name: capture/png.h).
bool ViewComplete(const Scene& scene, const fs::path& cap, const SequenceSpec& seq, const std::string& cam, int f) {
  const int w = scene.rig.width, h = scene.rig.height;
  auto whole = [&](const fs::path& p) { return capture::PngIsComplete(p, w, h); };
  if (!whole(capture::ColorPath(cap, seq.name, cam, f)) || !whole(capture::MaskPath(cap, seq.name, cam, f))) return false;
  if (scene.truth.depth && !whole(TruthViewPath(cap, seq.name, cam, "depth", f))) return false;
  if (scene.truth.labels && !whole(TruthViewPath(cap, seq.name, cam, "labels", f))) return false;
  const bool mask_effects = scene.effects.background || scene.effects.silhouette;
  if (mask_effects && !whole(TruthViewPath(cap, seq.name, cam, "mask", f))) return false;
  return true;
}

// Whether a sequence is on disk whole: every view of every frame and its truth files.
bool SequenceComplete(const Scene& scene, const fs::path& cap, const SequenceSpec& seq, const capture::Rig& rig) {
  std::error_code ec;
  const fs::path dir = TruthSequenceDir(cap, seq.name);
  for (const char* f : {"poses.csv", "joints.csv", "world_from_part.csv", "motion.bvh"})
    if (!fs::exists(dir / f, ec)) return false;
  for (int f = 0; f < seq.frames; ++f)
    for (int k = 0; k < rig.size(); ++k)
      if (!ViewComplete(scene, cap, seq, rig[k].name, f)) return false;
  return true;
}

// capture.json, what the algorithms may read about the capture (no speeds, no poses), written once
// the frames are: it lists the sequences made now and every other one of the scene already whole in
// the folder, so runs that share a folder but ask for different sequences (tests, notebooks and
// benches share a cache) never drop each other's. A lock makes the look and the write one step.
void WriteCaptureInfo(const Scene& scene, const SubjectSpec& spec, const SubjectWorld& world, const std::vector<const SequenceSpec*>& made,
                      const fs::path& cap) {
  const FileLock lock(cap / ".capture.json.lock");
  nlohmann::ordered_json info;
  info["subject"] = spec.name;
  info["fps"] = scene.fps;
  info["cameras"] = world.true_rig().size();
  info["image_width"] = scene.rig.width;
  info["image_height"] = scene.rig.height;
  // The capture area the subjects stay in: 2 m across, centred under the point the rig looks at,
  // 2 m high from the floor (the paper's setting; hulls carve it).
  const Eigen::Vector3d centre(scene.rig.look_at.x(), scene.rig.look_at.y(), 0.0);
  info["volume"] = {{"min", {centre.x() - 1.0, centre.y() - 1.0, 0.0}}, {"max", {centre.x() + 1.0, centre.y() + 1.0, 2.0}}};
  info["sequences"] = nlohmann::ordered_json::array();
  for (const SequenceSpec& s : scene.sequences) {
    if (!scene.HasSequenceForSubject(s, spec.name)) continue;
    const bool now = std::find(made.begin(), made.end(), &s) != made.end();
    if (now || SequenceComplete(scene, cap, s, world.true_rig())) info["sequences"].push_back({{"name", s.name}, {"frames", s.frames}});
  }
  info["generated_by"] = "mmt synth " + VersionString();
  WriteFileAtomic(cap / "capture.json", info.dump(2) + "\n");
}

// Every subject and sequence asked for is one of the scene's: a name typed wrong is an error, not a
// run that writes nothing and says "wrote".
void CheckRequested(const Scene& scene, const SynthOptions& o) {
  auto listed = [](const std::vector<std::string>& names) {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
  };
  std::vector<std::string> subjects, sequences;
  for (const SubjectSpec& s : scene.subjects) subjects.push_back(s.name);
  for (const SequenceSpec& s : scene.sequences) sequences.push_back(s.name);
  for (const std::string& n : o.subjects)
    if (std::find(subjects.begin(), subjects.end(), n) == subjects.end()) {
      ThrowInputError(scene.path.string(), 0, "subjects", "no subject '" + Excerpt(n) + "' (there are: " + listed(subjects) + ")");
    }
  for (const std::string& n : o.sequences)
    if (std::find(sequences.begin(), sequences.end(), n) == sequences.end()) {
      ThrowInputError(scene.path.string(), 0, "sequences", "no sequence '" + Excerpt(n) + "' (there are: " + listed(sequences) + ")");
    }
}

}  // namespace

SynthStats Synthesize(const Scene& scene, const SynthOptions& o) {
  if (o.out.empty()) throw Error("synth: no output folder");
  CheckRequested(scene, o);
  Timer total;
  SynthStats stats;
  // The images a scene's text makes changed when the area sensor became the default: folders made
  // before are made again.
  constexpr const char* kImagesVersion = "\nimages: 3 (area sensor by default, plates sampled where they bend)";
  const uint64_t scene_hash = HashString(scene.text + kImagesVersion);
  char hash_hex[32];
  std::snprintf(hash_hex, sizeof(hash_hex), "%016llx", static_cast<unsigned long long>(scene_hash));
  for (const SubjectSpec& spec : scene.subjects) {
    if (!o.subjects.empty() && std::find(o.subjects.begin(), o.subjects.end(), spec.name) == o.subjects.end()) continue;
    const fs::path cap = o.out / spec.name;
    // A folder made from another scene is regenerated from scratch.
    std::error_code ec;
    if (fs::exists(cap / "synth.json", ec)) {
      const auto j = nlohmann::json::parse(ReadTextFile(cap / "synth.json"), nullptr, false);
      if (j.is_discarded() || !j.contains("scene_hash") || j["scene_hash"] != hash_hex) {
        fs::remove_all(cap / "sequences", ec);
        fs::remove_all(cap / "truth", ec);
        fs::remove_all(cap / "background", ec);
      }
    }
    // Temporary files of a run that was killed before it could rename them are not frames:
    // remove them (complete files are only ever renamed into place).
    RemoveStaleTemporaries(cap);
    Timer t;
    SubjectWorld world(scene, spec, o.threads);
    stats.ms_subjects += t.ElapsedMs();
    ++stats.subjects;
    capture::WriteRig(world.written_rig(), capture::RigPath(cap));
    const fs::path truth = capture::TruthDir(cap);
    capture::WriteRig(world.true_rig(), truth / "rig.yaml");
    WriteFileAtomic(truth / "scene.yaml", scene.text);
    WriteSubjectTruth(world.subject(), truth);

    std::vector<const SequenceSpec*> seqs;
    int64_t total_views = 0;
    for (const SequenceSpec& s : scene.sequences) {
      if (!scene.HasSequenceForSubject(s, spec.name)) continue;
      if (!o.sequences.empty() && std::find(o.sequences.begin(), o.sequences.end(), s.name) == o.sequences.end()) continue;
      seqs.push_back(&s);
      total_views += static_cast<int64_t>(s.frames) * world.true_rig().size();
    }
    Progress progress("synth " + spec.name, total_views, nullptr);
    for (const SequenceSpec* seq : seqs) {
      const auto motion = world.Motion(*seq);
      ++stats.sequences;
      for (int f = 0; f < seq->frames; ++f) {
        bool complete = true;
        for (int k = 0; k < world.true_rig().size() && complete; ++k) complete = ViewComplete(scene, cap, *seq, world.true_rig()[k].name, f);
        ++stats.frames;
        if (complete) {
          stats.views_skipped += world.true_rig().size();
          if (o.progress) progress.Advance(world.true_rig().size());
          continue;
        }
        Timer tr;
        std::vector<ViewResult> views = world.RenderFrame(*seq, *motion, f);
        stats.ms_render_frames.push_back(tr.ElapsedMs());
        stats.ms_render += stats.ms_render_frames.back();
        tr.Reset();
        const bool mask_effects = scene.effects.background || scene.effects.silhouette;
        ParallelFor(
            static_cast<int>(views.size()),
            [&](int k) {
              const std::string& cam = world.true_rig()[k].name;
              const ViewImages& im = views[k].images;
              WriteRgb(capture::ColorPath(cap, seq->name, cam, f), im.width, im.height, im.color);
              WriteGray(capture::MaskPath(cap, seq->name, cam, f), im.width, im.height, im.mask);
              if (scene.truth.depth) WriteDepth(TruthViewPath(cap, seq->name, cam, "depth", f), im.width, im.height, im.depth);
              if (scene.truth.labels) WriteGray(TruthViewPath(cap, seq->name, cam, "labels", f), im.width, im.height, im.label);
              if (mask_effects) WriteGray(TruthViewPath(cap, seq->name, cam, "mask", f), im.width, im.height, views[k].exact_mask());
            },
            o.threads);
        stats.ms_write_frames.push_back(tr.ElapsedMs());
        stats.ms_write += stats.ms_write_frames.back();
        stats.views += static_cast<int>(views.size());
        if (o.progress) progress.Advance(static_cast<int64_t>(views.size()));
      }
      WriteSequenceTruth(world, scene, *seq, *motion, cap);
    }
    progress.Finish();
    if (scene.effects.background) {
      // The clean plates of the studios the sequences used, for background subtraction.
      for (bool platform : {false, true}) {
        SequenceSpec probe;
        probe.type = platform ? "turntable" : "motion";
        bool used = false;
        for (const SequenceSpec* q : seqs) used |= (q->type == "turntable") == platform;
        if (!used) continue;
        for (int k = 0; k < world.true_rig().size(); ++k) {
          WriteRgb(cap / "background" / (platform ? "turntable" : "studio") / (world.true_rig()[k].name + ".png"), scene.rig.width, scene.rig.height,
                   world.CleanPlate(probe, k));
        }
      }
    }
    WriteCaptureInfo(scene, spec, world, seqs, cap);
    nlohmann::ordered_json done;
    done["scene"] = scene.path.string();
    done["scene_hash"] = hash_hex;
    done["effects"] = scene.effects.Names();
    WriteFileAtomic(cap / "synth.json", done.dump(2) + "\n");
  }
  stats.ms_total = total.ElapsedMs();
  return stats;
}

}  // namespace mmt::synth
