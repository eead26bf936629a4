#include "mmt/bench/render.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "mmt/align/nearest.h"
#include "mmt/bench/common.h"
#include "mmt/body/model_io.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/bytes.h"
#include "mmt/core/error.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/eval/image_metrics.h"
#include "mmt/ibr/render.h"
#include "mmt/ibr/settings.h"
#include "mmt/mesh/skinning.h"
#include "mmt/mesh/surface.h"
#include "mmt/model/kinematic.h"
#include "mmt/pipeline/render_job.h"
#include "mmt/pipeline/synthetic_capture.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/synthesize.h"
#include "mmt/track/track.h"

namespace mmt::bench {
namespace fs = std::filesystem;

namespace {

// Baseline (a): the coloured voxel model. The reference-frame surface voxelised at `voxel`, each
// surface voxel coloured from the most frontal reference view that sees it and labelled with the
// nearest mesh vertex's part; its exposed faces, moved rigidly with their part.
struct VoxelModel {
  std::vector<Eigen::Vector3f> vertices;  // reference frame
  std::vector<Eigen::Vector3i> faces;
  std::vector<uint8_t> vertex_part;
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> face_colors;
};

VoxelModel MakeVoxelModel(const raster::SkinnedMesh& mesh, const ibr::Renderer& renderer, double voxel) {
  raster::TriangleMesh ref{renderer.reference_vertices(), mesh.rest.faces};
  const hull::OccupancyGrid g = mesh::VoxelizeMesh(ref, voxel);
  std::vector<uint8_t> vpart(mesh.rest.vertices.size());
  for (size_t v = 0; v < vpart.size(); ++v) vpart[v] = mesh.skin[v].Dominant();
  align::NearestIndex index(ref.vertices);
  VoxelModel vm;
  static const int kDir[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        if (!g.Get(i, j, k)) continue;
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        std::vector<int> open;
        for (int d = 0; d < 6; ++d) {
          const int a = i + kDir[d][0], b = j + kDir[d][1], c = k + kDir[d][2];
          const bool empty = a < 0 || b < 0 || c < 0 || a >= g.nx || b >= g.ny || c >= g.nz || !g.Get(a, b, c);
          if (!empty) continue;
          open.push_back(d);
          normal += Eigen::Vector3d(kDir[d][0], kDir[d][1], kDir[d][2]);
        }
        if (open.empty()) continue;
        const Eigen::Vector3d centre = g.Center(i, j, k);
        Eigen::Vector3f color(255, 255, 255);
        renderer.ReferenceColor(centre, normal.normalized(), 1.5 * voxel, &color);
        std::vector<int> nn;
        std::vector<float> d2;
        index.Nearest({centre.cast<float>()}, &nn, &d2);
        const uint8_t part = vpart[nn[0]];
        Eigen::Matrix<uint8_t, 3, 1> c8;
        for (int ch = 0; ch < 3; ++ch) c8[ch] = static_cast<uint8_t>(std::lround(std::clamp(color[ch], 0.0f, 255.0f)));
        for (int d : open) {
          // The quad of face d, counter-clockwise seen from outside.
          const Eigen::Vector3d n(kDir[d][0], kDir[d][1], kDir[d][2]);
          const Eigen::Vector3d u = std::abs(n.x()) > 0 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(1, 0, 0);
          const Eigen::Vector3d w = n.cross(u);
          const Eigen::Vector3d c = centre + 0.5 * voxel * n;
          const int base = static_cast<int>(vm.vertices.size());
          for (const auto& [s, t] : std::vector<std::pair<double, double>>{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
            vm.vertices.push_back((c + 0.5 * voxel * (s * u + t * w)).cast<float>());
            vm.vertex_part.push_back(part);
          }
          // u x w = n: (u, w) counter-clockwise about n.
          vm.faces.emplace_back(base, base + 1, base + 2);
          vm.faces.emplace_back(base, base + 2, base + 3);
          vm.face_colors.push_back(c8);
          vm.face_colors.push_back(c8);
        }
      }
  return vm;
}

struct Variant {
  std::string key;
  std::vector<double> psnr, ssim;
};

// Rows of 8-bit BGR tiles of one width, one above the other.
Image8 Stacked(const std::vector<cv::Mat>& rows) {
  cv::Mat all;
  cv::vconcat(rows, all);
  Image8 out(all.cols, all.rows, 3);
  std::copy(all.data, all.data + out.data.size(), out.data.begin());
  return out;
}

}  // namespace

BenchReport BenchRender(const BenchRenderOptions& o) {
  const fs::path scene_path = o.scene.empty() ? synth::DefaultScenePath("paper") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  const std::string subject =
      pipeline::ChooseSubjects(scene, o.subject.empty() ? std::vector<std::string>{} : std::vector<std::string>{o.subject}).front();
  const std::string turntable = pipeline::TurntableSequences(scene).front();
  const synth::SequenceSpec* target_seq = nullptr;
  for (const auto& s : scene.sequences)
    if (s.name == o.motion) target_seq = &s;
  if (!target_seq) throw Error("bench render: the scene " + scene_path.string() + " has no sequence '" + o.motion + "' (--motion)");
  const synth::SubjectSpec* spec = nullptr;
  for (const auto& s : scene.subjects)
    if (s.name == subject) spec = &s;
  const fs::path cap = pipeline::SyntheticCapture(scene, subject, {turntable}, o.cache, o.threads, true);
  const fs::path truth = capture::TruthDir(cap);
  const body::BodyModel model = body::ReadBodyModel(truth / "model.yaml");
  const raster::SkinnedMesh mesh = raster::ReadSkinnedMesh(truth / "subject.ply");
  const ibr::SourceSet sources = pipeline::LoadSources(cap, turntable, model, true, {}, {}, o.source_frames);
  std::printf("bench render: %s, %d source images (%d frames x %d cameras), %d target frames of %s, 2 viewpoints\n", subject.c_str(),
              sources.num_frames() * sources.num_cameras(), sources.num_frames(), sources.num_cameras(), o.frames, o.motion.c_str());
  std::fflush(stdout);

  // The exact world: the subject's true surface posed, rendered over the studio.
  synth::SubjectWorld world(scene, *spec, o.threads);
  const auto curve = world.Motion(*target_seq);
  const synth::Studio studio = world.studio(*target_seq);
  // Target frames spread over the motion, at frame times (so a tracked estimate exists for them).
  std::vector<body::Pose> poses;
  std::vector<int> target_frames;
  for (int i = 0; i < o.frames; ++i) {
    target_frames.push_back(static_cast<int>(std::lround((target_seq->frames - 1) * (i + 0.5) / o.frames)));
    poses.push_back(curve->At(world.FrameTime(target_frames.back())));
  }
  // Viewpoints: rig camera 0, and a novel one halfway between cameras 0 and 1, a little higher.
  std::vector<capture::Camera> views = {sources.rig.cameras[0]};
  {
    capture::Camera c = sources.rig.cameras[0];
    c.name = "novel";
    const auto& r = scene.rig;
    const double az = (r.first_azimuth_deg + 180.0 / sources.num_cameras()) * M_PI / 180.0;
    const Eigen::Vector3d centre(r.center.x() + r.radius_m * std::cos(az), r.center.y() + r.radius_m * std::sin(az), r.height_m + 0.3);
    c.cam_from_world = capture::LookAt(centre, r.look_at);
    views.push_back(c);
  }
  struct Shot {
    Image8 truth, mask, interior;  // interior: the mask eroded by 2 pixels (no anti-aliased edge)
    Image8 integral;  // the same view converged (`converged` below)
    std::array<Image8, body::kNumParts> part_mask;  // 255 where the pixel centre sees that part
    ibr::PartTransforms target;
    int view, frame;
  };
  std::vector<Shot> shots;
  // Per view, the scene's camera (the true images) and the same camera converged: the area sensor
  // at supersample 8 (256 samples a pixel, 55.8 dB from 16 on this scene, docs/synthetic_world.md)
  // with the scene's point spread, none for the point-sample camera (its pixel's box integral).
  synth::Sensor converged;
  converged.model = synth::Sensor::Model::kArea;
  converged.psf_sigma_px = scene.sensor.model == synth::Sensor::Model::kArea ? scene.sensor.psf_sigma_px : 0.0;
  converged.supersample = 8;
  std::vector<std::unique_ptr<synth::ViewRenderer>> truth_renderers, converged_renderers;
  for (const auto& view : views) {
    truth_renderers.push_back(std::make_unique<synth::ViewRenderer>(view, studio, scene.sensor));
    converged_renderers.push_back(std::make_unique<synth::ViewRenderer>(view, studio, converged));
  }
  for (int i = 0; i < o.frames; ++i) {
    std::vector<Eigen::Vector3f> v;
    synth::PoseSurface(world.subject(), poses[i], &v);
    for (size_t vi = 0; vi < views.size(); ++vi) {
      synth::ViewImages im, fine;
      truth_renderers[vi]->Render(world.subject(), v, nullptr, nullptr, nullptr, &im);
      converged_renderers[vi]->Render(world.subject(), v, nullptr, nullptr, nullptr, &fine);
      Shot s;
      s.truth = Image8(im.width, im.height, 3);
      s.truth.data = im.color;
      s.mask = Image8(im.width, im.height, 1);
      s.mask.data = im.mask;
      s.interior = s.mask;
      const cv::Mat m(im.height, im.width, CV_8UC1, s.mask.data.data());
      cv::Mat e(im.height, im.width, CV_8UC1, s.interior.data.data());
      cv::erode(m, e, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
      s.integral = Image8(fine.width, fine.height, 3);
      s.integral.data = fine.color;
      for (int p = 0; p < body::kNumParts; ++p) {
        s.part_mask[p] = Image8(im.width, im.height, 1);
        for (size_t q = 0; q < im.label.size(); ++q) s.part_mask[p].data[q] = im.label[q] == p + 1 ? 255 : 0;
      }
      s.target = pipeline::PartsFromPose(model, poses[i]);
      s.view = static_cast<int>(vi);
      s.frame = i;
      shots.push_back(std::move(s));
    }
  }

  BenchReport rep;
  rep.stage = "render";
  rep.scene = scene_path.string();
  rep.SetConfig("subject", subject);
  rep.SetConfig("motion", o.motion);
  rep.SetConfig("frames", static_cast<int64_t>(o.frames));
  rep.SetConfig("source_images", static_cast<int64_t>(sources.num_frames() * sources.num_cameras()));
  rep.SetConfig("ranks", static_cast<int64_t>(dist::Current().size));  // the times are each item's on its rank
  ibr::RenderOptions base;
  base.shadows = false;  // the clean scene's true images have none; PSNR is inside the body anyway
  base.threads = o.threads;

  auto measure = [&](const std::string& key, const Image8& img, const Shot& s, Variant* v) {
    v->key = key;
    v->psnr.push_back(eval::MaskedPsnr(img, s.truth, s.mask));
    v->ssim.push_back(eval::MaskedSsim(img, s.truth, s.mask));
  };
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x / v.size();
    return v.empty() ? 0.0 : s;
  };
  // Figure 5's shots: every viewpoint's middle target frame.
  auto figure_shot = [&](size_t si) { return !o.figure_dir.empty() && shots[si].frame == o.frames / 2; };
  // Beyond the paper: the albedo super-resolved from the same sources, rendered through the
  // scene's sensor; the paper's blend where the texture has unobserved texels.
  ibr::SuperResOptions sro = o.superres_options;
  sro.psf_sigma_px = scene.sensor.model == synth::Sensor::Model::kArea ? scene.sensor.psf_sigma_px : 0.0;
  sro.threads = o.threads;
  auto superres_scores = [&](const raster::SkinnedMesh& m, const ibr::SourceSet& src, const std::function<ibr::PartTransforms(const Shot&)>& target,
                             const std::string& key, Variant* v, std::vector<double>* ms_frame, std::vector<double>* ms_texture,
                             std::vector<double>* fallback, std::array<double, body::kNumParts>* part_psnr = nullptr) {
    const ibr::SuperResTexture tex(m, src, sro);
    const ibr::SuperResStats& st = tex.stats();
    std::printf(
        "  super-resolved albedo (%s): lattice n = %d, %d texels (%.1f%% observed), %lld source pixels; set-up %.0f ms, %d iterations %.0f ms, "
        "residual %.2f -> %.2f grey levels\n",
        key.c_str(), st.lattice_n, st.texels, 100.0 * st.observed_texels / std::max(1, st.texels), static_cast<long long>(st.pixels_used),
        st.ms_setup, st.iterations, st.ms_solve, st.rms_start, st.rms_end);
    std::fflush(stdout);
    const ibr::Renderer r(m, src, base);
    for (const Shot& s : shots) {
      ibr::StepTimes t;
      const ibr::RenderedFrame blend = r.Render(views[s.view], target(s), &t);
      const ibr::SuperResFrame f = tex.Render(views[s.view], target(s), blend, base);
      measure(key, f.color, s, v);
      if (part_psnr)
        for (int p = 0; p < body::kNumParts; ++p) (*part_psnr)[p] += eval::MaskedPsnr(f.color, s.truth, s.part_mask[p]) / shots.size();
      if (ms_frame) ms_frame->push_back(t.ms_total + f.ms);
      if (ms_texture) ms_texture->push_back(f.ms);
      if (fallback) {
        int body = 0, fell = 0;
        for (size_t q = 0; q < s.mask.data.size(); ++q) body += s.mask.data[q] != 0, fell += s.mask.data[q] && f.fallback.data[q];
        fallback->push_back(body ? static_cast<double>(fell) / body : 0.0);
      }
    }
    return st;
  };

  // The work items (over the ranks of a job, docs/scale.md; every rank makes the true images
  // above itself): the paper's blend at n = 5 with figure 5's baselines and the reference renderer,
  // n = 1 and n = 9, the supersampled and ULR variants, the super-resolved albedo, and the
  // estimated pipeline with its decomposition. Each gives back its scores, and figure 5's and the
  // decomposition's images, for rank 0 to report and write.
  enum class Part { kN5, kN1, kN9, kSupersampled, kUlr, kSuperres, kEstimated };
  const fs::path est_dir = o.model_dir / scene.name / subject;
  const bool estimated = fs::exists(est_dir / "model.yaml");
  std::vector<Part> parts = {Part::kN5, Part::kN1, Part::kN9, Part::kSupersampled, Part::kUlr};
  if (o.superres) parts.push_back(Part::kSuperres);
  if (estimated) parts.push_back(Part::kEstimated);
  std::vector<dist::WorkItem> items;
  for (Part part : parts) {
    static const std::map<Part, std::pair<const char*, double>> names = {
        {Part::kN5, {"n = 5, baselines, reference", 3}}, {Part::kN1, {"n = 1", 1}}, {Part::kN9, {"n = 9", 1.5}},
        {Part::kSupersampled, {"supersampled", 1.5}},    {Part::kUlr, {"ULR", 1}},  {Part::kSuperres, {"super-resolved albedo", 3}},
        {Part::kEstimated, {"estimated pipeline", 5}}};
    items.push_back({std::string("bench render ") + names.at(part).first, names.at(part).second});
  }
  auto put_variant = [](ByteWriter& w, const Variant& v) {
    w.PutString(v.key);
    w.PutVector(v.psnr);
    w.PutVector(v.ssim);
  };
  auto get_variant = [](ByteReader& r) {
    Variant v;
    v.key = r.GetString();
    v.psnr = r.GetVector<double>();
    v.ssim = r.GetVector<double>();
    return v;
  };
  auto put_image = [](ByteWriter& w, const Image8& im) {
    w.Put(im.width);
    w.Put(im.height);
    w.Put(im.channels);
    w.PutVector(im.data);
  };
  auto get_image = [](ByteReader& r) {
    Image8 im;
    im.width = r.Get<int>();
    im.height = r.Get<int>();
    im.channels = r.Get<int>();
    im.data = r.GetVector<uint8_t>();
    return im;
  };
  const int rank = dist::Current().rank;
  const std::vector<dist::ItemRun> runs = dist::RunItems(items, [&](int item) -> std::string {
    ByteWriter w;
    const Part part = parts[item];
    if (part == Part::kN1 || part == Part::kN5 || part == Part::kN9) {
      const int n = part == Part::kN1 ? 1 : part == Part::kN5 ? 5 : 9;
      ibr::RenderOptions ro = base;
      ro.n = n;
      const ibr::Renderer r(mesh, sources, ro);
      std::printf("  n = %d: set-up (skinning, %d depth maps) %.0f ms%s\n", n, sources.num_frames() * sources.num_cameras(), r.ms_setup(),
                  dist::RankLabel(rank).c_str());
      Variant v, voxel, textured;
      std::vector<double> interior, vs_integral, ms, s1, s2, s3, s4, holes;
      std::vector<Image8> figure;  // per figure shot: n5's voxel, mesh and own image; else its own
      double reference_ms = 0, fast_ms_same = 0;
      int reference_diff = 0;
      std::optional<VoxelModel> vm;
      for (size_t si = 0; si < shots.size(); ++si) {
        const Shot& s = shots[si];
        ibr::StepTimes t;
        const ibr::RenderedFrame f = r.Render(views[s.view], s.target, &t);
        measure(n == 1 ? "psnr_n1_db" : (n == 5 ? "psnr_db" : "psnr_n9_db"), f.color, s, &v);
        if (n != 5) {
          if (figure_shot(si)) figure.push_back(f.color);
          continue;
        }
        interior.push_back(eval::MaskedPsnr(f.color, s.truth, s.interior));
        vs_integral.push_back(eval::MaskedPsnr(f.color, s.integral, s.mask));
        ms.push_back(t.ms_total);
        s1.push_back(t.ms_step1);
        s2.push_back(t.ms_step2);
        s3.push_back(t.ms_step3);
        s4.push_back(t.ms_step4);
        holes.push_back(f.body_pixels ? static_cast<double>(f.hole_pixels) / f.body_pixels : 0.0);
        // Figure 5's baselines from the same source set.
        const ibr::RenderedFrame tex = r.RenderTextured(views[s.view], s.target);
        measure("psnr_mesh_db", tex.color, s, &textured);
        if (!vm) vm = MakeVoxelModel(mesh, r, 0.005);
        std::vector<Eigen::Vector3f> posed(vm->vertices.size());
        for (size_t q = 0; q < posed.size(); ++q) {
          const int p = vm->vertex_part[q];
          posed[q] = (s.target[p] * (sources.frames[0][p].Inverse() * vm->vertices[q].cast<double>())).cast<float>();
        }
        const ibr::RenderedFrame vox = ibr::RenderFlat(views[s.view], posed, vm->faces, vm->face_colors, base);
        measure("psnr_voxel_db", vox.color, s, &voxel);
        if (figure_shot(si)) figure.insert(figure.end(), {vox.color, tex.color, f.color});
        if (si == 0) {
          // The straightforward reference on the same frame, timed in the same run.
          ibr::StepTimes rt, ft;
          const ibr::RenderedFrame ref = r.RenderReference(views[s.view], s.target, &rt);
          const ibr::RenderedFrame fast = r.Render(views[s.view], s.target, &ft);
          reference_ms = rt.ms_total;
          fast_ms_same = ft.ms_total;
          for (size_t q = 0; q < ref.color.data.size(); ++q)
            reference_diff = std::max(reference_diff, std::abs(ref.color.data[q] - fast.color.data[q]));
          std::printf(
              "  reference renderer: %.0f ms (steps %.0f / %.0f / %.0f / %.0f), fast %.1f ms on the same frame; largest difference %d grey levels\n",
              rt.ms_total, rt.ms_step1, rt.ms_step2, rt.ms_step3, rt.ms_step4, ft.ms_total, reference_diff);
        }
      }
      std::fflush(stdout);
      put_variant(w, v);
      w.Put<uint64_t>(figure.size());
      for (const Image8& im : figure) put_image(w, im);
      if (n == 5) {
        put_variant(w, voxel);
        put_variant(w, textured);
        for (const auto* x : {&interior, &vs_integral, &ms, &s1, &s2, &s3, &s4, &holes}) w.PutVector(*x);
        w.Put(reference_ms);
        w.Put(fast_ms_same);
        w.Put(reference_diff);
      }
      return w.bytes();
    }
    if (part == Part::kSupersampled) {
      // The four anti-aliasing samples of every body pixel, as the true images are made.
      ibr::RenderOptions ro = base;
      ro.supersample = true;
      const ibr::Renderer r(mesh, sources, ro);
      Variant super;
      std::vector<double> super_ms;
      for (const Shot& s : shots) {
        ibr::StepTimes t;
        measure("psnr_db_supersampled", r.Render(views[s.view], s.target, &t).color, s, &super);
        super_ms.push_back(t.ms_total);
      }
      put_variant(w, super);
      w.PutVector(super_ms);
      return w.bytes();
    }
    if (part == Part::kUlr) {
      ibr::RenderOptions ro = base;
      ro.weighting = ibr::Weighting::kUlr;
      const ibr::Renderer r(mesh, sources, ro);
      Variant ulr;
      for (const Shot& s : shots) measure("psnr_ulr_db", r.Render(views[s.view], s.target).color, s, &ulr);
      put_variant(w, ulr);
      return w.bytes();
    }
    std::vector<std::pair<std::string, double>> figures_out;  // the item's metrics, in the report's order
    if (part == Part::kSuperres) {
      Variant sr;
      std::vector<double> sr_ms, sr_texture_ms, sr_fallback;
      std::array<double, body::kNumParts> sr_part{};
      const ibr::SuperResStats st = superres_scores(
          mesh, sources, [](const Shot& s) { return s.target; }, "psnr_superres_db", &sr, &sr_ms, &sr_texture_ms, &sr_fallback, &sr_part);
      for (int p = 0; p < body::kNumParts; ++p) figures_out.emplace_back("psnr_superres_db." + std::string(body::PartName(p)), sr_part[p]);
      figures_out.insert(figures_out.end(), {{"psnr_superres_db", mean(sr.psnr)},
                                             {"ssim_superres", mean(sr.ssim)},
                                             {"ms_per_frame_superres", Median(sr_ms)},
                                             {"ms_per_frame_superres_texture", Median(sr_texture_ms)},
                                             {"ms_superres_setup", st.ms_setup},
                                             {"ms_superres_solve", st.ms_solve},
                                             {"superres_texels", st.texels},
                                             {"superres_observed_fraction", static_cast<double>(st.observed_texels) / std::max(1, st.texels)},
                                             {"superres_fallback_fraction", mean(sr_fallback)},
                                             {"superres_rms_start", st.rms_start},
                                             {"superres_rms_end", st.rms_end}});
      std::printf("  super-resolved albedo: %.2f dB, %.1f ms a frame with its blend\n", mean(sr.psnr), Median(sr_ms));
      w.PutNamed(figures_out);
      return w.bytes();
    }
    // The estimated model (mmt bench model's), meshed here, with its own turntable motion and
    // source images; the target motion once the true one, once tracked by mmt track's default
    // strategy from the true first-frame pose (bench track's protocol) on the synthesised motion.
    // On the way, the decomposition (docs/rendering.md): from the true pipeline one change a row,
    // each row keeping the changes above it, every row scored overall and per part.
    {
      const model::KinematicModel km = model::ReadKinematicModel(est_dir);
      raster::SkinnedMesh em;
      mesh::SurfaceReport sr;
      em.rest = mesh::SurfaceFromOccupancy(km.voxels, mesh::SurfaceOptions{}, &sr);
      const mesh::PartLabels labels = mesh::LabelParts(em.rest, km.surface.points, km.labels);
      em.skin = mesh::ComputeSkinWeights(em.rest, labels.vertex, km.body);
      em.face_part = labels.face;
      em.vertex_part = labels.vertex;
      const ibr::SourceSet es = pipeline::LoadSources(cap, turntable, km.body, false, est_dir, {}, o.source_frames);
      // The estimated model lives in the turntable's frame 0, as the true source frame 0 does: each
      // part moves by the true part's motion from there to the target pose.
      auto relative_to_frame0 = [&](const ibr::PartTransforms& t) {
        ibr::PartTransforms r;
        for (int p = 0; p < body::kNumParts; ++p) r[p] = t[p] * sources.frames[0][p].Inverse();
        return r;
      };
      // The estimated surface carried into the true model's rest frame, vertex by vertex with the
      // frame-0 motion of the part `part_of` gives it.
      auto into_true_rest = [&](const std::vector<uint8_t>& part_of) {
        raster::SkinnedMesh m;
        m.rest.faces = em.rest.faces;
        m.rest.vertices.resize(em.rest.vertices.size());
        for (size_t v = 0; v < em.rest.vertices.size(); ++v)
          m.rest.vertices[v] = (sources.frames[0][part_of[v]].Inverse() * em.rest.vertices[v].cast<double>()).cast<float>();
        m.vertex_part = part_of;
        return m;
      };
      struct DecompRow {
        std::string key, what;
        Variant v;
        std::vector<std::array<double, body::kNumParts>> part;  // per shot
        Image8 figure;  // the figure's shot
        double PartMean(int p) const {
          double sum = 0;
          for (const auto& a : part) sum += a[p] / part.size();
          return sum;
        }
      };
      std::vector<DecompRow> rows;
      const int decomp_shot = static_cast<int>(std::min<size_t>(shots.size() - 1, 2 * static_cast<size_t>(o.frames / 2)));  // rig cam00, middle frame
      auto score = [&](const std::string& key, const std::string& what, const raster::SkinnedMesh& m, const ibr::SourceSet& src,
                       const std::function<ibr::PartTransforms(const Shot&)>& target) {
        DecompRow row;
        row.key = key;
        row.what = what;
        const ibr::Renderer r(m, src, base);
        for (size_t si = 0; si < shots.size(); ++si) {
          const Shot& s = shots[si];
          const Image8 img = r.Render(views[s.view], target(s)).color;
          measure(key, img, s, &row.v);
          std::array<double, body::kNumParts> part{};
          for (int p = 0; p < body::kNumParts; ++p) part[p] = eval::MaskedPsnr(img, s.truth, s.part_mask[p]);
          row.part.push_back(part);
          if (static_cast<int>(si) == decomp_shot) row.figure = img;
        }
        std::printf("  decomposition: %-28s %.2f dB\n", key.c_str(), mean(row.v.psnr));
        std::fflush(stdout);
        rows.push_back(std::move(row));
      };
      score("true", "the true mesh, parts, skinning, joints, source and target motion", mesh, sources, [](const Shot& s) { return s.target; });
      // 1. The estimated surface; parts and skinning weights of the nearest true vertex (in frame 0).
      {
        const std::vector<Eigen::Vector3f> truth0 = mesh.Posed(sources.frames[0]);
        std::vector<uint8_t> truth_part(truth0.size());
        for (size_t v = 0; v < truth0.size(); ++v) truth_part[v] = mesh.skin[v].Dominant();
        const mesh::PartLabels tl = mesh::LabelParts(em.rest, truth0, truth_part);
        raster::SkinnedMesh m = into_true_rest(tl.vertex);
        m.face_part = tl.face;
        align::NearestIndex index(truth0);
        std::vector<int> nn;
        std::vector<float> d2;
        index.Nearest(em.rest.vertices, &nn, &d2);
        for (int q : nn) m.skin.push_back(mesh.skin[q]);
        score("estimated_mesh", "the estimated surface; the true parts and skinning weights of the nearest true vertex", m, sources,
              [](const Shot& s) { return s.target; });
        // 2. The same parts, skinned as mmt mesh skins (mesh::ComputeSkinWeights) with the true joints.
        m.skin = mesh::ComputeSkinWeights(m.rest, tl.vertex, model);
        score("computed_weights", "+ skinning weights computed from those parts with the true joints (mmt mesh's scheme)", m, sources,
              [](const Shot& s) { return s.target; });
      }
      // 3. The estimated part labels (mmt model's), weights computed from them with the true joints.
      {
        raster::SkinnedMesh m = into_true_rest(labels.vertex);
        m.face_part = labels.face;
        m.skin = mesh::ComputeSkinWeights(m.rest, labels.vertex, model);
        score("estimated_parts", "+ the estimated part labels, skinning weights from them with the true joints", m, sources,
              [](const Shot& s) { return s.target; });
      }
      // 4. The estimated joints: the weights from them (the estimated model as mmt mesh makes it),
      //    moved by the true motion relative to frame 0.
      ibr::SourceSet true_motion = es;
      for (int j = 0; j < true_motion.num_frames() && j < sources.num_frames(); ++j) true_motion.frames[j] = relative_to_frame0(sources.frames[j]);
      score("estimated_joints", "+ the estimated joints (skinning weights from them), the true motion", em, true_motion,
            [&](const Shot& s) { return relative_to_frame0(s.target); });
      // 5. The estimated turntable motion of the sources.
      score("estimated_source_motion", "+ the estimated turntable motion of the sources", em, es,
            [&](const Shot& s) { return relative_to_frame0(s.target); });
      figures_out.emplace_back("psnr_db_estimated_true_motion", mean(rows.back().v.psnr));
      figures_out.emplace_back("ssim_estimated_true_motion", mean(rows.back().v.ssim));
      // 6. Tracked: the motion's capture, the estimated model tracked through it.
      const fs::path motion_cap = pipeline::SyntheticCapture(scene, subject, {turntable, o.motion}, o.cache, o.threads, true);
      const track::TrackModel tm = track::LoadModelFolder(est_dir);
      body::Pose first;
      if (!body::ReadPoseRow(capture::TruthDir(motion_cap) / o.motion / "poses.csv", 0, &first))
        throw Error("bench render: no truth for " + o.motion);
      body::ClampToLimits(tm.body, &first);
      track::TrackOptions to;
      to.progress = false;
      const track::TrackSummary ts = track::TrackSequence(tm, capture::CaptureFolder(motion_cap), o.motion, to, 0, target_frames.back() + 1, &first);
      score("tracked_motion", "+ the tracked motion (the estimated pipeline)", em, es,
            [&](const Shot& s) { return pipeline::PartsFromPose(km.body, ts.frames[target_frames[s.frame]].pose); });
      figures_out.emplace_back("psnr_db_estimated", mean(rows.back().v.psnr));
      figures_out.emplace_back("ssim_estimated", mean(rows.back().v.ssim));
      if (o.superres) {
        Variant sr;
        superres_scores(
            em, es, [&](const Shot& s) { return pipeline::PartsFromPose(km.body, ts.frames[target_frames[s.frame]].pose); },
            "psnr_superres_db_estimated", &sr, nullptr, nullptr, nullptr);
        figures_out.emplace_back("psnr_superres_db_estimated", mean(sr.psnr));
        std::printf("  super-resolved albedo on the estimated pipeline: %.2f dB (the paper's blend %.2f)\n", mean(sr.psnr), mean(rows.back().v.psnr));
      }
      for (const DecompRow& row : rows) {
        figures_out.emplace_back("psnr_decomp_" + row.key + "_db", mean(row.v.psnr));
        figures_out.emplace_back("ssim_decomp_" + row.key, mean(row.v.ssim));
        for (int p = 0; p < body::kNumParts; ++p) figures_out.emplace_back("psnr_decomp_" + row.key + "_db." + body::PartName(p), row.PartMean(p));
      }
      std::printf("  estimated model: %.2f dB with the true motion, %.2f dB tracked (%d frames tracked, %.0f ms a frame)\n",
                  mean(rows[rows.size() - 2].v.psnr), mean(rows.back().v.psnr), static_cast<int>(ts.frames.size()), ts.MsPerFrame());
      Image8 decomposition_png;
      std::string decomposition_csv;
      if (!o.figure_dir.empty()) {
        // Per row: the render of rig camera 0's middle frame and its error against the truth (x4)
        // inside the true body's mask.
        std::vector<cv::Mat> tiles;
        const Shot& fs0 = shots[decomp_shot];
        for (const DecompRow& row : rows) {
          cv::Mat m(row.figure.height, row.figure.width, CV_8UC3, const_cast<uint8_t*>(row.figure.data.data()));
          cv::Mat t(fs0.truth.height, fs0.truth.width, CV_8UC3, const_cast<uint8_t*>(fs0.truth.data.data()));
          cv::Mat diff, err = cv::Mat::zeros(m.size(), CV_8UC3);
          cv::absdiff(m, t, diff);
          diff.convertTo(diff, CV_8UC3, 4.0);
          diff.copyTo(err, cv::Mat(fs0.mask.height, fs0.mask.width, CV_8UC1, const_cast<uint8_t*>(fs0.mask.data.data())));  // the body only
          cv::Mat pair;
          cv::hconcat(std::vector<cv::Mat>{m, err}, pair);
          cv::Mat small;
          cv::resize(pair, small, cv::Size(640, 240), 0, 0, cv::INTER_AREA);
          char title[96];
          std::snprintf(title, sizeof(title), "%s  %.2f dB", row.key.c_str(), row.v.psnr[decomp_shot]);
          cv::putText(small, title, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
          cv::putText(small, "|error| x4 on the true body", cv::Point(326, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1,
                      cv::LINE_AA);
          tiles.push_back(small);
        }
        decomposition_png = Stacked(tiles);
        std::ostringstream csv;
        csv << "row,change,psnr_db,ssim";
        for (int p = 0; p < body::kNumParts; ++p) csv << ",psnr_db." << body::PartName(p);
        csv << "\n";
        for (const DecompRow& row : rows) {
          csv << row.key << ",\"" << row.what << "\"," << mean(row.v.psnr) << "," << mean(row.v.ssim);
          for (int p = 0; p < body::kNumParts; ++p) csv << "," << row.PartMean(p);
          csv << "\n";
        }
        decomposition_csv = csv.str();
      }
      w.PutNamed(figures_out);
      w.PutString(decomposition_csv);
      put_image(w, decomposition_png);
      return w.bytes();
    }
  });
  if (!dist::WritesOutputs()) return {};  // rank 0 reports and writes the figures

  // The items' figures, in the order the report has always listed them.
  auto reader = [&](Part part) {
    const size_t i = std::find(parts.begin(), parts.end(), part) - parts.begin();
    return ByteReader(runs[i].result);
  };
  std::vector<std::vector<Image8>> grid(shots.size());  // per figure shot: voxel, mesh, n1, n5, n9 (figure 5)
  auto take_figure = [&](ByteReader& in, int at) {
    const size_t k = in.GetCount(1);
    std::vector<Image8> images;
    for (size_t j = 0; j < k; ++j) images.push_back(get_image(in));
    size_t next = 0;
    for (size_t si = 0; si < shots.size(); ++si) {
      if (!figure_shot(si)) continue;
      for (int j = 0; j < (at == 0 ? 3 : 1); ++j) grid[si].push_back(images.at(next++));
    }
  };
  ByteReader r5 = reader(Part::kN5), r1 = reader(Part::kN1), r9 = reader(Part::kN9);
  const Variant n5 = get_variant(r5);
  take_figure(r5, 0);  // voxel, mesh, n5
  const Variant voxel = get_variant(r5), textured = get_variant(r5);
  std::vector<double> interior = r5.GetVector<double>(), vs_integral = r5.GetVector<double>(), ms = r5.GetVector<double>(),
                      s1 = r5.GetVector<double>(), s2 = r5.GetVector<double>(), s3 = r5.GetVector<double>(), s4 = r5.GetVector<double>(),
                      holes = r5.GetVector<double>();
  const double reference_ms = r5.Get<double>(), fast_ms_same = r5.Get<double>();
  const int reference_diff = r5.Get<int>();
  const Variant n1 = get_variant(r1);
  const Variant n9 = get_variant(r9);
  {
    // n1 goes between the mesh and n5, n9 after: [voxel, mesh, n1, n5, n9].
    std::vector<std::vector<Image8>> n1_images(shots.size()), n9_images(shots.size());
    std::swap(grid, n1_images);
    take_figure(r1, 1);
    std::swap(grid, n1_images);
    std::swap(grid, n9_images);
    take_figure(r9, 1);
    std::swap(grid, n9_images);
    for (size_t si = 0; si < shots.size(); ++si) {
      if (!figure_shot(si)) continue;
      grid[si].insert(grid[si].begin() + 2, n1_images[si].front());
      grid[si].push_back(n9_images[si].front());
    }
  }
  ByteReader rs = reader(Part::kSupersampled), ru = reader(Part::kUlr);
  const Variant super = get_variant(rs);
  const std::vector<double> super_ms = rs.GetVector<double>();
  const Variant ulr = get_variant(ru);
  if (o.superres) {
    ByteReader in = reader(Part::kSuperres);
    const auto m = in.GetNamed();
    for (const auto& [k, v] : m) rep.SetMetric(k, v);
    std::printf("  super-resolved albedo: %.2f dB (the paper's blend %.2f)\n", rep.Metric("psnr_superres_db"), mean(n5.psnr));
  }
  rep.SetMetric("psnr_db", mean(n5.psnr));
  rep.SetMetric("ssim", mean(n5.ssim));
  rep.SetMetric("psnr_db_interior", mean(interior));
  // How far the true images' own sampling is from the same camera converged: the PSNR a renderer
  // that reproduced the converged image exactly would score against them.
  std::vector<double> sampling;
  for (const Shot& s : shots) sampling.push_back(eval::MaskedPsnr(s.truth, s.integral, s.mask));
  rep.SetMetric("psnr_truth_sampling_db", mean(sampling));
  rep.SetMetric("psnr_db_vs_integral", mean(vs_integral));
  rep.SetMetric("psnr_db_supersampled", mean(super.psnr));
  rep.SetMetric("ssim_supersampled", mean(super.ssim));
  rep.SetMetric("ms_per_frame_supersampled", Median(super_ms));
  rep.SetMetric("psnr_n1_db", mean(n1.psnr));
  rep.SetMetric("psnr_n9_db", mean(n9.psnr));
  rep.SetMetric("psnr_ulr_db", mean(ulr.psnr));
  rep.SetMetric("psnr_voxel_db", mean(voxel.psnr));
  rep.SetMetric("psnr_mesh_db", mean(textured.psnr));
  rep.SetMetric("ssim_n1", mean(n1.ssim));
  rep.SetMetric("ssim_n9", mean(n9.ssim));
  rep.SetMetric("ssim_ulr", mean(ulr.ssim));
  rep.SetMetric("ssim_voxel", mean(voxel.ssim));
  rep.SetMetric("ssim_mesh", mean(textured.ssim));
  rep.SetMetric("hole_fraction", mean(holes));
  rep.SetMetric("ms_per_frame", Median(ms));
  rep.SetMetric("ms_step1", Median(s1));
  rep.SetMetric("ms_step2", Median(s2));
  rep.SetMetric("ms_step3", Median(s3));
  rep.SetMetric("ms_step4", Median(s4));
  rep.SetMetric("reference_ms_per_frame", reference_ms);
  rep.SetMetric("reference_speedup", fast_ms_same > 0 ? reference_ms / fast_ms_same : 0.0);
  rep.SetMetric("reference_max_diff", reference_diff);
  if (estimated) {
    ByteReader in = reader(Part::kEstimated);
    for (const auto& [k, v] : in.GetNamed()) rep.SetMetric(k, v);
    const std::string csv = in.GetString();
    const Image8 png = get_image(in);
    if (!o.figure_dir.empty()) {
      capture::WriteImagePng(png, o.figure_dir / "images" / "render_decomposition.png");
      WriteFileAtomic(o.figure_dir / "render_decomposition.csv", csv);
      std::printf("wrote %s\nwrote %s\n", (o.figure_dir / "images" / "render_decomposition.png").string().c_str(),
                  (o.figure_dir / "render_decomposition.csv").string().c_str());
    }
  } else {
    std::printf("  no estimated model at %s (mmt bench model): psnr_db_estimated skipped\n", est_dir.string().c_str());
  }
  for (const Variant* v : {&voxel, &textured, &n1, &n5, &n9, &ulr}) {
    for (size_t i = 0; i < v->psnr.size(); ++i) {
      rep.SetMetric(v->key + "." + views[shots[i].view].name + ".frame" + std::to_string(shots[i].frame), v->psnr[i]);
    }
  }

  if (!o.figure_dir.empty()) {
    // Figure 5: per viewpoint (rows), the middle target frame: truth, voxel, mesh, n = 1, 5, 9; and
    // the first row's face enlarged 4x (the head: the body's topmost pixels).
    const int frame = o.frames / 2;
    std::vector<cv::Mat> rows;
    const char* names[] = {"truth", "(a) voxels", "(b) textured mesh", "(c) n = 1", "(d) n = 5", "(e) n = 9"};
    int top_x = 0, top_y = -1;
    for (size_t si = 0; si < shots.size(); ++si) {
      if (shots[si].frame != frame) continue;
      std::vector<cv::Mat> tiles;
      std::vector<const Image8*> imgs = {&shots[si].truth};
      for (const Image8& g : grid[si]) imgs.push_back(&g);
      for (size_t t = 0; t < imgs.size(); ++t) {
        cv::Mat m(imgs[t]->height, imgs[t]->width, CV_8UC3, const_cast<uint8_t*>(imgs[t]->data.data()));
        cv::Mat small;
        cv::resize(m, small, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
        cv::putText(small, std::string(names[t]) + (shots[si].view == 0 ? "  rig cam00" : "  novel"), cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX,
                    0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
        tiles.push_back(small);
      }
      cv::Mat row;
      cv::hconcat(tiles, row);
      rows.push_back(row);
      if (shots[si].view == 0) {
        for (int y = 0; y < shots[si].mask.height && top_y < 0; ++y)
          for (int x = 0; x < shots[si].mask.width; ++x)
            if (shots[si].mask.at(x, y)) {
              top_x = x;
              top_y = y;
              break;
            }
        std::vector<cv::Mat> faces;
        for (const Image8* im : imgs) {
          cv::Mat m(im->height, im->width, CV_8UC3, const_cast<uint8_t*>(im->data.data()));
          const cv::Rect box(std::clamp(top_x - 30, 0, im->width - 60), std::clamp(top_y - 6, 0, im->height - 60), 60, 60);
          cv::Mat big;
          cv::resize(m(box), big, cv::Size(320, 320), 0, 0, cv::INTER_NEAREST);
          faces.push_back(big);
        }
        cv::Mat fr;
        cv::hconcat(faces, fr);
        rows.push_back(fr);
      }
    }
    capture::WriteImagePng(Stacked(rows), o.figure_dir / "images" / "render_fig5.png");
    std::ostringstream csv;
    csv << "method,viewpoint,frame,psnr_db,ssim\n";
    // The methods in the registry's order (ibr/settings.h), those scored per shot here.
    const std::map<std::string, const Variant*> scored = {{"voxel", &voxel}, {"textured_mesh", &textured}, {"n1", &n1}, {"n5", &n5}, {"n9", &n9},
                                                          {"ulr_n5", &ulr}};
    for (const ibr::RenderMethodInfo& method : ibr::ListRenderMethods()) {
      const auto it = scored.find(method.name);
      if (it == scored.end()) continue;
      const std::string& name = method.name;
      const Variant* v = it->second;
      for (size_t i = 0; i < v->psnr.size(); ++i) {
        char line[160];
        std::snprintf(line, sizeof(line), "%s,%s,%d,%.3f,%.4f\n", name.c_str(), views[shots[i].view].name.c_str(), shots[i].frame, v->psnr[i],
                      v->ssim[i]);
        csv << line;
      }
    }
    WriteFileAtomic(o.figure_dir / "render_fig5.csv", csv.str());
    std::printf("wrote %s\nwrote %s\n", (o.figure_dir / "images" / "render_fig5.png").string().c_str(),
                (o.figure_dir / "render_fig5.csv").string().c_str());
  }
  AddItemTimes(&rep);  // for mmt bench scale
  return rep;
}

}  // namespace mmt::bench
