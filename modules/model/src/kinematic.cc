#include "mmt/model/kinematic.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "mmt/align/nearest.h"
#include "mmt/body/model_io.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/bytes.h"
#include "mmt/core/error.h"
#include "mmt/core/finite.h"
#include "mmt/core/progress.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/hull/hull_io.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::model {
namespace {

using Vec3 = Eigen::Vector3d;
namespace fs = std::filesystem;

constexpr double kDeg = M_PI / 180.0;

// The limb chains: (upper joint, lower joint) and the parts they move.
struct Chain {
  int upper, lower;
};
constexpr std::array<Chain, 4> kChains = {
    {{body::kShoulderL, body::kElbowL}, {body::kShoulderR, body::kElbowR}, {body::kHipL, body::kKneeL}, {body::kHipR, body::kKneeR}}};

std::vector<Vec3> PointsOf(const hull::SurfaceCloud& s, const std::vector<uint8_t>& labels, int part) {
  std::vector<Vec3> out;
  for (size_t i = 0; i < s.points.size(); ++i) {
    if (labels[i] == part) out.push_back(s.points[i].cast<double>());
  }
  return out;
}

// Direction of a part's long axis, pointing away from `from`.
Vec3 LongAxis(const std::vector<Vec3>& pts, const Vec3& from, const Vec3& fallback) {
  if (pts.size() < 10) return fallback;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : pts) mean += p;
  mean /= pts.size();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const Vec3& p : pts) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Vec3 a = es.eigenvectors().col(2);
  if (a.dot(mean - from) < 0) a = -a;
  return a;
}

Eigen::Matrix3d FrameFromAxes(const Vec3& x_in, const Vec3& z_in) {
  const Vec3 x = x_in.normalized();
  Vec3 z = z_in - z_in.dot(x) * x;
  z.normalize();
  Eigen::Matrix3d a;
  a.col(0) = x;
  a.col(1) = z.cross(x);
  a.col(2) = z;
  return a;
}

}  // namespace

Eigen::Matrix<uint8_t, 3, 1> PartColor(int part) {
  static const uint8_t c[body::kNumParts][3] = {{180, 180, 180}, {230, 60, 50},  {250, 160, 40}, {40, 120, 230}, {60, 200, 230},
                                                {120, 200, 60},  {230, 230, 60}, {170, 80, 210}, {240, 120, 200}};
  const int p = std::clamp(part, 0, body::kNumParts - 1);
  return {c[p][0], c[p][1], c[p][2]};
}

KinematicModel AssembleModel(const hull::SurfaceCloud& surface, const hull::OccupancyGrid& voxels,
                             const std::array<ExerciseResult, body::kNumJoints>& ex, const std::string& name) {
  const size_t N = surface.points.size();
  for (int j = 0; j < body::kNumJoints; ++j) {
    if (ex[j].moving.size() != N) {
      throw Error(std::string("model: the exercise of ") + body::JointTable(j).name + " segmented " + std::to_string(ex[j].moving.size()) +
                  " points, the surface has " + std::to_string(N));
    }
  }
  KinematicModel m;
  m.surface = surface;
  m.voxels = voxels;

  // Parts: a point that moves in a chain's upper exercise belongs to its upper part, in its lower
  // exercise to its lower part (the lower part moves in both); between chains the stronger
  // evidence wins.
  m.labels.assign(N, body::kTorso);
  for (size_t i = 0; i < N; ++i) {
    double best = 0;
    for (const Chain& c : kChains) {
      const bool up = ex[c.upper].moving[i], low = ex[c.lower].moving[i];
      if (!up && !low) continue;
      const double e = std::max(up ? ex[c.upper].evidence[i] : 0.0f, low ? ex[c.lower].evidence[i] : 0.0f);
      if (m.labels[i] != body::kTorso && e <= best) continue;
      best = e;
      m.labels[i] = static_cast<uint8_t>(low ? body::JointTable(c.lower).child_part : body::JointTable(c.upper).child_part);
    }
  }

  // Height and floor from the surface.
  double zmin = 1e300, zmax = -1e300;
  for (const auto& p : surface.points) {
    zmin = std::min<double>(zmin, p.z());
    zmax = std::max<double>(zmax, p.z());
  }
  m.height_m = zmax - zmin;
  const double h = m.height_m;

  body::BodyModel& b = m.body;
  b = body::MakeBodyModel(body::BodyDimensions{}, name);  // the default limit table (docs/formats.md)
  b.name = name;
  for (int j = 0; j < body::kNumJoints; ++j) b.joint_in_rest[j] = ex[j].centre;

  // Bones: z of each joint frame.
  std::array<Vec3, body::kNumJoints> bone;
  for (const Chain& c : kChains) {
    bone[c.upper] = (b.joint_in_rest[c.lower] - b.joint_in_rest[c.upper]).normalized();
    const int lower_part = body::JointTable(c.lower).child_part;
    bone[c.lower] = LongAxis(PointsOf(surface, m.labels, lower_part), b.joint_in_rest[c.lower], bone[c.upper]);
  }
  // Forwards: elbows flex forwards, knees backwards (x = z cross forward for the elbow).
  Vec3 forward = Vec3::Zero();
  for (const Chain& c : kChains) {
    const Vec3 x = ex[c.lower].axis.normalized();
    const Vec3 f = x.cross(bone[c.lower]);
    const bool knee = c.lower == body::kKneeL || c.lower == body::kKneeR;
    forward += knee ? Vec3(-f) : f;
  }
  forward.z() = 0;
  if (forward.norm() < 1e-6) forward = Vec3(0, -1, 0);
  forward.normalize();
  for (const Chain& c : kChains) {
    b.rest_from_joint[c.upper] = FrameFromAxes(bone[c.upper].cross(forward), bone[c.upper]);
    b.rest_from_joint[c.lower] = FrameFromAxes(ex[c.lower].axis, bone[c.lower]);
  }
  b.root_in_rest = 0.5 * (b.joint_in_rest[body::kHipL] + b.joint_in_rest[body::kHipR]) + Vec3(0, 0, 0.03 * h);

  // Observed ranges (joint frame), and limits widened to include them.
  for (int j = 0; j < body::kNumJoints; ++j) {
    const body::JointInfo& info = body::JointTable(j);
    JointEstimate& e = m.joints[j];
    const ExerciseResult& r = ex[j];
    e.sequence = r.sequence;
    e.centre = r.centre;
    e.centre_std_mm = r.centre_std_mm;
    e.ill_conditioned = r.ill_conditioned;
    e.axis = r.axis;
    e.axis_spread_deg = r.axis_spread_deg;
    e.alternations = r.alternations;
    e.label_changes = r.label_changes;
    e.placement_cost_px = r.placement_cost_px;
    e.ms = r.ms;
    e.message = r.message;
    for (uint8_t v : r.moving) e.moving_points += v;
    e.observed_min_deg.assign(info.dof, 0.0);
    e.observed_max_deg.assign(info.dof, 0.0);
    const Eigen::Matrix3d model_from_ex = r.exercise_from_model.rotation.transpose();
    for (size_t f = 0; f < r.moving_motions.size(); ++f) {
      // The part's rotation relative to the rest, in model axes, then in the joint's frame.
      const Eigen::Matrix3d rel = r.base_motions[f].rotation.transpose() * r.moving_motions[f].rotation;
      const Vec3 w = model_from_ex * RotationToAngleAxis(rel);
      Eigen::VectorXd d(info.dof);
      if (info.dof == 3)
        d = b.rest_from_joint[j].transpose() * w;
      else
        d[0] = r.angle_deg[f] * kDeg;
      for (int k = 0; k < info.dof; ++k) {
        e.observed_min_deg[k] = std::min(e.observed_min_deg[k], d[k] / kDeg);
        e.observed_max_deg[k] = std::max(e.observed_max_deg[k], d[k] / kDeg);
        body::DofLimit& l = b.limits[info.pose_offset + k];
        l.lower = std::min(l.lower, d[k]);
        l.upper = std::max(l.upper, d[k]);
      }
    }
  }

  // Sites from the parts' geometry (Winter's proportions where the surface says nothing).
  b.sites.clear();
  for (const Chain& c : kChains) {
    const bool arm = c.upper == body::kShoulderL || c.upper == body::kShoulderR;
    const bool left = c.upper == body::kShoulderL || c.upper == body::kHipL;
    const std::string suffix = left ? "_l" : "_r";
    const int part = body::JointTable(c.lower).child_part;
    const Vec3 o = b.joint_in_rest[c.lower], z = bone[c.lower];
    const std::vector<Vec3> pts = PointsOf(surface, m.labels, part);
    if (arm) {
      double reach = 0.254 * h;  // forearm and hand (Winter) when the part has no points
      if (!pts.empty()) {
        reach = 0;
        for (const Vec3& p : pts) reach = std::max(reach, (p - o).dot(z));
      }
      b.sites.push_back({"wrist" + suffix, part, o + z * (reach * 0.146 / 0.254)});
      b.sites.push_back({"hand" + suffix, part, o + z * reach});
    } else {
      // The ankle on the shank's axis at 3.9% of the height above the floor; heel and toe are the
      // part's lowest points furthest back and forward.
      const double s = std::abs(z.z()) > 1e-6 ? (zmin + 0.039 * h - o.z()) / z.z() : 0.246 * h;
      const Vec3 ankle = o + z * s;
      Vec3 toe = ankle + Vec3(0, 0, -0.039 * h) + 0.122 * h * forward, heel = ankle + Vec3(0, 0, -0.039 * h) - 0.03 * h * forward;
      double tmax = -1e300, tmin = 1e300;
      for (const Vec3& p : pts) {
        if (p.z() > zmin + 0.03) continue;
        const double f = (p - ankle).dot(forward);
        if (f > tmax) tmax = f, toe = p;
        if (f < tmin) tmin = f, heel = p;
      }
      b.sites.push_back({"ankle" + suffix, part, ankle});
      b.sites.push_back({"heel" + suffix, part, heel});
      b.sites.push_back({"toe" + suffix, part, toe});
    }
  }
  {
    Vec3 top = Vec3::Zero();
    int n = 0;
    for (size_t i = 0; i < N; ++i) {
      if (m.labels[i] == body::kTorso && surface.points[i].z() > zmax - 0.05) top += surface.points[i].cast<double>(), ++n;
    }
    if (n > 0) top /= n;
    top.z() = zmax;
    b.sites.push_back({"neck", body::kTorso, top - Vec3(0, 0, 0.130 * h)});
    b.sites.push_back({"head", body::kTorso, top - Vec3(0, 0, 0.067 * h)});
    b.sites.push_back({"head_top", body::kTorso, top});
  }
  b.Check();

  // Voxels take the part of the nearest surface point.
  std::vector<Eigen::Vector3f> centres;
  for (int k = 0; k < voxels.nz; ++k) {
    for (int j = 0; j < voxels.ny; ++j) {
      for (int i = 0; i < voxels.nx; ++i) {
        if (voxels.Get(i, j, k)) centres.push_back(voxels.Center(i, j, k).cast<float>());
      }
    }
  }
  const align::NearestIndex index(surface.points);
  std::vector<int> nn;
  std::vector<float> d2;
  index.Nearest(centres, &nn, &d2);
  m.voxel_labels.resize(centres.size());
  for (size_t v = 0; v < centres.size(); ++v) m.voxel_labels[v] = nn[v] >= 0 ? m.labels[nn[v]] : static_cast<uint8_t>(body::kTorso);
  return m;
}

std::array<std::string, body::kNumJoints> ExerciseSequences(const capture::CaptureFolder& cap, const std::string& prefix) {
  std::array<std::string, body::kNumJoints> seqs;
  for (int j = 0; j < body::kNumJoints; ++j) {
    seqs[j] = prefix + body::JointTable(j).name;
    bool found = false;
    for (const auto& s : cap.sequences()) found = found || s.name == seqs[j];
    if (!found) {
      std::string have;
      for (const auto& s : cap.sequences()) have += (have.empty() ? "" : ", ") + s.name;
      throw InputError(cap.dir().string(), 0, "sequences",
                       "no exercise sequence '" + seqs[j] + "' for joint " + body::JointTable(j).name + " (the capture has " + have +
                           "); every joint needs its exercise");
    }
  }
  return seqs;
}

ModelTurntable BuildModelTurntable(const capture::CaptureFolder& cap, const BuildOptions& o, const fs::path& model_dir) {
  Timer t;
  ModelTurntable tt;
  const fs::path tt_dir = model_dir / "turntable";
  std::error_code ec;
  if (o.reuse_turntable && fs::exists(tt_dir / "refined_hull.ply", ec) && fs::exists(tt_dir / "refined_hull.occ", ec)) {
    tt.surface = hull::ReadSurfacePly(tt_dir / "refined_hull.ply");
    tt.refined = hull::ReadOccupancy(tt_dir / "refined_hull.occ");
  } else {
    TurntableOptions to = o.turntable;
    to.threads = o.threads;
    to.progress = o.progress;
    TurntableResult r = BuildTurntableModel(cap, to);
    WriteTurntableModel(r, to, model_dir);
    tt.surface = std::move(r.refined_surface);
    tt.refined = std::move(r.refined);
  }
  if (tt.surface.points.size() < 100)
    throw Error("model: the refined turntable hull has too few surface points (" + std::to_string(tt.surface.points.size()) + ")");
  tt.ms = t.ElapsedMs();
  return tt;
}

ExerciseResult EstimateModelJoint(const capture::CaptureFolder& cap, const BuildOptions& o, const ModelTurntable& tt, int j) {
  const std::string seq = o.exercise_prefix + body::JointTable(j).name;
  ExerciseOptions eo = o.exercise;
  eo.threads = o.threads;
  ExerciseResult ex = EstimateJoint(cap, seq, j, ToModelSurface(tt.surface, tt.refined.voxel), eo);
  const std::string stage = std::string("model: joint ") + body::JointTable(j).name + " from " + seq;
  CheckFinite(ex.centre, stage, "centre");
  CheckFinite(ex.axis, stage, "axis");
  for (size_t f = 0; f < ex.moving_motions.size(); ++f)
    CheckFinite(ex.moving_motions[f], stage, "motion of the part in frame", static_cast<long long>(f));
  for (size_t f = 0; f < ex.angle_deg.size(); ++f) CheckFinite(ex.angle_deg[f], stage, "angle in frame", static_cast<long long>(f));
  return ex;
}

KinematicModel AssembleKinematicModel(const ModelTurntable& tt, const std::array<ExerciseResult, body::kNumJoints>& ex, const std::string& name,
                                      double ms_exercises) {
  Timer t;
  KinematicModel m = AssembleModel(tt.surface, tt.refined, ex, name);
  const double ms_assemble = t.ElapsedMs();
  m.timings_ms = {{"turntable", tt.ms}, {"exercises", ms_exercises}, {"assemble", ms_assemble}, {"total", tt.ms + ms_exercises + ms_assemble}};
  return m;
}

KinematicModel BuildKinematicModel(const capture::CaptureFolder& cap, const BuildOptions& o, const fs::path& model_dir) {
  // Every exercise must be there before any work starts.
  ExerciseSequences(cap, o.exercise_prefix);
  const ModelTurntable tt = BuildModelTurntable(cap, o, model_dir);
  std::array<ExerciseResult, body::kNumJoints> ex;
  Progress progress("exercises", body::kNumJoints, nullptr);
  Timer t;
  for (int j = 0; j < body::kNumJoints; ++j) {
    ex[j] = EstimateModelJoint(cap, o, tt, j);
    if (o.progress) progress.Advance();
  }
  progress.Finish();
  return AssembleKinematicModel(tt, ex, cap.subject(), t.ElapsedMs());
}

namespace {

void PutRigid(ByteWriter& w, const Rigid3d& r) {
  w.Put(r.rotation);
  w.Put(r.translation);
}
Rigid3d GetRigid(ByteReader& r) {
  Rigid3d x;
  x.rotation = r.Get<Eigen::Matrix3d>();
  x.translation = r.Get<Eigen::Vector3d>();
  return x;
}
void PutRigids(ByteWriter& w, const std::vector<Rigid3d>& v) {
  w.Put<uint64_t>(v.size());
  for (const auto& x : v) PutRigid(w, x);
}
std::vector<Rigid3d> GetRigids(ByteReader& r) {
  std::vector<Rigid3d> v(r.GetCount(sizeof(Eigen::Matrix3d) + sizeof(Eigen::Vector3d)));
  for (auto& x : v) x = GetRigid(r);
  return v;
}
void CheckEnd(const ByteReader& r, const char* what) {
  if (!r.AtEnd()) throw Error(std::string("model: ") + what + ": bytes left over (not what Pack wrote)");
}

}  // namespace

std::string PackTurntable(const ModelTurntable& tt) {
  ByteWriter w;
  const hull::SurfaceCloud& s = tt.surface;
  w.PutVector(s.points);
  w.PutVector(s.normals);
  w.PutVector(s.colors);
  w.PutVector(s.seen_by);
  w.PutVector(s.voxels);
  const hull::OccupancyGrid& g = tt.refined;
  w.Put(g.origin);
  w.Put(g.voxel);
  w.Put(g.nx);
  w.Put(g.ny);
  w.Put(g.nz);
  w.PutVector(g.bits);
  w.Put(tt.ms);
  return w.bytes();
}

ModelTurntable UnpackTurntable(std::string_view bytes) {
  ByteReader r(bytes);
  ModelTurntable tt;
  hull::SurfaceCloud& s = tt.surface;
  s.points = r.GetVector<Eigen::Vector3f>();
  s.normals = r.GetVector<Eigen::Vector3f>();
  s.colors = r.GetVector<Eigen::Matrix<uint8_t, 3, 1>>();
  s.seen_by = r.GetVector<uint8_t>();
  s.voxels = r.GetVector<Eigen::Vector3i>();
  hull::OccupancyGrid& g = tt.refined;
  g.origin = r.Get<Eigen::Vector3d>();
  g.voxel = r.Get<double>();
  g.nx = r.Get<int>();
  g.ny = r.Get<int>();
  g.nz = r.Get<int>();
  g.bits = r.GetVector<uint64_t>();
  tt.ms = r.Get<double>();
  CheckEnd(r, "a turntable");
  return tt;
}

std::string PackExercise(const ExerciseResult& e) {
  ByteWriter w;
  w.PutString(e.sequence);
  w.Put(e.joint);
  w.Put(e.hinge);
  w.Put(e.frames);
  PutRigid(w, e.exercise_from_model);
  PutRigids(w, e.base_motions);
  PutRigids(w, e.moving_motions);
  w.PutVector(e.angle_deg);
  w.Put(e.centre);
  w.Put(e.centre_cov);
  w.Put(e.centre_std_mm);
  w.Put(e.ill_conditioned);
  w.Put(e.axis);
  w.Put(e.axis_spread_deg);
  w.PutVector(e.moving);
  w.PutVector(e.evidence);
  w.Put(e.alternations);
  w.PutVector(e.label_changes);
  w.Put(e.placement_cost_px);
  w.Put(e.ms);
  w.PutNamed(e.timings_ms);
  w.PutString(e.message);
  return w.bytes();
}

ExerciseResult UnpackExercise(std::string_view bytes) {
  ByteReader r(bytes);
  ExerciseResult e;
  e.sequence = r.GetString();
  e.joint = r.Get<int>();
  e.hinge = r.Get<bool>();
  e.frames = r.Get<int>();
  e.exercise_from_model = GetRigid(r);
  e.base_motions = GetRigids(r);
  e.moving_motions = GetRigids(r);
  e.angle_deg = r.GetVector<double>();
  e.centre = r.Get<Eigen::Vector3d>();
  e.centre_cov = r.Get<Eigen::Matrix3d>();
  e.centre_std_mm = r.Get<double>();
  e.ill_conditioned = r.Get<bool>();
  e.axis = r.Get<Eigen::Vector3d>();
  e.axis_spread_deg = r.Get<double>();
  e.moving = r.GetVector<uint8_t>();
  e.evidence = r.GetVector<float>();
  e.alternations = r.Get<int>();
  e.label_changes = r.GetVector<int>();
  e.placement_cost_px = r.Get<double>();
  e.ms = r.Get<double>();
  e.timings_ms = r.GetNamed();
  e.message = r.GetString();
  CheckEnd(r, "an exercise");
  return e;
}

void WriteKinematicModel(const KinematicModel& m, const fs::path& dir) {
  fs::create_directories(dir);
  body::WriteBodyModel(m.body, dir / "model.yaml");
  raster::TriangleMesh cloud;
  cloud.vertices = m.surface.points;
  raster::MeshAttributes a;
  a.normals = m.surface.normals;
  a.colors = m.surface.colors;
  if (a.colors.size() != cloud.vertices.size()) a.colors.clear();
  a.vertex_uchar["part"] = m.labels;
  raster::WritePly(dir / "parts.ply", cloud, a);
  raster::TriangleMesh vox;
  for (int k = 0; k < m.voxels.nz; ++k) {
    for (int j = 0; j < m.voxels.ny; ++j) {
      for (int i = 0; i < m.voxels.nx; ++i) {
        if (m.voxels.Get(i, j, k)) vox.vertices.push_back(m.voxels.Center(i, j, k).cast<float>());
      }
    }
  }
  raster::MeshAttributes va;
  va.vertex_uchar["part"] = m.voxel_labels;
  raster::WritePly(dir / "voxels.ply", vox, va);
  hull::WriteOccupancy(m.voxels, dir / "voxels.occ");

  nlohmann::ordered_json j;
  j["format"] = "mmt-kinematic-model-1";
  j["name"] = m.body.name;
  j["height_m"] = m.height_m;
  j["voxel_m"] = m.voxels.voxel;
  j["surface_points"] = m.surface.points.size();
  j["voxels"] = m.voxel_labels.size();
  std::array<int, body::kNumParts> count{};
  for (uint8_t l : m.labels) ++count[l];
  for (int p = 0; p < body::kNumParts; ++p) j["part_points"][body::PartName(p)] = count[p];
  for (int k = 0; k < body::kNumJoints; ++k) {
    const JointEstimate& e = m.joints[k];
    nlohmann::ordered_json q;
    q["sequence"] = e.sequence;
    q["centre"] = {e.centre.x(), e.centre.y(), e.centre.z()};
    q["centre_std_mm"] = e.centre_std_mm;
    q["ill_conditioned"] = e.ill_conditioned;
    if (body::JointTable(k).dof == 1) {
      q["axis"] = {e.axis.x(), e.axis.y(), e.axis.z()};
      q["axis_spread_deg"] = e.axis_spread_deg;
    }
    q["observed_min_deg"] = e.observed_min_deg;
    q["observed_max_deg"] = e.observed_max_deg;
    q["moving_points"] = e.moving_points;
    q["alternations"] = e.alternations;
    q["label_changes"] = e.label_changes;
    q["placement_cost_px"] = e.placement_cost_px;
    q["ms"] = e.ms;
    if (!e.message.empty()) q["message"] = e.message;
    j["joints"][body::JointTable(k).name] = q;
  }
  for (const auto& [k, v] : m.timings_ms) j["timings_ms"][k] = v;
  WriteFileAtomic(dir / "joints.json", j.dump(2) + "\n");
}

KinematicModel ReadKinematicModel(const fs::path& dir) {
  KinematicModel m;
  m.body = body::ReadBodyModel(dir / "model.yaml");
  raster::MeshAttributes a;
  const raster::TriangleMesh cloud = raster::ReadPly(dir / "parts.ply", &a);
  m.surface.points = cloud.vertices;
  m.surface.normals = a.normals;
  m.surface.colors = a.colors;
  const auto it = a.vertex_uchar.find("part");
  if (it == a.vertex_uchar.end()) throw InputError((dir / "parts.ply").string(), 0, "part", "no vertex property 'part'");
  m.labels = it->second;
  for (uint8_t& l : m.labels) {
    if (l >= body::kNumParts) throw InputError((dir / "parts.ply").string(), 0, "part", "label " + std::to_string(l) + " out of range 0-8");
  }
  std::error_code ec;
  if (fs::exists(dir / "voxels.occ", ec)) m.voxels = hull::ReadOccupancy(dir / "voxels.occ");
  if (fs::exists(dir / "joints.json", ec)) {
    const nlohmann::json j = nlohmann::json::parse(ReadTextFile(dir / "joints.json"), nullptr, false);
    if (j.is_discarded()) throw InputError((dir / "joints.json").string(), 0, "", "not valid JSON");
    if (j.contains("height_m") && j["height_m"].is_number()) m.height_m = j["height_m"].get<double>();
    for (int k = 0; k < body::kNumJoints; ++k) {
      const char* n = body::JointTable(k).name;
      if (!j.contains("joints") || !j["joints"].contains(n)) continue;
      const auto& q = j["joints"][n];
      JointEstimate& e = m.joints[k];
      e.centre = m.body.joint_in_rest[k];
      e.centre_std_mm = q.value("centre_std_mm", 0.0);
      e.ill_conditioned = q.value("ill_conditioned", false);
      e.sequence = q.value("sequence", std::string());
      if (q.contains("axis") && q["axis"].is_array() && q["axis"].size() == 3) {
        e.axis = Vec3(q["axis"][0].get<double>(), q["axis"][1].get<double>(), q["axis"][2].get<double>());
      } else {
        e.axis = m.body.HingeAxis(k);
      }
    }
  }
  return m;
}

}  // namespace mmt::model
