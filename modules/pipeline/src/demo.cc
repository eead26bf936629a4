#include "mmt/pipeline/demo.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/bytes.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/core/version.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/eval/model_eval.h"
#include "mmt/model/kinematic.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/retarget.h"
#include "mmt/pipeline/mesh_job.h"
#include "mmt/pipeline/model_builds.h"
#include "mmt/pipeline/transfer.h"
#include "mmt/synth/synthesize.h"
#include "mmt/synth/throughput.h"
#include "mmt/track/track.h"
#include "mmt/viz/capture_view.h"
#include "mmt/viz/display.h"
#include "mmt/viz/hull_view.h"
#include "mmt/viz/offscreen.h"
#include "mmt/viz/video.h"
#include "pictures.h"

namespace mmt::pipeline {
namespace fs = std::filesystem;

void DemoOptions::Check() const {
  if (out_dir.empty()) throw Error("demo options: out_dir: empty");
}

namespace {

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

// What the steps of one run share: its options and scene, the report and files it adds to, and
// what each step hands on.
struct Run {
  Run(const DemoOptions& options, const synth::Scene& s) : o(options), scene(s) {}
  const DemoOptions& o;
  const synth::Scene& scene;
  BenchReport rep;
  std::vector<std::string> files;  // written into o.out_dir, for the report's list
  synth::SynthOptions synth;  // the captures: synth.out / <subject>
  synth::SynthStats synth_stats;
  const synth::SequenceSpec* shown = nullptr;  // the sequence of the video and the BVH round trip

  // Under several ranks (docs/scale.md) rank 0 alone writes the run folder's own files; every
  // rank runs the work items of each step.
  bool writer = dist::WritesOutputs();

  fs::path CaptureOf(int s) const { return synth.out / scene.subjects[s].name; }
  fs::path ModelOf(int s) const { return o.out_dir / "model" / scene.subjects[s].name; }
};

// A transfer: the target subject performs the performer's tracked motion.
struct Pair {
  int target, performer;
  const synth::SequenceSpec* motion;
};

struct Models {
  std::vector<bool> need_model, need_mesh;
  std::vector<eval::ModelAccuracy> accuracy;
  std::vector<double> ms;
  std::vector<mesh::SurfaceReport> mesh;
};

// Each performer's motion, tracked with its own estimated model from no guess.
struct Tracked {
  fs::path bvh;
  track::TrackAccuracy acc;
  bool has_truth = false;
  double ms_per_frame = 0;
  int lost = 0;
};

// config.json (the settings and how to reproduce the run) and the scene beside it.
void StartRunFolder(Run* run) {
  const DemoOptions& o = run->o;
  BenchReport& rep = run->rep;
  rep.stage = "demo";
  rep.scene = o.scene.string();
  rep.SetConfig("quick", o.quick);
  rep.SetConfig("render", o.render);
  rep.SetConfig("threads", static_cast<int64_t>(o.threads));
  rep.SetConfig("version", VersionString());
  nlohmann::ordered_json cfg;
  cfg["command"] = "mmt demo";
  cfg["scene"] = o.scene.string();
  // The folder alone reproduces the run: its scene.yaml and these settings.
  cfg["reproduce"] = std::string("mmt demo --scene <this folder>/scene.yaml --out <new folder>") + (o.quick ? " --quick" : "") +
                     (o.threads ? " --threads " + std::to_string(o.threads) : "") + (o.render ? "" : " --no-render");
  for (const auto& kv : rep.config) std::visit([&](const auto& x) { cfg[kv.first] = x; }, kv.second);  // clang 14 captures no structured binding
  WriteFileAtomic(o.out_dir / "config.json", cfg.dump(2) + "\n");
  WriteFileAtomic(o.out_dir / "scene.yaml", run->scene.text);
  run->files = {"config.json", "scene.yaml"};
}

// 1. The synthetic capture: every subject, sequence and camera.
void SynthesizeCaptures(Run* run) {
  const synth::Scene& scene = run->scene;
  BenchReport& rep = run->rep;
  Timer t;
  synth::SynthOptions& so = run->synth;
  so.out = run->o.out_dir / "captures";
  so.threads = run->o.threads;
  // What the transfers need: turntables, exercises, throws and kung fu (not the walks).
  for (const auto& q : scene.sequences)
    if (q.type == "turntable" || q.type == "exercise" || q.type == "throw" || q.type == "kungfu") so.sequences.push_back(q.name);
  if (dist::ItemRanks() > 1) {
    // Under several ranks (docs/scale.md) each subject is a work item: one writer a capture folder.
    std::vector<dist::WorkItem> items;
    for (const auto& s : scene.subjects) items.push_back({"demo: synthesise " + s.name, 1});
    const std::vector<dist::ItemRun> runs = dist::RunItems(items, [&](int i) {
      synth::SynthOptions one = so;
      one.subjects = {scene.subjects[i].name};
      one.progress = false;
      const synth::SynthStats st = synth::Synthesize(scene, one);
      std::printf("demo: synthesised %s, %d views in %.0f s (rank %d)\n", scene.subjects[i].name.c_str(), st.views, st.ms_total / 1000,
                  dist::Current().rank);
      std::fflush(stdout);
      ByteWriter w;
      for (int v : {st.subjects, st.sequences, st.frames, st.views, st.views_skipped}) w.Put(v);
      for (double v : {st.ms_total, st.ms_subjects, st.ms_render, st.ms_write}) w.Put(v);
      w.PutVector(st.ms_render_frames);
      w.PutVector(st.ms_write_frames);
      return w.bytes();
    });
    synth::SynthStats& st = run->synth_stats;
    for (const dist::ItemRun& r : runs) {  // none on the other ranks: rank 0 reports
      ByteReader in(r.result);
      for (int* v : {&st.subjects, &st.sequences, &st.frames, &st.views, &st.views_skipped}) *v += in.Get<int>();
      for (double* v : {&st.ms_total, &st.ms_subjects, &st.ms_render, &st.ms_write}) *v += in.Get<double>();
      for (double v : in.GetVector<double>()) st.ms_render_frames.push_back(v);
      for (double v : in.GetVector<double>()) st.ms_write_frames.push_back(v);
    }
  } else {
    run->synth_stats = synth::Synthesize(scene, so);
  }
  const synth::SynthStats& st = run->synth_stats;
  rep.SetMetric("subjects", st.subjects);
  rep.SetMetric("sequences", st.sequences);
  rep.SetMetric("frames", st.frames);
  rep.SetMetric("views", st.views + st.views_skipped);
  rep.SetTiming("synth", t.ElapsedMs());
  rep.SetTiming("synth_subjects", st.ms_subjects);
  rep.SetTiming("synth_render", st.ms_render);
  rep.SetTiming("synth_write", st.ms_write);
  run->files.push_back("captures/");
}

// 2. Each subject (columns) from two cameras (rows), turntable frame 0 or the first sequence's,
//    cropped to the middle half of the image where the subject stands; 3. a video of the last
//    synthesised sequence (a motion, when there is one) from camera 0.
void WritePictures(Run* run) {
  const synth::Scene& scene = run->scene;
  const DemoOptions& o = run->o;
  const synth::SynthOptions& so = run->synth;
  Timer t;
  const synth::SequenceSpec& first = scene.sequences.front();
  const int cam_b = scene.rig.num_cameras > 2 ? scene.rig.num_cameras / 4 : scene.rig.num_cameras - 1;
  std::vector<cv::Mat> rows;
  for (int k : {0, cam_b}) {
    std::vector<cv::Mat> tiles;
    for (const synth::SubjectSpec& s : scene.subjects) {
      char cam[16];
      std::snprintf(cam, sizeof(cam), "cam%02d", k);
      cv::Mat img = MiddleHalf(ReadBgr(capture::ColorPath(so.out / s.name, first.name, cam, 0)));
      cv::putText(img, s.name + " " + cam, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.25 + 0.35 * img.cols / 320.0, cv::Scalar(255, 255, 255), 1,
                  cv::LINE_AA);
      tiles.push_back(img);
    }
    cv::Mat row;
    cv::hconcat(tiles, row);
    rows.push_back(row);
  }
  cv::Mat subjects;
  cv::vconcat(rows, subjects);
  WritePngAtomic(o.out_dir / "subjects.png", subjects);
  run->files.push_back("subjects.png");

  run->shown = &first;
  for (const auto& q : scene.sequences)
    if (std::find(so.sequences.begin(), so.sequences.end(), q.name) != so.sequences.end()) run->shown = &q;
  const synth::SequenceSpec& shown = *run->shown;
  const fs::path cap0 = run->CaptureOf(0);
  {
    viz::VideoWriter video(o.out_dir / (shown.name + "_cam00.mp4"), scene.rig.width, scene.rig.height, scene.fps);
    for (int f = 0; f < shown.frames; ++f) {
      const Image8 rgb = capture::ReadColorImage(capture::ColorPath(cap0, shown.name, "cam00", f));
      video.Add(viz::RgbImage{rgb.width, rgb.height, rgb.data});
    }
    video.Close();
    run->rep.SetConfig("video_codec", std::string(video.codec()));
  }
  run->files.push_back(shown.name + "_cam00.mp4");
  run->rep.SetTiming("pictures", t.ElapsedMs());
}

// 4. The true motion of the shown sequence read back from its BVH onto the subject's model.
void CheckMotionRoundTrip(Run* run) {
  const synth::Scene& scene = run->scene;
  Timer t;
  const fs::path truth = capture::TruthDir(run->CaptureOf(0)) / run->shown->name;
  const body::BodyModel model = body::MakeBodyModel(scene.subjects.front().dims, scene.subjects.front().name);
  const std::vector<body::Pose> back = motion::RetargetToModel(motion::ReadBvh(truth / "motion.bvh"), model);
  std::vector<std::string> lines;
  const std::string csv = ReadTextFile(truth / "poses.csv");  // SplitLines views into it
  for (const auto l : SplitLines(csv)) lines.emplace_back(l);
  double err = 0;
  for (size_t f = 0; f + 1 < lines.size() && f < back.size(); ++f) {
    body::Pose p;
    size_t pos = 0;
    const std::string& l = lines[f + 1];
    for (int c = 0; c < 2 + body::kNumDof; ++c) {
      const size_t comma = l.find(',', pos);
      const std::string cell = l.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      if (c >= 2) p[c - 2] = std::stod(cell);
      pos = comma + 1;
    }
    err = std::max(err, body::MaxJointSiteDistance(model, p, back[f]));
  }
  run->rep.SetMetric("bvh_roundtrip_err_m", err);
  run->rep.SetTiming("motion_roundtrip", t.ElapsedMs());
}

// 5. The VTK view of the first subject's capture.
void WriteSnapshot(Run* run) {
  Timer t;
  viz::CaptureViewOptions vo;
  vo.capture = run->CaptureOf(0);
  vo.sequence = run->scene.sequences.front().name;
  const viz::CaptureView view = viz::BuildCaptureView(vo);
  viz::RenderSnapshot(view.scene, view.camera, 1280, 896, run->o.out_dir / "snapshot.png");
  run->files.push_back("snapshot.png");
  run->rep.SetTiming("snapshot", t.ElapsedMs());
}

// The transfers of figure 6: the first subject performs the second's throw, the second the
// first's kung fu (subjects taken in turn; one subject performs its own).
std::vector<Pair> PlanTransfers(const synth::Scene& scene) {
  std::vector<Pair> pairs;
  const int ns = static_cast<int>(scene.subjects.size());
  for (int i = 0; i < 2; ++i) {
    const char* type = i == 0 ? "throw" : "kungfu";
    const synth::SequenceSpec* m = nullptr;
    for (const auto& q : scene.sequences)
      if (q.type == type && !m) m = &q;
    if (m) pairs.push_back({i % ns, (i + 1) % ns, m});
  }
  return pairs;
}

// 6a. Kinematic models (turntable shape, joints from the exercises) of every subject the transfers
//     need, against the truth; then the meshes of the targets.
Models BuildSubjectModels(const std::vector<Pair>& pairs, Run* run) {
  const synth::Scene& scene = run->scene;
  const DemoOptions& o = run->o;
  BenchReport& rep = run->rep;
  const int ns = static_cast<int>(scene.subjects.size());
  Models m;
  m.need_model.assign(ns, false);
  m.need_mesh.assign(ns, false);
  for (const Pair& p : pairs) m.need_model[p.target] = m.need_model[p.performer] = m.need_mesh[p.target] = true;
  m.accuracy.resize(ns);
  m.ms.assign(ns, 0);
  Timer t;
  std::vector<int> jobs;
  for (int s = 0; s < ns; ++s)
    if (m.need_model[s]) jobs.push_back(s);
  if (dist::ItemRanks() > 1) {
    // Under several ranks (docs/scale.md) every turntable and every exercise is a work item.
    std::vector<ModelJob> model_jobs;
    for (int s : jobs) {
      model::BuildOptions bo = o.quick ? QuickModelOptions() : model::BuildOptions{};
      bo.threads = o.threads;
      bo.progress = false;
      model_jobs.push_back({scene.subjects[s].name, [run, s] { return run->CaptureOf(s); }, run->ModelOf(s), bo});
    }
    const std::vector<BuiltModel> built = pipeline::BuildModels(model_jobs);
    for (size_t k = 0; k < built.size(); ++k) {  // rank 0 alone has them
      const int s = jobs[k];
      m.ms[s] = built[k].ms_total;
      m.accuracy[s] = eval::EvaluateKinematicModel(capture::CaptureFolder(built[k].capture_dir), built[k].model);
      std::printf("demo: model of %s: joint error %.1f mm mean, %.0f s\n", scene.subjects[s].name.c_str(), m.accuracy[s].joint_err_mm_mean,
                  m.ms[s] / 1000);
    }
  } else {
    // Two subjects at a time, one thread each: a build keeps about 1.6 of two cores busy alone.
    const int cores = ThreadCount(o.threads);
    const int workers = std::max(1, std::min<int>(static_cast<int>(jobs.size()), cores));
    std::printf("demo: models of %zu subjects (turntable, %d exercises each), %d at a time\n", jobs.size(), body::kNumJoints, workers);
    std::fflush(stdout);
    std::atomic<size_t> next{0};
    std::vector<std::exception_ptr> errors(ns);
    auto work = [&] {
      for (size_t k; (k = next++) < jobs.size();) {
        const int s = jobs[k];
        try {
          Timer ts;
          const capture::CaptureFolder cap(run->CaptureOf(s));
          model::BuildOptions bo = o.quick ? QuickModelOptions() : model::BuildOptions{};
          // The last of more jobs than workers runs while the others finish: all the cores.
          const bool last = jobs.size() > static_cast<size_t>(workers) && k + 1 == jobs.size();
          bo.turntable.threads = bo.exercise.threads = last ? cores : std::max(1, cores / workers);
          const model::KinematicModel km = model::BuildKinematicModel(cap, bo, run->ModelOf(s));
          model::WriteKinematicModel(km, run->ModelOf(s));
          m.ms[s] = ts.ElapsedMs();
          m.accuracy[s] = eval::EvaluateKinematicModel(cap, km);
          std::printf("demo: model of %s: joint error %.1f mm mean, %.0f s\n", scene.subjects[s].name.c_str(), m.accuracy[s].joint_err_mm_mean,
                      m.ms[s] / 1000);
          std::fflush(stdout);
        } catch (...) {
          errors[s] = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) pool.emplace_back(work);
    for (auto& th : pool) th.join();
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
  }
  rep.SetTiming("models", t.ElapsedMs());
  for (int s : jobs) {
    rep.SetTiming("model." + scene.subjects[s].name, m.ms[s]);
    rep.SetMetric("joint_err_mm." + scene.subjects[s].name, m.accuracy[s].joint_err_mm_mean);
    rep.SetMetric("label_accuracy." + scene.subjects[s].name, m.accuracy[s].label_accuracy);
    run->files.push_back("model/" + scene.subjects[s].name + "/");
  }
  // The meshes, each a work item (one after the other alone); the mesh goes into its model folder.
  m.mesh.resize(ns);
  std::vector<int> meshes;
  std::vector<dist::WorkItem> items;
  for (int s = 0; s < ns; ++s)
    if (m.need_mesh[s]) meshes.push_back(s), items.push_back({"demo: mesh " + scene.subjects[s].name, 1});
  const std::vector<dist::ItemRun> runs = dist::RunItems(items, [&](int k) {
    ByteWriter w;
    w.Put(MeshModelFolder(run->ModelOf(meshes[k]), mesh::SurfaceOptions{}));
    return w.bytes();
  });
  for (size_t k = 0; k < runs.size(); ++k) {
    m.mesh[meshes[k]] = ByteReader(runs[k].result).Get<mesh::SurfaceReport>();
    rep.SetTiming("mesh." + scene.subjects[meshes[k]].name, runs[k].ms);
  }
  return m;
}

// 6b. Each performer's motion, tracked with its own estimated model from no guess.
std::vector<Tracked> TrackPerformers(const std::vector<Pair>& pairs, Run* run) {
  const synth::Scene& scene = run->scene;
  const DemoOptions& o = run->o;
  BenchReport& rep = run->rep;
  // Each motion a work item (over the ranks of a job, docs/scale.md), its BVH written there.
  std::vector<dist::WorkItem> items;
  for (const Pair& p : pairs)
    items.push_back({"demo: track " + scene.subjects[p.performer].name + " " + p.motion->name, static_cast<double>(p.motion->frames)});
  const bool alone = dist::ItemRanks() == 1;
  const std::vector<dist::ItemRun> runs = dist::RunItems(items, [&](int i) {
    const Pair& p = pairs[i];
    const std::string& who = scene.subjects[p.performer].name;
    const capture::CaptureFolder cap(run->CaptureOf(p.performer));
    const track::TrackModel tm = track::LoadModelFolder(run->ModelOf(p.performer));
    track::TrackOptions to;
    to.threads = o.threads;
    to.progress = alone;  // one bar a motion, not several interleaved
    std::printf("demo: tracking %s's %s\n", who.c_str(), p.motion->name.c_str());
    std::fflush(stdout);
    const track::TrackSummary sum = track::TrackSequence(tm, cap, p.motion->name, to);
    const fs::path bvh = o.out_dir / "track" / (who + "_" + p.motion->name + ".bvh");
    fs::create_directories(bvh.parent_path());
    track::WriteTrackResult(tm, sum, 1.0 / cap.fps(), bvh);
    track::TrackAccuracy acc;
    const bool has_truth = track::EvaluateAgainstTruth(tm, sum, run->CaptureOf(p.performer), p.motion->name, &acc);
    ByteWriter w;
    w.Put(has_truth);
    w.Put(acc.frames);
    w.Put(acc.mpjpe_mm);
    w.Put(acc.mpjpe_mm_max);
    w.Put(acc.angle_err_deg);
    w.Put(sum.MsPerFrame());
    w.Put(sum.lost_frames);
    return w.bytes();
  });
  std::vector<Tracked> tracked(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Pair& p = pairs[i];
    const std::string& who = scene.subjects[p.performer].name;
    Tracked& tr = tracked[i];
    tr.bvh = o.out_dir / "track" / (who + "_" + p.motion->name + ".bvh");
    if (runs.empty()) continue;  // the other ranks: rank 0 reports
    ByteReader in(runs[i].result);
    tr.has_truth = in.Get<bool>();
    tr.acc.frames = in.Get<int>();
    tr.acc.mpjpe_mm = in.Get<double>();
    tr.acc.mpjpe_mm_max = in.Get<double>();
    tr.acc.angle_err_deg = in.Get<double>();
    tr.ms_per_frame = in.Get<double>();
    tr.lost = in.Get<int>();
    if (tr.has_truth) rep.SetMetric("mpjpe_mm." + who + "_" + p.motion->name, tr.acc.mpjpe_mm);
    rep.SetTiming("track." + who + "_" + p.motion->name, runs[i].ms);
    run->files.push_back("track/" + who + "_" + p.motion->name + ".bvh");
  }
  dist::SyncRanks();  // every BVH written before the transfers read them
  return tracked;
}

// 6c. The transfers rendered beside their performers.
std::vector<TransferResult> RenderTransfers(const std::vector<Pair>& pairs, const std::vector<Tracked>& tracked, Run* run) {
  const synth::Scene& scene = run->scene;
  const DemoOptions& o = run->o;
  BenchReport& rep = run->rep;
  Timer t;
  std::vector<TransferResult> transfers;
  double psnr_sum = 0, skate_sum = 0, skate_rt_sum = 0;
  int psnr_n = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Pair& p = pairs[i];
    t.Reset();
    const std::string name = scene.subjects[p.target].name + "_" + p.motion->name;
    TransferOptions to;
    to.model_dir = run->ModelOf(p.target);
    to.capture = run->CaptureOf(p.target);
    to.motion = tracked[i].bvh;
    to.performer_model = run->ModelOf(p.performer);
    to.performance = run->CaptureOf(p.performer);
    to.performance_sequence = p.motion->name;
    to.cameras = {"rig:0", "orbit"};
    to.render.threads = o.threads;
    to.charts = o.render;
    to.out = o.out_dir / "transfer" / name;
    std::printf("demo: %s performs %s's %s\n", scene.subjects[p.target].name.c_str(), scene.subjects[p.performer].name.c_str(),
                p.motion->name.c_str());
    std::fflush(stdout);
    transfers.push_back(RunTransfer(to));
    if (!run->writer) continue;  // rank 0 has the transfer's figures
    const BenchReport& tr = transfers.back().report;
    rep.SetMetric("psnr_db." + name, tr.Metric("psnr_db"));
    rep.SetMetric("foot_skate_mm_s." + name, tr.Metric("foot_skate_mm_s"));
    rep.SetMetric("foot_skate_mm_s_retargeted." + name, tr.Metric("foot_skate_mm_s_retargeted"));
    if (!std::isnan(tr.Metric("psnr_db"))) {
      psnr_sum += tr.Metric("psnr_db");
      ++psnr_n;
    }
    skate_sum += tr.Metric("foot_skate_mm_s");
    skate_rt_sum += tr.Metric("foot_skate_mm_s_retargeted");
    rep.SetTiming("transfer." + name, t.ElapsedMs());
    run->files.push_back("transfer/" + name + "/");
  }
  double mpjpe_sum = 0;
  int mpjpe_n = 0;
  for (const Tracked& tr : tracked)
    if (tr.has_truth) mpjpe_sum += tr.acc.mpjpe_mm, ++mpjpe_n;
  if (mpjpe_n) rep.SetMetric("mpjpe_mm", mpjpe_sum / mpjpe_n);
  if (psnr_n) rep.SetMetric("psnr_db", psnr_sum / psnr_n);
  if (!pairs.empty()) {
    rep.SetMetric("foot_skate_mm_s", skate_sum / pairs.size());
    rep.SetMetric("foot_skate_mm_s_retargeted", skate_rt_sum / pairs.size());
  }
  return transfers;
}

// 7. Throughput of the synthetic world on this scene (as bench synth measures it, 2 frames once;
//    not in the quick preset).
void MeasureSynthesisThroughput(Run* run) {
  Timer t;
  synth::ThroughputOptions to;
  to.frames = 2;
  to.repeats = 1;
  to.threads = run->o.threads;
  const synth::Throughput tp = synth::MeasureThroughput(run->scene, to);
  run->rep.SetMetric("synth_frames_per_s", tp.frames_per_s());
  run->rep.SetMetric("effects_unnamed_overhead", tp.effects_unnamed_overhead);
  run->rep.SetTiming("bench_synth", t.ElapsedMs());
}

// report.md: the headline figures, the models, meshes, tracked motions and transfers, the timings.
std::string ReportMarkdown(const Run& run, const std::vector<Pair>& pairs, const Models& models, const std::vector<Tracked>& tracked,
                           const std::vector<TransferResult>& transfers) {
  const DemoOptions& o = run.o;
  const synth::Scene& scene = run.scene;
  const BenchReport& rep = run.rep;
  const synth::SynthStats& st = run.synth_stats;
  const std::vector<std::string>& files = run.files;
  const int ns = static_cast<int>(scene.subjects.size());
  std::string md = "# mmt demo: markerless human motion transfer\n\n";
  md += "The built-in synthetic default end to end (" + VersionString() +
        "): every subject captured, modelled and meshed, the "
        "performers' motions tracked, and each target subject rendered performing them from its own source images (the paper's "
        "figure 6). Reproduce: `" +
        std::string("mmt demo --scene scene.yaml") + "` from this folder's scene.yaml (config.json).\n\n";
  md += "Scene `" + o.scene.string() + "`: " + std::to_string(st.subjects) + " subjects, " + std::to_string(scene.rig.num_cameras) + " cameras at " +
        std::to_string(scene.rig.width) + "x" + std::to_string(scene.rig.height) + ", " + std::to_string(st.sequences) + " sequences, " +
        std::to_string(st.frames) + " frames, " + std::to_string(st.views + st.views_skipped) + " views (" + std::to_string(st.views_skipped) +
        " already complete from an earlier run).";
  if (o.quick) md += " The quick preset: one small subject and a handful of frames, so every stage runs but no figure means much.";
  md += "\n\n";
  if (o.render) md += "![the first subject's capture in VTK](snapshot.png)\n\n";
  md += "![every subject from two cameras](subjects.png)\n\n";
  md += "## Headline figures\n\n| figure | value |\n|---|---|\n";
  md += "| tracking, MPJPE against the truth (mean over the tracked motions) | " + Fmt("%.1f", rep.Metric("mpjpe_mm")) + " mm |\n";
  md += "| rendering, PSNR inside the true body mask (mean over transfers and cameras) | " + Fmt("%.2f", rep.Metric("psnr_db")) + " dB |\n";
  md += "| foot skate as captured (the paper's transfer) | " + Fmt("%.1f", rep.Metric("foot_skate_mm_s")) + " mm/s |\n";
  md += "| foot skate retargeted (planted feet kept planted) | " + Fmt("%.1f", rep.Metric("foot_skate_mm_s_retargeted")) + " mm/s |\n";
  md += "| total | " + Fmt("%.2f", rep.Metric("minutes_total")) + " min |\n\n";
  md +=
      "## Models (shape from silhouette across time, joints from the exercises)\n\n| subject | joint error mean / max | hinge axis error | labels "
      "right | time |\n|---|---|---|---|---|\n";
  for (int s = 0; s < ns; ++s) {
    if (!models.need_model[s]) continue;
    const auto& a = models.accuracy[s];
    md += "| " + scene.subjects[s].name + " | " + Fmt("%.1f", a.joint_err_mm_mean) + " / " + Fmt("%.1f", a.joint_err_mm_max) + " mm | " +
          Fmt("%.2f", a.hinge_err_deg_mean) + " deg | " + Fmt("%.4f", a.label_accuracy) + " | " + Fmt("%.0f", models.ms[s] / 1000) + " s |\n";
  }
  md += "\n| mesh | vertices | faces | closed 2-manifold | self-intersections | ms |\n|---|---|---|---|---|---|\n";
  for (int s = 0; s < ns; ++s) {
    if (!models.need_mesh[s]) continue;
    const auto& m = models.mesh[s];
    md += "| " + scene.subjects[s].name + " | " + std::to_string(m.vertices) + " | " + std::to_string(m.faces) + " | " +
          (m.closed_manifold ? "yes" : "no") + " | " + std::to_string(m.self_intersections) + " | " + Fmt("%.0f", m.MsTotal()) + " |\n";
  }
  md +=
      "\n## Tracking (the performers, with their own estimated models, first frame from no guess)\n\n| motion | frames | MPJPE mean / worst frame | "
      "joint angles | lost | ms a frame |\n|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Tracked& tr = tracked[i];
    md += "| " + scene.subjects[pairs[i].performer].name + " " + pairs[i].motion->name + " | " + std::to_string(tr.acc.frames) + " | " +
          Fmt("%.1f", tr.acc.mpjpe_mm) + " / " + Fmt("%.1f", tr.acc.mpjpe_mm_max) + " mm | " + Fmt("%.2f", tr.acc.angle_err_deg) + " deg | " +
          std::to_string(tr.lost) + " | " + Fmt("%.0f", tr.ms_per_frame) + " |\n";
  }
  md += "\n## Transfers (figure 6)\n\n";
  for (size_t i = 0; i < pairs.size(); ++i) {
    const BenchReport& tr = transfers[i].report;
    const std::string name = scene.subjects[pairs[i].target].name + "_" + pairs[i].motion->name;
    md += "### " + scene.subjects[pairs[i].target].name + " performing " + scene.subjects[pairs[i].performer].name + "'s " + pairs[i].motion->name +
          "\n\n";
    md += "Videos (performer | rendering): `transfer/" + name + "/transfer_rig0.mp4` (rig camera 0), `transfer/" + name +
          "/transfer_orbit.mp4` (a viewpoint circling the subject).\n\n";
    md += "![figure 6: performer (top), rendered from rig camera 0 and the orbiting camera](transfer/" + name + "/figure6.png)\n\n";
    md += "| figure | value |\n|---|---|\n";
    md += "| PSNR / SSIM, rig camera 0 | " + Fmt("%.2f", tr.Metric("psnr_db.rig0")) + " dB / " + Fmt("%.3f", tr.Metric("ssim.rig0")) + " |\n";
    md += "| PSNR / SSIM, orbit | " + Fmt("%.2f", tr.Metric("psnr_db.orbit")) + " dB / " + Fmt("%.3f", tr.Metric("ssim.orbit")) + " |\n";
    md += "| holes (body pixels no source saw), rig 0 / orbit | " + Fmt("%.4f", tr.Metric("hole_fraction.rig0")) + " / " +
          Fmt("%.4f", tr.Metric("hole_fraction.orbit")) + " |\n";
    md += "| rendering, ms a frame (median), rig 0 / orbit | " + Fmt("%.1f", tr.Metric("ms_per_frame.rig0")) + " / " +
          Fmt("%.1f", tr.Metric("ms_per_frame.orbit")) + " |\n";
    md += "| planted time | " + Fmt("%.2f", tr.Metric("planted_s")) + " s |\n";
    md += "| foot skate as captured / retargeted | " + Fmt("%.1f", tr.Metric("foot_skate_mm_s")) + " / " +
          Fmt("%.1f", tr.Metric("foot_skate_mm_s_retargeted")) + " mm/s |\n\n";
    if (o.render) md += "![planted-foot travel](transfer/" + name + "/skate.png)\n\n";
  }
  md += "## Timings\n\n| step | ms |\n|---|---|\n";
  for (const auto& [k, v] : rep.timings_ms) md += "| " + k + " | " + Fmt("%.1f", v) + " |\n";
  md += "\n| other figure | value |\n|---|---|\n";
  const bool benched = !std::isnan(rep.Metric("synth_frames_per_s"));  // not in the quick preset
  md += "| synthetic world, frames per second (" + std::to_string(scene.rig.num_cameras) + " views, in memory) | " +
        (benched ? Fmt("%.1f", rep.Metric("synth_frames_per_s")) : std::string("not run (quick preset)")) + " |\n";
  md += "| cost of effects the scene does not name (pipeline / bare renderer) | " +
        (benched ? Fmt("%.3f", rep.Metric("effects_unnamed_overhead")) : std::string("not run (quick preset)")) + " |\n";
  md += "| true motion, BVH round trip, max joint/site error | " + Fmt("%.3g", rep.Metric("bvh_roundtrip_err_m")) + " m |\n";
  md += "\nFiles:";
  for (const auto& f : files) md += " `" + f + "`";
  md += "\n";
  return md;
}

}  // namespace

model::BuildOptions QuickModelOptions() {
  model::BuildOptions b;
  b.exercise.alternations = 1;
  b.exercise.base_points = 400;
  b.exercise.moving_points = 60;
  b.exercise.solver_iterations = 8;
  b.turntable.refined_voxel_m = 0.008;
  b.turntable.align.max_points = 400;  // a third of the turntable default: 256 x 192 images, 30 degrees a frame
  return b;
}

DemoResult RunDemo(const DemoOptions& in) {
  DemoOptions o = in;
  o.Check();
  if (o.scene.empty()) o.scene = synth::DefaultScenePath(o.quick ? "demo_quick" : "demo");
  Timer total;
  const synth::Scene scene = synth::LoadScene(o.scene);  // before the run folder is made: bad input leaves none
  // The snapshot and charts, at the end: said now, not after minutes (rank 0 draws them).
  if (o.render && dist::WritesOutputs()) viz::RequireDisplay();
  fs::create_directories(o.out_dir);

  Run run{o, scene};
  if (run.writer) StartRunFolder(&run);
  SynthesizeCaptures(&run);
  if (run.writer) {
    WritePictures(&run);
    CheckMotionRoundTrip(&run);
    if (o.render) WriteSnapshot(&run);
  }
  const std::vector<Pair> pairs = PlanTransfers(scene);
  const Models models = BuildSubjectModels(pairs, &run);
  const std::vector<Tracked> tracked = TrackPerformers(pairs, &run);
  const std::vector<TransferResult> transfers = RenderTransfers(pairs, tracked, &run);
  if (!run.writer) return {};  // rank 0 writes the report
  if (!o.quick) MeasureSynthesisThroughput(&run);

  run.rep.SetTiming("total", total.ElapsedMs());
  run.rep.SetMetric("minutes_total", total.ElapsedMs() / 60000.0);
  run.rep.SetMetric("ok", 1.0);
  run.files.push_back("demo.json");
  run.files.push_back("report.md");
  const std::string md = ReportMarkdown(run, pairs, models, tracked, transfers);
  WriteJson(run.rep, o.out_dir / "demo.json");
  WriteFileAtomic(o.out_dir / "report.md", md);
  return {run.rep, o.out_dir / "report.md"};
}

}  // namespace mmt::pipeline
