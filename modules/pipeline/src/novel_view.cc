#include "mmt/pipeline/novel_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mmt/core/error.h"
#include "mmt/core/progress.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/eval/image_metrics.h"
#include "mmt/ibr/settings.h"
#include "mmt/pipeline/render_job.h"
#include "mmt/raster/mesh_io.h"
#include "pictures.h"

namespace mmt::pipeline {
namespace {

// The static mesh as the renderer takes a subject: every vertex rigid with part 0, which stays
// where it is (identity transforms in the one source frame and the target).
raster::SkinnedMesh StaticMesh(const raster::TriangleMesh& m) {
  raster::SkinnedMesh a;
  a.rest = m;
  a.skin.assign(m.vertices.size(), raster::SkinInfluence{});  // part 0, weight 1
  a.face_part.assign(m.faces.size(), 0);
  a.vertex_part.assign(m.vertices.size(), 0);
  return a;
}

ibr::PartTransforms Unmoved() {
  ibr::PartTransforms t;
  t.fill(Rigid3d::Identity());
  return t;
}

cv::Mat AsMat(const Image8& im) { return cv::Mat(im.height, im.width, CV_8UC3, const_cast<uint8_t*>(im.data.data())); }

}  // namespace

void NovelViewOptions::Check() const {
  if (!(voxel_m >= 0 && voxel_m < 1)) throw Error("novel view: the voxel must be in [0, 1) m (0: automatic)");
  if (min_views < 1) throw Error("novel view: min_views must be at least 1");
  if (!(miss_fraction >= 0 && miss_fraction < 1)) throw Error("novel view: the miss fraction must be in [0, 1)");
  // mesh::RemeshAndSmooth accepts [voxel / 4, 20 voxel].
  if (!(target_edge_voxels >= 0.25 && target_edge_voxels <= 20)) throw Error("novel view: the target edge must be 0.25 to 20 voxels");
  if (!(depth_tolerance_voxels > 0 && depth_tolerance_voxels <= 100))
    throw Error("novel view: the depth tolerance must be above 0 and at most 100 voxels");
  render.Check();
}

double NovelVoxel(const hull::HullVolume& volume, const NovelViewOptions& options) {
  if (options.voxel_m > 0) return options.voxel_m;
  return (volume.max - volume.min).maxCoeff() / 200.0;
}

NovelView RenderNovelView(const capture::Rig& rig, const capture::FrameImages& frame, const std::vector<int>& sources, const capture::Camera& target,
                          const hull::HullVolume& volume, const NovelViewOptions& options) {
  options.Check();
  if (sources.size() < 2) throw Error("novel view: at least two source cameras are needed, " + std::to_string(sources.size()) + " given");
  NovelView v;
  v.voxel_m = NovelVoxel(volume, options);
  std::vector<capture::Camera> cameras;
  std::vector<const Image8*> masks;
  ibr::SourceSet set;
  set.frames = {Unmoved()};
  set.images.resize(1);
  for (int k : sources) {
    if (k < 0 || k >= rig.size() || k >= static_cast<int>(frame.mask.size()) || k >= static_cast<int>(frame.color.size())) {
      throw Error("novel view: source camera " + std::to_string(k) + " is not a camera of the frame (0.." + std::to_string(rig.size() - 1) + ")");
    }
    cameras.push_back(rig.cameras[k]);
    masks.push_back(&frame.mask[k]);
    set.images[0].push_back(frame.color[k]);
  }
  set.rig.cameras = cameras;

  hull::HullOptions ho;
  ho.volume = volume;
  ho.voxel_m = v.voxel_m;
  ho.min_views = options.min_views;
  ho.max_miss_fraction = options.miss_fraction;
  ho.threads = options.threads;
  hull::HullStats st;
  const hull::OccupancyGrid grid = hull::CarveHull(cameras, masks, ho, &st);
  v.ms_hull = st.ms;
  v.notes = st.notes;
  v.voxels = static_cast<int64_t>(grid.Count());
  if (v.voxels == 0) throw Error("novel view: the visual hull of the " + std::to_string(sources.size()) + " source cameras is empty");

  Timer t;
  mesh::SurfaceOptions so;
  so.target_edge_m = options.target_edge_voxels * v.voxel_m;
  so.check_self_intersections = false;  // the renderer needs none of the model's checks
  v.mesh = mesh::SurfaceFromOccupancy(grid, so, &v.surface);
  v.ms_mesh = t.ElapsedMs();

  ibr::RenderOptions ro = options.render;
  ro.shadows = false;
  ro.depth_tolerance_m = options.depth_tolerance_voxels * v.voxel_m;
  ro.threads = options.threads;
  const raster::SkinnedMesh articulated = StaticMesh(v.mesh);
  const ibr::Renderer renderer(articulated, set, ro);
  v.ms_setup = renderer.ms_setup();
  t.Reset();
  v.blended = renderer.Render(target, Unmoved());
  v.ms_render = t.ElapsedMs();
  t.Reset();
  v.textured = renderer.RenderTextured(target, Unmoved());
  v.ms_textured = t.ElapsedMs();
  return v;
}

NovelScore ScoreNovelView(const NovelView& view, const Image8& real, const Image8& silhouette) {
  const Image8& b = view.blended.color;
  if (real.width != b.width || real.height != b.height || real.channels != 3 || silhouette.width != b.width || silhouette.height != b.height) {
    throw Error("novel view: the real image and silhouette must be RGB and 0/255 of the render's size (" + std::to_string(b.width) + "x" +
                std::to_string(b.height) + ")");
  }
  NovelScore s;
  int64_t covered = 0;
  Image8 both(silhouette.width, silhouette.height, 1);
  for (int p = 0; p < silhouette.width * silhouette.height; ++p) {
    if (!silhouette.data[p]) continue;
    ++s.silhouette_pixels;
    both.data[p] = view.blended.body.data[p] ? 255 : 0;
    covered += both.data[p] != 0;
  }
  if (s.silhouette_pixels == 0) return s;
  s.coverage = static_cast<double>(covered) / s.silhouette_pixels;
  s.psnr_covered_db = eval::MaskedPsnr(b, real, both);
  s.psnr_db = eval::MaskedPsnr(b, real, silhouette);
  s.ssim = eval::MaskedSsim(b, real, silhouette);
  s.psnr_mesh_db = eval::MaskedPsnr(view.textured.color, real, silhouette);
  s.ssim_mesh = eval::MaskedSsim(view.textured.color, real, silhouette);
  return s;
}

Image8 NovelTile(const NovelView& view, const Image8* real, const Image8* silhouette, const std::string& label, int height) {
  const Image8& b = view.blended.color;
  const int w = b.width, h = b.height;
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(y) * w + x;
      if (!view.blended.body.data[p] && !(silhouette && silhouette->data[p])) continue;
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
  if (x1 < 0) x0 = 0, y0 = 0, x1 = w - 1, y1 = h - 1;  // nothing drawn: the whole image
  const int margin = std::max(4, (y1 - y0) / 10);
  const cv::Rect box = cv::Rect(x0 - margin, y0 - margin, x1 - x0 + 1 + 2 * margin, y1 - y0 + 1 + 2 * margin) & cv::Rect(0, 0, w, h);
  std::vector<cv::Mat> panels;
  if (real) panels.push_back(AsMat(*real)(box));
  panels.push_back(AsMat(b)(box));
  panels.push_back(AsMat(view.textured.color)(box));
  const double scale = static_cast<double>(height) / box.height;
  const int tile_w = std::max(1, static_cast<int>(std::lround(box.width * scale)));
  std::vector<cv::Mat> scaled(panels.size());
  for (size_t i = 0; i < panels.size(); ++i) {
    cv::resize(panels[i], scaled[i], cv::Size(tile_w, height), 0, 0, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  cv::Mat row;
  cv::hconcat(scaled, row);
  // The label above the panels, the tile widened to hold it.
  int baseline = 0;
  const cv::Size text = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline);
  cv::Mat tile(height + 22, std::max(row.cols, text.width + 8), CV_8UC3, cv::Scalar(255, 255, 255));
  row.copyTo(tile(cv::Rect(0, 22, row.cols, height)));
  cv::putText(tile, label, cv::Point(4, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  Image8 out(tile.cols, tile.rows, 3);
  std::copy(tile.data, tile.data + out.data.size(), out.data.begin());
  return out;
}

void AddNovelViewConfig(const NovelViewOptions& o, double voxel_m, BenchReport* r) {
  r->SetConfig("voxel_m", voxel_m);
  r->SetConfig("min_views", static_cast<int64_t>(o.min_views));
  r->SetConfig("miss_fraction", o.miss_fraction);
  r->SetConfig("target_edge_voxels", o.target_edge_voxels);
  r->requested = ibr::RequestedRenderSettings(o.render);
  for (const auto& [name, value] : ibr::UsedRenderSettings(o.render)) r->SetConfig(name, ConfigValueOfText(value));
}

void AddNovelScore(const NovelScore& s, const std::string& suffix, BenchReport* r) {
  r->SetMetric("psnr_db" + suffix, s.psnr_db);
  r->SetMetric("ssim" + suffix, s.ssim);
  r->SetMetric("psnr_mesh_db" + suffix, s.psnr_mesh_db);
  r->SetMetric("ssim_mesh" + suffix, s.ssim_mesh);
  r->SetMetric("coverage" + suffix, s.coverage);
  r->SetMetric("psnr_covered_db" + suffix, s.psnr_covered_db);
}

NovelRenderResult RunNovelRender(const NovelRenderOptions& o) {
  namespace fs = std::filesystem;
  if (o.out.empty()) throw Error("render: --out is needed");
  if (o.camera.empty() == o.leave_out.empty()) throw Error("render --capture: give --camera FILE or --leave-out CAMERA (one of them)");
  if (o.camera == "orbit") throw Error("render --capture: --camera orbit follows a motion; give rig:K or a rig YAML file");
  o.view.Check();
  const capture::CaptureFolder cap(o.capture);
  const capture::Rig& rig = cap.rig();
  const std::string sequence = o.sequence.empty() ? cap.sequences().front().name : o.sequence;
  const int frames = cap.Sequence(sequence).frames;
  if (o.frame < 0 || o.frame >= frames) {
    throw Error("render --capture: --frame " + std::to_string(o.frame) + " is outside sequence " + sequence + "'s frames 0.." +
                std::to_string(frames - 1));
  }
  NovelRenderResult res;
  std::vector<int> sources;
  int left_out = -1;
  capture::Camera target;
  if (!o.leave_out.empty()) {
    std::string names;
    for (int k = 0; k < rig.size(); ++k) {
      if (rig.cameras[k].name == o.leave_out) left_out = k;
      names += (k ? ", " : "") + rig.cameras[k].name;
    }
    if (left_out < 0) throw Error("render --capture: --leave-out " + o.leave_out + " is not a camera of " + o.capture.string() + " (" + names + ")");
    target = rig.cameras[left_out];
  } else {
    target = VirtualCamera(o.camera, rig, Eigen::Vector3d::Zero(), 0, 1);
  }
  for (int k = 0; k < rig.size(); ++k)
    if (k != left_out) sources.push_back(k);
  const capture::FrameImages frame = cap.LoadFrame(sequence, o.frame, true);
  const hull::HullVolume volume = hull::CaptureVolume(cap, o.view.min_views);
  res.view = RenderNovelView(rig, frame, sources, target, volume, o.view);
  res.camera = target.name;
  res.sources = static_cast<int>(sources.size());
  if (left_out >= 0) {
    res.score = ScoreNovelView(res.view, frame.color[left_out], frame.mask[left_out]);
    res.scored = res.score.silhouette_pixels > 0;
  }

  fs::create_directories(o.out);
  const fs::path render_png = o.out / "render.png", textured_png = o.out / "textured.png", compare_png = o.out / "compare.png",
                 mesh_ply = o.out / "mesh.ply", json = o.out / "novel.json";
  capture::WriteImagePng(res.view.blended.color, render_png);
  capture::WriteImagePng(res.view.textured.color, textured_png);
  const bool real = left_out >= 0;
  char label[200];
  if (res.scored) {
    std::snprintf(label, sizeof label, "%s: real | paper %.2f dB | textured %.2f dB", res.camera.c_str(), res.score.psnr_db, res.score.psnr_mesh_db);
  } else {
    std::snprintf(label, sizeof label, "%s: %spaper | textured", res.camera.c_str(), real ? "real | " : "");
  }
  capture::WriteImagePng(NovelTile(res.view, real ? &frame.color[left_out] : nullptr, real ? &frame.mask[left_out] : nullptr, label, 360),
                         compare_png);
  raster::MeshAttributes attr;
  attr.normals = raster::VertexNormals(res.view.mesh);
  raster::WritePly(mesh_ply, res.view.mesh, attr);

  BenchReport r;
  r.stage = "render_novel";
  r.scene = o.capture.string();
  r.SetConfig("sequence", sequence);
  r.SetConfig("frame", static_cast<int64_t>(o.frame));
  r.SetConfig("camera", res.camera);
  r.SetConfig("left_out", real);
  r.SetConfig("sources", static_cast<int64_t>(res.sources));
  AddNovelViewConfig(o.view, res.view.voxel_m, &r);
  r.SetMetric("voxels", static_cast<double>(res.view.voxels));
  r.SetMetric("faces", static_cast<double>(res.view.mesh.faces.size()));
  r.SetMetric("body_pixels", res.view.blended.body_pixels);
  r.SetMetric("hole_fraction", res.view.HoleFraction());
  if (res.scored) AddNovelScore(res.score, "", &r);
  r.SetTiming("hull", res.view.ms_hull);
  r.SetTiming("mesh", res.view.ms_mesh);
  r.SetTiming("setup", res.view.ms_setup);
  r.SetTiming("render", res.view.ms_render);
  r.SetTiming("textured", res.view.ms_textured);
  WriteJson(r, json);
  res.written = {render_png, textured_png, compare_png, mesh_ply, json};
  return res;
}

}  // namespace mmt::pipeline
