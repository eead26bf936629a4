#include "mmt/pipeline/render_job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>
#include "mmt/body/model_io.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/png.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/finite.h"
#include "mmt/core/parallel.h"
#include "mmt/core/progress.h"
#include "mmt/core/report.h"
#include "mmt/core/resume.h"
#include "mmt/core/stats.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/eval/image_metrics.h"
#include "mmt/ibr/settings.h"
#include "mmt/model/kinematic.h"
#include "mmt/motion/model_clip.h"
#include "mmt/motion/motion_io.h"
#include "mmt/motion/retarget.h"
#include "mmt/raster/mesh_io.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/synthesize.h"
#include "mmt/viz/video.h"

namespace mmt::pipeline {
namespace fs = std::filesystem;

ibr::PartTransforms PartsFromPose(const body::BodyModel& model, const body::Pose& pose) {
  const auto parts = body::WorldFromParts(model, pose);
  ibr::PartTransforms t;
  for (int p = 0; p < body::kNumParts; ++p) t[p] = parts[p];
  return t;
}

namespace {

// MODELDIR/turntable/poses.csv: a header line, then frame, r00..r22, tx, ty, tz (x_t = pose_t x_0),
// frames from 0 in order, every value a finite number and every rotation a rotation.
std::vector<Rigid3d> ReadTurntablePoses(const fs::path& csv) {
  std::error_code ec;
  if (!fs::exists(csv, ec)) throw InputError(csv.string(), 0, "", "missing (the turntable motion of mmt model build)");
  const std::string text = ReadTextFile(csv);
  std::vector<Rigid3d> poses;
  int row = 0;
  for (std::string_view line : SplitLines(text)) {
    if (++row == 1 || line.empty()) continue;
    const auto cells = SplitFields(line);
    double v[13];
    bool numbers = cells.size() == 13;
    for (size_t i = 0; numbers && i < 13; ++i) numbers = ParseNumber(cells[i], &v[i]) == NumberStatus::kOk;
    if (!numbers || v[0] != static_cast<double>(poses.size()))
      throw InputError(csv.string(), row, "frame", "expected 13 numbers, frames in order from 0");
    Rigid3d t;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) t.rotation(i, j) = v[1 + 3 * i + j];
    t.translation = Eigen::Vector3d(v[10], v[11], v[12]);
    if (!((t.rotation.transpose() * t.rotation - Eigen::Matrix3d::Identity()).norm() < 1e-6) || !(t.rotation.determinant() > 0)) {
      throw InputError(csv.string(), row, "r00..r22", "not a rotation");
    }
    poses.push_back(t);
  }
  return poses;
}

// Whether two cameras see the same: pose, intrinsics, distortion and size.
bool SameCamera(const capture::Camera& a, const capture::Camera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.skew == b.skew &&
         a.distortion == b.distortion && a.cam_from_world.rotation == b.cam_from_world.rotation &&
         a.cam_from_world.translation == b.cam_from_world.translation;
}

std::string Frame6(int i) {
  char b[16];
  std::snprintf(b, sizeof(b), "%06d", i);
  return b;
}

// What a rendered frame contributed to the job's figures, recorded once its images are in place
// (OUT/record/NNNNNN.json): a rerun takes complete frames from it instead of rendering them again.
struct FrameRecord {
  ibr::StepTimes t;
  long long hole_pixels = 0, body_pixels = 0;
  double psnr = -1, ssim = -1;  // -1: no truth
  // Around the render: the frame's images written, its true image made and scored (synthetic
  // captures), its video frame encoded, and the whole frame's wall time (0 in older records).
  double ms_write = 0, ms_truth = 0, ms_video = 0, ms_wall = 0;
};

nlohmann::json ToJson(const FrameRecord& r) {
  return {{"ms_total", r.t.ms_total}, {"ms_step1", r.t.ms_step1},     {"ms_step2", r.t.ms_step2},     {"ms_step3", r.t.ms_step3},
          {"ms_step4", r.t.ms_step4}, {"hole_pixels", r.hole_pixels}, {"body_pixels", r.body_pixels}, {"psnr_db", r.psnr},
          {"ssim", r.ssim},           {"ms_write", r.ms_write},       {"ms_truth", r.ms_truth},       {"ms_video", r.ms_video},
          {"ms_wall", r.ms_wall}};
}

bool ReadFrameRecord(const fs::path& file, FrameRecord* r) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return false;
  try {
    r->t.ms_total = j.at("ms_total").get<double>();
    r->t.ms_step1 = j.at("ms_step1").get<double>();
    r->t.ms_step2 = j.at("ms_step2").get<double>();
    r->t.ms_step3 = j.at("ms_step3").get<double>();
    r->t.ms_step4 = j.at("ms_step4").get<double>();
    r->hole_pixels = j.at("hole_pixels").get<long long>();
    r->body_pixels = j.at("body_pixels").get<long long>();
    r->psnr = j.at("psnr_db").get<double>();
    r->ssim = j.at("ssim").get<double>();
    r->ms_write = j.value("ms_write", 0.0);
    r->ms_truth = j.value("ms_truth", 0.0);
    r->ms_video = j.value("ms_video", 0.0);
    r->ms_wall = j.value("ms_wall", 0.0);
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  return true;
}

// Every setting and input that changes a rendered frame.
ResumeStamp RenderStamp(const RenderJobOptions& o, const fs::path& mesh_ply, const fs::path& model_yaml, int frames) {
  ResumeStamp st;
  st.Add("stage", "render");
  st.AddFile("mesh", mesh_ply);
  st.AddFile("model", model_yaml);
  st.AddFile("rig", capture::RigPath(o.capture));
  st.AddFile("capture.json", o.capture / "capture.json");
  if (!o.truth && o.source_motion.empty()) st.AddFile("turntable", o.model_dir / "turntable" / "poses.csv");
  if (o.truth) st.AddFile("source_poses", capture::TruthDir(o.capture) / o.sequence / "poses.csv");
  if (!o.source_motion.empty()) st.AddFile("source_motion", o.source_motion);
  st.AddFile("motion", o.motion);
  st.Add("sequence", o.sequence);
  st.Add("camera", o.camera);
  if (o.camera.rfind("rig:", 0) != 0 && o.camera != "orbit") st.AddFile("camera_file", o.camera);
  st.Add("source_frames", std::to_string(o.source_frames));
  st.Add("frames", std::to_string(frames));  // the orbit goes once around over them
  const ibr::RenderOptions& r = o.render;
  for (const auto& [name, value] : ibr::UsedRenderSettings(r)) st.Add(name, value);
  for (int a = 0; a < 3; ++a) {
    st.Add("light_direction", r.light_direction[a]);
    st.Add("background", r.background[a]);
  }
  st.Add("truth_supersample", std::to_string(o.truth_supersample));
  st.Add("background_image", r.background_image ? "yes" : "no");
  st.Add("video", o.video ? "1" : "0");
  return st;
}

}  // namespace

ibr::SourceSet LoadSources(const fs::path& capture, const std::string& sequence, const body::BodyModel& model, bool truth, const fs::path& model_dir,
                           const fs::path& source_motion, int frames) {
  const capture::CaptureFolder cap(capture);
  const int total = cap.Sequence(sequence).frames;
  const int J = frames <= 0 || frames > total ? total : frames;
  std::vector<int> chosen;
  for (int j = 0; j < J; ++j) chosen.push_back(static_cast<int>(static_cast<long long>(j) * total / J));
  ibr::SourceSet s;
  s.rig = cap.rig();
  // The subject's parts in every chosen frame.
  std::vector<Rigid3d> turntable;
  std::vector<body::Pose> motion;
  const fs::path poses_csv = capture::TruthDir(capture) / sequence / "poses.csv";
  if (!truth) {
    if (!source_motion.empty()) {
      motion = motion::RetargetToModel(motion::LoadMotion(source_motion), model);
      if (static_cast<int>(motion.size()) < total) {
        throw InputError(source_motion.string(), 0, "", std::to_string(motion.size()) + " frames, the source sequence has " + std::to_string(total));
      }
    } else {
      turntable = ReadTurntablePoses(model_dir / "turntable" / "poses.csv");
      if (static_cast<int>(turntable.size()) < total) {
        throw InputError((model_dir / "turntable" / "poses.csv").string(), 0, "frame",
                         std::to_string(turntable.size()) + " frames, the source sequence has " + std::to_string(total) +
                             " (another sequence? give --source-motion)");
      }
    }
  }
  for (int j : chosen) {
    if (truth) {
      body::Pose pose;
      if (!body::ReadPoseRow(poses_csv, j, &pose)) throw InputError(poses_csv.string(), 0, "frame", "no row for frame " + std::to_string(j));
      s.frames.push_back(PartsFromPose(model, pose));
    } else if (!motion.empty()) {
      s.frames.push_back(PartsFromPose(model, motion[j]));
    } else {
      ibr::PartTransforms t;
      t.fill(turntable[j]);
      s.frames.push_back(t);
    }
    const capture::FrameImages im = cap.LoadFrame(sequence, j, /*color=*/true);
    s.images.push_back(im.color);
  }
  return s;
}

capture::Camera VirtualCamera(const std::string& spec, const capture::Rig& rig, const Eigen::Vector3d& subject, int frame, int frames) {
  if (spec.rfind("rig:", 0) == 0) {
    const std::string k = spec.substr(4);
    char* end = nullptr;
    const long i = std::strtol(k.c_str(), &end, 10);
    if (k.empty() || *end || i < 0 || i >= rig.size()) {
      throw Error("--camera " + spec + ": the source rig has cameras rig:0 .. rig:" + std::to_string(rig.size() - 1));
    }
    return rig.cameras[i];
  }
  if (spec == "orbit") {
    capture::Camera c = rig.cameras.front();
    c.name = "orbit";
    const double az = -M_PI / 2 + 2 * M_PI * frame / std::max(1, frames);
    const Eigen::Vector3d target(subject.x(), subject.y(), 1.0);
    c.cam_from_world = capture::LookAt(target + Eigen::Vector3d(3.2 * std::cos(az), 3.2 * std::sin(az), 0.3), target);
    return c;
  }
  const capture::Rig file = capture::ReadRig(spec);
  if (file.cameras.empty()) throw InputError(spec, 0, "num_cameras", "no camera");
  return file.cameras.front();
}

RenderJobResult RunRenderJob(const RenderJobOptions& o) {
  Timer phase_timer;
  if (o.out.empty()) throw Error("render: --out is needed");
  o.render.Check();
  if (o.truth_supersample < 0 || o.truth_supersample > 32) throw Error("render: truth_supersample must be 0 to 32");
  const fs::path mesh_ply = o.truth ? capture::TruthDir(o.capture) / "subject.ply" : o.model_dir / "mesh.ply";
  const fs::path model_yaml = o.truth ? capture::TruthDir(o.capture) / "model.yaml" : o.model_dir / "model.yaml";
  const capture::CaptureFolder source_capture(o.capture);
  const int source_total = source_capture.Sequence(o.sequence).frames;  // named before anything is written
  const body::BodyModel model = body::ReadBodyModel(model_yaml);
  if (!o.truth) capture::CheckModelSubject(model.name, model_yaml, source_capture);  // the model must be of whom the source images show
  const raster::SkinnedMesh mesh = raster::ReadSkinnedMesh(mesh_ply, "make it with mmt mesh --model DIR");
  const std::vector<body::Pose> target = motion::RetargetToModel(motion::LoadMotion(o.motion), model);
  if (target.empty()) throw InputError(o.motion.string(), 0, "", "no frames");
  CheckAllFinite(target, "render: " + o.motion.string(), "frame");
  const int frames = o.max_frames > 0 ? std::min<int>(o.max_frames, static_cast<int>(target.size())) : static_cast<int>(target.size());
  // A bad --camera is named before anything is written; its size is the frames'.
  const capture::Camera first_camera = VirtualCamera(o.camera, source_capture.rig(), Eigen::Vector3d::Zero(), 0, frames);
  // Frames a killed (or earlier) run of the same settings completed are kept; the sources and the
  // renderer's depth maps are made only when a frame is left to render.
  // Under several ranks (docs/scale.md) the frames are work items in chunks: rank 0 prepares the
  // folder before it serves them, every rank renders the chunks it is given (each frame's images
  // and record written as alone), and rank 0 then writes the video and render.json from them.
  const int rank = dist::Current().rank;
  const bool spread = dist::ItemRanks() > 1;
  const bool writer = dist::WritesOutputs();
  const fs::path record = o.out / "record";
  if (writer) {
    RemoveStaleTemporaries(o.out);
    const std::vector<fs::path> outputs = {o.out / "frames",    o.out / "holes",       o.out / "provenance",   o.out / "parts", o.out / "truth",
                                           o.out / "video.mp4", o.out / "render.json", o.out / "cameras.yaml", record};
    ResumeOrStartOver(o.out / "resume.txt", RenderStamp(o, mesh_ply, model_yaml, frames), outputs);
  }
  // A frame is kept when its record and every image of it are there whole (capture/png.h).
  auto complete = [&](int i, FrameRecord* rec) {
    if (!ReadFrameRecord(record / (Frame6(i) + ".json"), rec)) return false;
    auto whole = [&](const char* sub) { return capture::PngIsComplete(o.out / sub / (Frame6(i) + ".png"), first_camera.width, first_camera.height); };
    for (const char* sub : {"frames", "holes", "provenance", "parts"})
      if (!whole(sub)) return false;
    return rec->psnr < 0 || whole("truth");
  };
  std::vector<FrameRecord> records(frames);
  std::vector<bool> done(frames);
  int resumed = 0;
  for (int i = 0; i < frames; ++i) resumed += done[i] = complete(i, &records[i]);
  const capture::Rig rig = source_capture.rig();
  const int source_frames = o.source_frames <= 0 || o.source_frames > source_total ? source_total : o.source_frames;
  std::optional<ibr::SourceSet> sources;
  std::optional<ibr::Renderer> renderer;
  RenderJobResult res;
  res.phases_ms.emplace_back("load", phase_timer.ElapsedMs());
  // The sources and the renderer's depth maps, once on each rank with a frame to render.
  auto make_renderer = [&] {
    if (renderer) return;
    Timer t;
    sources.emplace(LoadSources(o.capture, o.sequence, model, o.truth, o.model_dir, o.source_motion, o.source_frames));
    std::printf("render: %d source images (%d frames x %d cameras), %d faces, %d target frames%s\n", sources->num_frames() * sources->num_cameras(),
                sources->num_frames(), sources->num_cameras(), mesh.rest.num_faces(), frames, dist::RankLabel(rank).c_str());
    std::fflush(stdout);
    res.phases_ms.emplace_back("sources", t.ElapsedMs());
    renderer.emplace(mesh, *sources, o.render);
    res.phases_ms.emplace_back("setup", renderer->ms_setup());
  };
  if (resumed < frames && !spread) make_renderer();
  if (resumed > 0 && writer) std::printf("render: %d of %d frames complete in %s, %d to render\n", resumed, frames, o.out.c_str(), frames - resumed);
  // A synthetic capture knows its world (truth/scene.yaml and the subject): the exact image of the
  // subject in each target pose from the same camera goes beside each frame, with PSNR and SSIM.
  std::unique_ptr<synth::Scene> world_scene;
  std::unique_ptr<synth::SubjectWorld> world;
  std::vector<body::Pose> true_poses;
  const fs::path truth_scene = capture::TruthDir(o.capture) / "scene.yaml";
  if (fs::exists(truth_scene)) {
    const std::string& subject = source_capture.subject();
    world_scene = std::make_unique<synth::Scene>(synth::LoadScene(truth_scene));
    for (const auto& spec : world_scene->subjects)
      if (spec.name == subject) world = std::make_unique<synth::SubjectWorld>(*world_scene, spec, o.render.threads);
    if (world) {
      const body::BodyModel& true_model = world->subject().model;
      body::Pose p0;
      if (o.truth) {
        true_poses = target;
      } else if (body::ReadPoseRow(capture::TruthDir(o.capture) / o.sequence / "poses.csv", 0, &p0)) {
        // The true subject with every part turned as the model's part is: a model's rest frame is
        // the world of the source sequence's frame 0, where the true subject stands in pose p0.
        const auto w0 = body::WorldFromParts(true_model, p0);
        for (const body::Pose& p : target) {
          const auto e = body::WorldFromParts(model, p);
          std::array<Eigen::Matrix3d, body::kNumParts> r;
          for (int k = 0; k < body::kNumParts; ++k) r[k] = e[k].rotation * w0[k].rotation;
          const Eigen::Vector3d root = e[body::kTorso] * (w0[body::kTorso] * true_model.root_in_rest);
          true_poses.push_back(body::PoseFromPartRotations(true_model, root, r));
        }
      } else {
        true_poses = motion::RetargetToModel(motion::LoadMotion(o.motion), true_model);
      }
    }
  }
  auto world_model_ready = [&](int i) { return world && i < static_cast<int>(true_poses.size()); };
  std::unique_ptr<viz::VideoWriter> video;
  std::unique_ptr<synth::ViewRenderer> truth_renderer;
  std::optional<Progress> progress;
  const int num_cameras = rig.size();
  auto frame_camera = [&](int i) {
    const Eigen::Vector3d root(target[i][0], target[i][1], target[i][2]);
    capture::Camera cam = VirtualCamera(o.camera, rig, root, i, frames);
    cam.name = "frame" + Frame6(i);
    return cam;
  };
  // One frame rendered, its images written and, last, its record; the video frame added when
  // the video is made as the frames come.
  auto render_frame = [&](int i, bool add_video) {
    make_renderer();
    const capture::Camera cam = frame_camera(i);
    FrameRecord& rec = records[i];
    Timer wall;
    CheckFinite(cam.cam_from_world, "render", "virtual camera of frame", i);
    const ibr::RenderedFrame f = renderer->Render(cam, PartsFromPose(model, target[i]), &rec.t);
    rec.hole_pixels = f.hole_pixels;
    rec.body_pixels = f.body_pixels;
    Timer phase;
    // Provenance, exactly decodable: red = source camera + 1, green = source frame (of the J
    // chosen), blue = 255 where a source fed the pixel; and the mesh in the target pose from the
    // same camera, by part.
    Image8 prov(f.color.width, f.color.height, 3), parts(f.color.width, f.color.height, 3);
    for (size_t p = 0; p < f.provenance.size(); ++p) {
      if (f.provenance[p] >= 0) {
        prov.data[3 * p + 0] = static_cast<uint8_t>(f.provenance[p] % num_cameras + 1);
        prov.data[3 * p + 1] = static_cast<uint8_t>(f.provenance[p] / num_cameras);
        prov.data[3 * p + 2] = 255;
      }
      if (f.part.data[p]) {
        const auto c = model::PartColor(f.part.data[p] - 1);
        for (int ch = 0; ch < 3; ++ch) parts.data[3 * p + ch] = c[ch];
      }
    }
    rec.ms_write = phase.ElapsedMs();
    phase.Reset();
    Image8 truth;
    if (world_model_ready(i)) {
      std::vector<Eigen::Vector3f> v;
      synth::PoseSurface(world->subject(), true_poses[i], &v);
      // The true camera's studio plate is made once while the camera stays where it is (rig:K).
      if (!truth_renderer || !SameCamera(truth_renderer->camera(), cam)) {
        synth::SequenceSpec plain;  // a studio without the turntable's platform
        plain.type = "file";
        synth::Sensor sensor = world_scene->sensor;
        if (o.truth_supersample > 0) sensor.supersample = o.truth_supersample;
        truth_renderer = std::make_unique<synth::ViewRenderer>(cam, world->studio(plain), sensor, o.render.threads);
      }
      synth::ViewImages im;
      truth_renderer->Render(world->subject(), v, nullptr, nullptr, nullptr, &im);
      truth = Image8(im.width, im.height, 3);
      Image8 mask(im.width, im.height, 1);
      truth.data = im.color;
      mask.data = im.mask;
      rec.psnr = eval::MaskedPsnr(f.color, truth, mask);
      rec.ssim = eval::MaskedSsim(f.color, truth, mask);
    }
    rec.ms_truth = phase.ElapsedMs();
    phase.Reset();
    // The images encoded side by side (PNG encoding is most of the writing).
    std::vector<std::pair<const Image8*, const char*>> images = {{&f.color, "frames"}, {&f.hole, "holes"}, {&prov, "provenance"}, {&parts, "parts"}};
    if (!truth.data.empty()) images.emplace_back(&truth, "truth");
    ParallelFor(
        static_cast<int>(images.size()), [&](int k) { capture::WriteImagePng(*images[k].first, o.out / images[k].second / (Frame6(i) + ".png")); },
        o.render.threads);
    rec.ms_write += phase.ElapsedMs();
    phase.Reset();
    if (add_video) {
      if (!video) video = std::make_unique<viz::VideoWriter>(o.out / "video.mp4", f.color.width, f.color.height, 30.0);
      viz::RgbImage rgb{f.color.width, f.color.height, f.color.data};
      video->Add(rgb);
    }
    rec.ms_video = phase.ElapsedMs();
    rec.ms_wall = wall.ElapsedMs();
    for (const double v : {rec.t.ms_total, rec.t.ms_step1, rec.t.ms_step2, rec.t.ms_step3, rec.t.ms_step4, rec.psnr, rec.ssim})
      CheckFinite(v, "render", "measure of frame", i);
    // The frame is complete once its record is in place.
    WriteFileAtomic(record / (Frame6(i) + ".json"), ToJson(rec).dump() + "\n");
    if (progress) progress->Advance();
  };
  fs::create_directories(o.out);
  phase_timer.Reset();
  if (spread) {
    // Chunks of consecutive frames (a rank's truth plate and caches stay warm along one), about
    // four a rank so that the last ones even out the ranks' finishing times.
    const int chunk = std::max(1, frames / (4 * dist::ItemRanks()));
    std::vector<dist::WorkItem> items;
    std::vector<std::pair<int, int>> ranges;
    for (int a = 0; a < frames; a += chunk) {
      const int b = std::min(frames, a + chunk);
      int left = 0;
      for (int i = a; i < b; ++i) left += !done[i];
      ranges.emplace_back(a, b);
      items.push_back({"render " + o.camera + " frames " + std::to_string(a) + "-" + std::to_string(b - 1), static_cast<double>(left)});
    }
    dist::RunItems(items, [&](int c) {
      for (int i = ranges[c].first; i < ranges[c].second; ++i)
        if (!done[i]) render_frame(i, false);
      std::printf("render: frames %d-%d%s\n", ranges[c].first, ranges[c].second - 1, dist::RankLabel(rank).c_str());
      std::fflush(stdout);
      return std::string();
    });
    if (!writer) return {};  // rank 0 writes the video and render.json
    for (int i = 0; i < frames; ++i) {
      done[i] = complete(i, &records[i]);
      if (!done[i]) throw Error("render: frame " + std::to_string(i) + " of " + o.out.string() + " is not complete after its work item");
    }
  }
  capture::Rig virtual_cameras;
  if (resumed < frames && !spread) progress.emplace("render", frames - resumed);
  for (int i = 0; i < frames; ++i) {
    virtual_cameras.cameras.push_back(frame_camera(i));
    if (done[i]) {
      if (o.video) {
        const Image8 frame = capture::ReadColorImage(o.out / "frames" / (Frame6(i) + ".png"));
        if (!video) video = std::make_unique<viz::VideoWriter>(o.out / "video.mp4", frame.width, frame.height, 30.0);
        video->Add(viz::RgbImage{frame.width, frame.height, frame.data});
      }
      continue;
    }
    render_frame(i, o.video);
  }
  if (progress) progress->Finish();
  if (video) video->Close();
  res.phases_ms.emplace_back("frames", phase_timer.ElapsedMs());
  res.ms_setup = renderer ? renderer->ms_setup() : 0.0;  // this rank's
  std::vector<double> psnr, ssim, total, s1, s2, s3, s4, write, truth_ms, video_ms, wall;
  long long holes = 0, body_px = 0;
  for (const FrameRecord& rec : records) {
    total.push_back(rec.t.ms_total);
    if (rec.ms_wall > 0) {
      write.push_back(rec.ms_write);
      truth_ms.push_back(rec.ms_truth);
      video_ms.push_back(rec.ms_video);
      wall.push_back(rec.ms_wall);
    }
    s1.push_back(rec.t.ms_step1);
    s2.push_back(rec.t.ms_step2);
    s3.push_back(rec.t.ms_step3);
    s4.push_back(rec.t.ms_step4);
    holes += rec.hole_pixels;
    body_px += rec.body_pixels;
    if (rec.psnr >= 0) {
      psnr.push_back(rec.psnr);
      ssim.push_back(rec.ssim);
    }
  }
  res.frames = frames;
  res.hole_fraction = body_px ? static_cast<double>(holes) / body_px : 0.0;
  res.ms_per_frame = Median(total);
  res.median.ms_step1 = Median(s1);
  res.median.ms_step2 = Median(s2);
  res.median.ms_step3 = Median(s3);
  res.median.ms_step4 = Median(s4);
  res.ms_write_per_frame = Median(write);
  res.ms_truth_per_frame = Median(truth_ms);
  res.ms_video_per_frame = Median(video_ms);
  res.ms_wall_per_frame = Median(wall);
  BenchReport r;
  r.stage = "render";
  r.scene = o.capture.string() + "/" + o.sequence;
  r.SetConfig("model", o.truth ? std::string("truth") : o.model_dir.string());
  r.SetConfig("motion", o.motion.string());
  r.SetConfig("camera", o.camera);
  res.requested = ibr::RequestedRenderSettings(o.render);
  res.used = ibr::UsedRenderSettings(o.render);
  r.requested = res.requested;
  for (const auto& [name, value] : res.used) r.SetConfig(name, ConfigValueOfText(value));
  r.SetConfig("source_frames", static_cast<int64_t>(source_frames));
  r.SetMetric("frames", frames);
  r.SetMetric("resumed_frames", resumed);
  r.SetMetric("hole_fraction", res.hole_fraction);
  r.SetMetric("ms_per_frame", res.ms_per_frame);
  if (!psnr.empty()) {
    double a = 0, b = 0;
    for (size_t i = 0; i < psnr.size(); ++i) {
      a += psnr[i] / psnr.size();
      b += ssim[i] / ssim.size();
    }
    r.SetMetric("psnr_db", a);
    r.SetMetric("ssim", b);
    res.psnr_db = a;
    res.ssim = b;
    for (size_t i = 0; i < psnr.size(); ++i) r.SetMetric("psnr_db.frame" + std::to_string(i), psnr[i]);
  }
  r.SetMetric("ms_step1", res.median.ms_step1);
  r.SetMetric("ms_step2", res.median.ms_step2);
  r.SetMetric("ms_step3", res.median.ms_step3);
  r.SetMetric("ms_step4", res.median.ms_step4);
  // Around the render, medians over the frames whose records hold them (the render's own time is
  // ms_per_frame): PNG writing, the true image, the video frame, and the frame's whole wall time.
  r.SetMetric("ms_write_per_frame", res.ms_write_per_frame);
  r.SetMetric("ms_truth_per_frame", res.ms_truth_per_frame);
  r.SetMetric("ms_video_per_frame", res.ms_video_per_frame);
  r.SetMetric("ms_wall_per_frame", res.ms_wall_per_frame);
  for (const auto& [phase, ms] : res.phases_ms) r.SetTiming(phase, ms);
  capture::WriteRig(virtual_cameras, o.out / "cameras.yaml");  // the virtual camera of every frame
  WriteJson(r, o.out / "render.json");
  res.written = {o.out / "frames", o.out / "provenance", o.out / "holes", o.out / "parts", o.out / "cameras.yaml", o.out / "render.json"};
  if (!psnr.empty()) res.written.push_back(o.out / "truth");
  if (video) res.written.push_back(o.out / "video.mp4");
  return res;
}

}  // namespace mmt::pipeline
