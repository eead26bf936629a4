#include "mmt/bench/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>

#include "mmt/bench/common.h"
#include "mmt/body/model_io.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/bytes.h"
#include "mmt/core/error.h"
#include "mmt/core/timer.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/mesh/skinning.h"
#include "mmt/model/kinematic.h"
#include "mmt/pipeline/synthetic_capture.h"
#include "mmt/raster/mesh.h"
#include "mmt/raster/mesh_io.h"
#include "mmt/synth/scene.h"

namespace mmt::bench {
namespace fs = std::filesystem;
namespace {

struct MeshFigures {
  mesh::SurfaceReport report;
  mesh::SurfaceDistance distance;
  double bend_volume_change = 0;  // signed, the largest in size over the four hinges
  std::string worst_part;  // the part nearest the largest distance
};

// Signed volume change of each hinge's limb bent 90 degrees, relative to the limb's volume (its
// faces' cones to the ball joint above it); the largest in size.
double BendVolumeChange(const raster::TriangleMesh& m, const std::vector<uint8_t>& vertex_parts, const std::vector<uint8_t>& face_parts,
                        const body::BodyModel& model) {
  const std::vector<raster::SkinInfluence> w = mesh::ComputeSkinWeights(m, vertex_parts, model);
  const double v0 = raster::SignedVolume(m);
  double worst = 0;
  for (int joint : {body::kElbowL, body::kElbowR, body::kKneeL, body::kKneeR}) {
    const body::JointInfo& info = body::JointTable(joint);
    body::Pose bent = body::RestPose(model);
    bent[info.pose_offset] = M_PI / 2;
    raster::TriangleMesh posed = m;
    raster::Skin(m.vertices, w, body::WorldFromParts(model, bent), &posed.vertices);
    const Eigen::Vector3d apex = model.joint_in_rest[joint - 1];
    double limb = 0;
    for (size_t f = 0; f < m.faces.size(); ++f) {
      if (face_parts[f] != info.parent_part && face_parts[f] != info.child_part) continue;
      const auto& t = m.faces[f];
      const Eigen::Vector3d a = m.vertices[t[0]].cast<double>() - apex, b = m.vertices[t[1]].cast<double>() - apex,
                            c = m.vertices[t[2]].cast<double>() - apex;
      limb += a.dot(b.cross(c)) / 6.0;
    }
    if (!(limb > 0)) continue;
    const double change = (raster::SignedVolume(posed) - v0) / limb;
    if (std::abs(change) > std::abs(worst)) worst = change;
  }
  return worst;
}

MeshFigures Measure(const hull::OccupancyGrid& occupancy, const mesh::SurfaceOptions& so, const raster::TriangleMesh& truth,
                    const std::vector<Eigen::Vector3f>& label_points, const std::vector<uint8_t>& label_parts, const body::BodyModel& model,
                    raster::TriangleMesh* out) {
  MeshFigures f;
  *out = mesh::SurfaceFromOccupancy(occupancy, so, &f.report);
  f.distance = mesh::MeshDistance(*out, truth);
  int nearest = 0;
  for (size_t i = 1; i < label_points.size(); ++i)
    if ((label_points[i] - f.distance.max_at).squaredNorm() < (label_points[nearest] - f.distance.max_at).squaredNorm())
      nearest = static_cast<int>(i);
  f.worst_part = body::PartName(label_parts[nearest]);
  const mesh::PartLabels labels = mesh::LabelParts(*out, label_points, label_parts);
  f.bend_volume_change = BendVolumeChange(*out, labels.vertex, labels.face, model);
  return f;
}

void Pool(const std::vector<std::string>& subjects, const std::vector<MeshFigures>& figs, const std::string& suffix, BenchReport* rep) {
  double mean = 0, mx = 0, angles = 1, ms = 0, bend = 0;
  int closed = 1, self = 0;
  for (size_t s = 0; s < figs.size(); ++s) {
    const MeshFigures& f = figs[s];
    mean += f.distance.mean_m / figs.size();
    mx = std::max(mx, f.distance.max_m);
    angles = std::min(angles, f.report.min_angle_ok_fraction);
    ms += f.report.MsTotal() / figs.size();
    closed &= f.report.closed_manifold;
    self += f.report.self_intersections;
    if (std::abs(f.bend_volume_change) > std::abs(bend)) bend = f.bend_volume_change;
    const std::string p = subjects[s] + "." + (suffix.empty() ? "" : suffix.substr(1) + ".");
    rep->SetMetric(p + "dist_mm_mean", 1000 * f.distance.mean_m);
    rep->SetMetric(p + "dist_mm_max", 1000 * f.distance.max_m);
    rep->SetMetric(p + "min_angle_ok_fraction", f.report.min_angle_ok_fraction);
    rep->SetMetric(p + "closed_manifold", f.report.closed_manifold ? 1 : 0);
    rep->SetMetric(p + "self_intersections", f.report.self_intersections);
    rep->SetMetric(p + "bend_volume_change", f.bend_volume_change);
    rep->SetMetric(p + "ms_total", f.report.MsTotal());
    rep->SetMetric(p + "faces", f.report.faces);
  }
  rep->SetMetric("dist_mm_mean" + suffix, 1000 * mean);
  rep->SetMetric("dist_mm_max" + suffix, 1000 * mx);
  rep->SetMetric("min_angle_ok_fraction" + suffix, angles);
  rep->SetMetric("closed_manifold" + suffix, closed);
  rep->SetMetric("self_intersections" + suffix, self);
  rep->SetMetric("bend_volume_change" + suffix, bend);
  rep->SetMetric("ms_total" + suffix, ms);
}

void Say(const std::string& what, const MeshFigures& f) {
  std::printf(
      "%s: %d faces, distance %.2f mm mean / %.2f max (%s), angles >= 20 deg %.4f, closed manifold %d, self-intersections %d, "
      "bend volume change %+.4f, %.0f ms (marching %.0f, collapse %.0f, remesh %.0f, smooth %.0f, checks %.0f)\n",
      what.c_str(), f.report.faces, 1000 * f.distance.mean_m, 1000 * f.distance.max_m, f.worst_part.c_str(), f.report.min_angle_ok_fraction,
      f.report.closed_manifold ? 1 : 0, f.report.self_intersections, f.bend_volume_change, f.report.MsTotal(), f.report.ms_marching,
      f.report.ms_collapse, f.report.ms_remesh, f.report.ms_smooth, f.report.ms_checks);
  std::fflush(stdout);
}

}  // namespace

BenchReport BenchMesh(const BenchMeshOptions& o) {
  const fs::path scene_path = o.scene.empty() ? synth::DefaultScenePath("paper") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  const std::vector<std::string> subjects = pipeline::ChooseSubjects(scene, o.subjects);
  const std::string turntable = pipeline::TurntableSequences(scene).front();
  BenchReport rep;
  rep.stage = "mesh";
  rep.scene = scene_path.string();
  rep.SetConfig("voxel_m", o.voxel_m);
  rep.SetConfig("target_edge_m", o.surface.target_edge_m);
  rep.SetConfig("blur_voxels", o.surface.blur_voxels);
  rep.SetConfig("remesh_iterations", static_cast<int64_t>(o.surface.remesh_iterations));
  rep.SetConfig("shape_smoothing_iterations", static_cast<int64_t>(o.surface.shape_smoothing_iterations));
  rep.SetConfig("angle_area_smoothing_iterations", static_cast<int64_t>(o.surface.angle_area_smoothing_iterations));
  rep.SetConfig("relaxation_iterations", static_cast<int64_t>(o.surface.relaxation_iterations));
  rep.SetConfig("pre_collapse", o.surface.pre_collapse);
  rep.SetConfig("iso_method", std::string(mesh::IsoMethodName(o.surface.iso_method)));

  rep.SetConfig("ranks", static_cast<int64_t>(dist::Current().size));  // the times are each item's on its rank

  // What a subject's items start from, loaded once on each rank that needs it.
  struct SubjectData {
    fs::path truth_dir;
    raster::TriangleMesh truth;
    std::vector<uint8_t> parts;
    body::BodyModel model;
    hull::OccupancyGrid occupancy;
  };
  std::map<int, SubjectData> loaded;
  auto subject_data = [&](int n) -> const SubjectData& {
    auto it = loaded.find(n);
    if (it != loaded.end()) return it->second;
    SubjectData d;
    d.truth_dir = capture::TruthDir(pipeline::SyntheticCapture(scene, subjects[n], {turntable}, o.cache, o.threads, o.progress));
    raster::MeshAttributes attr;
    d.truth = raster::ReadPly(d.truth_dir / "subject.ply", &attr);
    d.parts = attr.vertex_uchar["part"];
    d.model = body::ReadBodyModel(d.truth_dir / "model.yaml");
    d.occupancy = mesh::VoxelizeMesh(d.truth, o.voxel_m);
    return loaded.emplace(n, std::move(d)).first->second;
  };

  // The work items (over the ranks of a job, docs/scale.md): each subject's mesh from its true
  // occupancy and from its estimated model (where one is there), the first subject's dense
  // iso-surfaces, and the sweep's points; rank 0 writes the report and the sweep.
  enum class Kind { kTruth, kEstimated, kIso, kSweepPoint };
  struct Item {
    Kind kind;
    int subject;
    std::string sweep;  // the sweep's point: what it varies, its value, its options
    double value = 0;
    mesh::SurfaceOptions options;
  };
  std::vector<Item> work;
  std::vector<std::string> est_subjects;
  for (size_t n = 0; n < subjects.size(); ++n) work.push_back({Kind::kTruth, static_cast<int>(n), "", 0, o.surface});
  if (!o.sweep_dir.empty() && !subjects.empty()) {
    // The dense iso-surfaces of the first subject, one item each (together they bounded the quick
    // bench on more ranks).
    for (mesh::IsoMethod method : {mesh::IsoMethod::kFlyingEdges, mesh::IsoMethod::kMarchingCubes, mesh::IsoMethod::kTetrahedra}) {
      work.push_back({Kind::kIso, 0, "", 0, o.surface});
      work.back().options.iso_method = method;
    }
  }
  for (size_t n = 0; n < subjects.size(); ++n) {
    if (!fs::exists(o.model_dir / scene.name / subjects[n] / "model.yaml")) continue;
    work.push_back({Kind::kEstimated, static_cast<int>(n), "", 0, o.surface});
    est_subjects.push_back(subjects[n]);
  }
  const size_t sweep_from = work.size();
  if (!o.sweep_dir.empty() && !subjects.empty()) {
    // One setting swept at a time from the defaults (the default's value included), in order.
    auto sweep = [&](const std::string& name, std::vector<double> values, double current,
                     const std::function<void(mesh::SurfaceOptions*, double)>& set) {
      values.push_back(current);
      std::sort(values.begin(), values.end());
      for (double value : values) {
        mesh::SurfaceOptions so = o.surface;
        set(&so, value);
        work.push_back({Kind::kSweepPoint, 0, name, value, so});
      }
    };
    sweep("target_edge_m", o.sweep_edges_m, o.surface.target_edge_m, [](mesh::SurfaceOptions* so, double v) { so->target_edge_m = v; });
    sweep("shape_smoothing_iterations", std::vector<double>(o.sweep_smoothing.begin(), o.sweep_smoothing.end()), o.surface.shape_smoothing_iterations,
          [](mesh::SurfaceOptions* so, double v) { so->shape_smoothing_iterations = static_cast<int>(v); });
    sweep("angle_area_smoothing_iterations", std::vector<double>(o.sweep_angle_area.begin(), o.sweep_angle_area.end()),
          o.surface.angle_area_smoothing_iterations,
          [](mesh::SurfaceOptions* so, double v) { so->angle_area_smoothing_iterations = static_cast<int>(v); });
    sweep("remesh_iterations", std::vector<double>(o.sweep_remesh.begin(), o.sweep_remesh.end()), o.surface.remesh_iterations,
          [](mesh::SurfaceOptions* so, double v) { so->remesh_iterations = static_cast<int>(v); });
    sweep("pre_collapse", o.sweep_pre_collapse, o.surface.pre_collapse, [](mesh::SurfaceOptions* so, double v) { so->pre_collapse = v; });
    sweep("blur_voxels", o.sweep_blur, o.surface.blur_voxels, [](mesh::SurfaceOptions* so, double v) { so->blur_voxels = v; });
    // The extractors through the whole pipeline (value: 0 flying edges, 1 marching cubes, 2 tetrahedra).
    for (mesh::IsoMethod method : {mesh::IsoMethod::kFlyingEdges, mesh::IsoMethod::kMarchingCubes, mesh::IsoMethod::kTetrahedra}) {
      mesh::SurfaceOptions so = o.surface;
      so.iso_method = method;
      work.push_back({Kind::kSweepPoint, 0, std::string("iso_method_") + mesh::IsoMethodName(method), static_cast<double>(method), so});
    }
  }
  std::vector<dist::WorkItem> items;
  for (const Item& w : work) {
    const std::string what = w.kind == Kind::kTruth       ? "true occupancy"
                             : w.kind == Kind::kEstimated ? "estimated model"
                             : w.kind == Kind::kIso       ? std::string("iso-surface ") + mesh::IsoMethodName(w.options.iso_method)
                                                          : "sweep " + w.sweep + "=" + std::to_string(w.value);
    items.push_back({"mesh " + subjects[w.subject] + " " + what, 1.0});
  }
  const int rank = dist::Current().rank;
  const std::vector<dist::ItemRun> runs = dist::RunItems(items, [&](int i) -> std::string {
    const Item& w = work[i];
    const std::string& subject = subjects[w.subject];
    const SubjectData& d = subject_data(w.subject);
    raster::TriangleMesh out;
    ByteWriter bytes;
    if (w.kind == Kind::kIso) {
      const mesh::IsoMethod method = w.options.iso_method;
      Timer timer;
      const raster::TriangleMesh iso = mesh::MarchingCubes(d.occupancy, o.surface.blur_voxels, method, o.surface.keep_voxel_topology);
      const double ms = timer.ElapsedMs();
      const raster::ManifoldReport mr = raster::CheckManifold(iso);
      const mesh::SurfaceDistance distance = mesh::MeshDistance(iso, d.truth);
      const int degenerate = mesh::DegenerateFaces(iso, 1e-12);
      const std::string k = std::string("iso.") + mesh::IsoMethodName(method) + ".";
      const bool closed = mr.closed && mr.manifold && mr.oriented;
      std::printf("  %s iso-surface %s: %d faces, %.0f ms, distance %.2f mm mean / %.2f max, closed 2-manifold %d, degenerate faces %d%s\n",
                  subject.c_str(), mesh::IsoMethodName(method), iso.num_faces(), ms, 1000 * distance.mean_m, 1000 * distance.max_m, closed ? 1 : 0,
                  degenerate, dist::RankLabel(rank).c_str());
      std::fflush(stdout);
      return PackFigures({{k + "ms", ms},
                          {k + "faces", iso.num_faces()},
                          {k + "dist_mm_mean", 1000 * distance.mean_m},
                          {k + "dist_mm_max", 1000 * distance.max_m},
                          {k + "closed_manifold", closed ? 1 : 0},
                          {k + "degenerate_faces", degenerate}});
    }
    MeshFigures f;
    if (w.kind == Kind::kEstimated) {
      // The estimated model lives in the turntable's frame 0: the true surface posed there.
      const fs::path model_dir = o.model_dir / scene.name / subject;
      body::Pose pose0;
      if (!body::ReadPoseRow(d.truth_dir / turntable / "poses.csv", 0, &pose0))
        throw Error("bench mesh: " + (d.truth_dir / turntable / "poses.csv").string() + " has no first pose");
      const model::KinematicModel km = model::ReadKinematicModel(model_dir);
      raster::TriangleMesh truth0 = d.truth;
      const auto wp = body::WorldFromParts(d.model, pose0);
      for (size_t v = 0; v < truth0.vertices.size(); ++v) truth0.vertices[v] = (wp[d.parts[v]] * d.truth.vertices[v].cast<double>()).cast<float>();
      f = Measure(km.voxels, o.surface, truth0, km.surface.points, km.labels, km.body, &out);
      Say(subject + " (estimated model, " + model_dir.string() + ")" + dist::RankLabel(rank), f);
    } else {
      f = Measure(d.occupancy, w.options, d.truth, d.truth.vertices, d.parts, d.model, &out);
      char what[160];
      if (w.kind == Kind::kTruth)
        std::snprintf(what, sizeof(what), "%s (true occupancy at %d mm)", subject.c_str(), static_cast<int>(std::lround(o.voxel_m * 1000)));
      else
        std::snprintf(what, sizeof(what), "sweep %s=%g", w.sweep.c_str(), w.value);
      Say(what + dist::RankLabel(rank), f);
    }
    bytes.Put(f.report);
    bytes.Put(f.distance);
    bytes.Put(f.bend_volume_change);
    bytes.PutString(f.worst_part);
    return bytes.bytes();
  });
  if (!dist::WritesOutputs()) return {};  // rank 0 writes the report and the sweep

  auto figures_of = [&](size_t i) {
    ByteReader in(runs[i].result);
    MeshFigures f;
    f.report = in.Get<mesh::SurfaceReport>();
    f.distance = in.Get<mesh::SurfaceDistance>();
    f.bend_volume_change = in.Get<double>();
    f.worst_part = in.GetString();
    return f;
  };
  std::vector<MeshFigures> truth_figs, est_figs;
  for (size_t i = 0; i < sweep_from; ++i) {
    if (work[i].kind == Kind::kIso)
      for (const auto& [k, v] : UnpackFigures(runs[i].result)) rep.SetMetric(k, v);
  }
  for (size_t i = 0; i < sweep_from; ++i) {
    if (work[i].kind == Kind::kTruth) truth_figs.push_back(figures_of(i));
    if (work[i].kind == Kind::kEstimated) est_figs.push_back(figures_of(i));
  }
  Pool(subjects, truth_figs, "", &rep);
  if (!est_figs.empty()) Pool(est_subjects, est_figs, "_estimated", &rep);

  if (sweep_from < work.size()) {
    std::ostringstream csv;
    csv << "sweep,value,dist_mm_mean,dist_mm_max,min_angle_ok_fraction,faces,ms_total\n";
    viz::ChartSeries by_edge{"target edge 6, 8, 10, 15, 20 mm", {}, {}, Eigen::Vector3d(0.12, 0.47, 0.71)};
    viz::ChartSeries by_smooth{"shape smoothing 0, 3, 6 iterations (mean curvature flow)", {}, {}, Eigen::Vector3d(0.84, 0.15, 0.16)};
    viz::ChartSeries by_angle_area{"angle and area smoothing 0, 1, 3 iterations (Ceres)", {}, {}, Eigen::Vector3d(0.58, 0.40, 0.74)};
    viz::ChartSeries by_remesh{"remeshing 1, 2, 3, 5 iterations", {}, {}, Eigen::Vector3d(0.17, 0.63, 0.17)};
    viz::ChartSeries by_collapse{"collapse before remeshing 0 (CGAL alone), 0.3, 0.5 x edge", {}, {}, Eigen::Vector3d(1.0, 0.5, 0.05)};
    viz::ChartSeries by_blur{"blur 0.4, 0.6, 0.8, 1.0 voxels", {}, {}, Eigen::Vector3d(0.55, 0.34, 0.29)};
    viz::ChartSeries by_iso{"iso-surface: flying edges, marching cubes, tetrahedra", {}, {}, Eigen::Vector3d(0.09, 0.75, 0.81)};
    const std::map<std::string, viz::ChartSeries*> series = {{"target_edge_m", &by_edge},
                                                             {"shape_smoothing_iterations", &by_smooth},
                                                             {"angle_area_smoothing_iterations", &by_angle_area},
                                                             {"remesh_iterations", &by_remesh},
                                                             {"pre_collapse", &by_collapse},
                                                             {"blur_voxels", &by_blur}};
    for (size_t i = sweep_from; i < work.size(); ++i) {
      const MeshFigures f = figures_of(i);
      char line[256];
      std::snprintf(line, sizeof(line), "%s,%g,%.4f,%.4f,%.4f,%d,%.1f\n", work[i].sweep.c_str(), work[i].value, 1000 * f.distance.mean_m,
                    1000 * f.distance.max_m, f.report.min_angle_ok_fraction, f.report.faces, f.report.MsTotal());
      csv << line;
      const auto it = series.find(work[i].sweep);
      viz::ChartSeries* s = it != series.end() ? it->second : &by_iso;
      s->x.push_back(f.report.MsTotal());
      s->y.push_back(1000 * f.distance.mean_m);
    }
    viz::ChartSpec chart;
    chart.title = "Surface mesh from the true occupancy at 5 mm (" + subjects.front() + "): distance against time";
    chart.x_label = "ms (marching cubes, remeshing, smoothing, checks)";
    chart.y_label = "mean distance to the true surface (mm)";
    chart.series = {by_edge, by_smooth, by_angle_area, by_remesh, by_collapse, by_blur, by_iso};
    chart.log_y = true;  // shape smoothing is centimetres off, the rest within a millimetre
    std::vector<std::string> wrote;
    WriteSweep(o.sweep_dir, "mesh_sweep", csv.str(), chart, "bench mesh", &wrote);
    for (const auto& w : wrote) std::printf("wrote %s\n", w.c_str());
  }
  AddItemTimes(&rep);  // for mmt bench scale
  return rep;
}

}  // namespace mmt::bench
