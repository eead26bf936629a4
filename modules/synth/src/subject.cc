#include "mmt/synth/subject.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "decimate.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"

namespace mmt::synth {
namespace {

using Vec3 = Eigen::Vector3d;
using body::kLowerArmL;
using body::kLowerArmR;
using body::kLowerLegL;
using body::kLowerLegR;
using body::kNumParts;
using body::kTorso;
using body::kUpperArmL;
using body::kUpperArmR;
using body::kUpperLegL;
using body::kUpperLegR;

// Polynomial smooth minimum: equals min(a, b) when |a - b| >= k, blends within k.
double SmoothMin(double a, double b, double k) {
  if (k <= 0) return std::min(a, b);
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

struct Primitive {
  enum Kind { kRoundCone, kEllipsoid } kind;
  int part;
  int group;  // 0 torso, 1/2 arms, 3/4 legs
  Vec3 a, b;  // round cone: end points; ellipsoid: centre (a)
  double ra = 0, rb = 0;  // round cone radii at a and b
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // ellipsoid: columns are its axes
  Vec3 radii = Vec3::Ones();

  // Round cone: exact distance to the convex hull of two spheres (a, ra), (b, rb).
  // Ellipsoid: the first-order distance estimate k0 (k0 - 1) / k1 (k0 = |q/r|, k1 = |q/r^2|).
  double Distance(const Vec3& p) const {
    if (kind == kEllipsoid) {
      const Vec3 q = axes.transpose() * (p - a);
      const double k0 = q.cwiseQuotient(radii).norm();
      const double k1 = q.cwiseQuotient(radii.cwiseProduct(radii)).norm();
      if (k1 < 1e-12) return -radii.minCoeff();
      return k0 * (k0 - 1.0) / k1;
    }
    const Vec3 ba = b - a;
    const double l2 = ba.squaredNorm();
    const double rr = ra - rb;
    const double a2 = l2 - rr * rr;
    const double il2 = 1.0 / l2;
    const Vec3 pa = p - a;
    const double y = pa.dot(ba);
    const double z = y - l2;
    const Vec3 xv = pa * l2 - ba * y;
    const double x2 = xv.squaredNorm();
    const double y2 = y * y * l2;
    const double z2 = z * z * l2;
    const double k = (rr >= 0 ? 1.0 : -1.0) * rr * rr * x2;
    if ((z >= 0 ? 1.0 : -1.0) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - rb;
    if ((y >= 0 ? 1.0 : -1.0) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - ra;
    return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - ra;
  }
};

Primitive Cone(int part, int group, const Vec3& a, const Vec3& b, double ra, double rb) {
  Primitive p{Primitive::kRoundCone, part, group, a, b, ra, rb};
  return p;
}

Primitive Ellipsoid(int part, int group, const Vec3& c, const Eigen::Matrix3d& axes, const Vec3& radii) {
  Primitive p{Primitive::kEllipsoid, part, group, c, c};
  p.axes = axes;
  p.radii = radii;
  return p;
}

// Frame whose first column is `along`, second as close to `toward` as can be.
Eigen::Matrix3d FrameAlong(const Vec3& along, const Vec3& toward) {
  const Vec3 x = along.normalized();
  const Vec3 y = (toward - toward.dot(x) * x).normalized();
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = x.cross(y);
  return m;
}

float Hash(int x, int y, int z) {
  uint32_t h = static_cast<uint32_t>(x) * 73856093u ^ static_cast<uint32_t>(y) * 19349663u ^ static_cast<uint32_t>(z) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return static_cast<float>(h & 0xffffffu) / static_cast<float>(0xffffff);
}

// Trilinear value noise in [0, 1] at a scale of `cell` metres.
float ValueNoise(const Eigen::Vector3f& p, float cell) {
  const Eigen::Vector3f q = p / cell;
  const Eigen::Vector3f f = q.array().floor();
  const Eigen::Vector3f t = q - f;
  const Eigen::Vector3f s = t.array() * t.array() * (3.0f - 2.0f * t.array());
  const int x = static_cast<int>(f.x()), y = static_cast<int>(f.y()), z = static_cast<int>(f.z());
  auto lerp = [](float a, float b, float u) { return a + (b - a) * u; };
  const float c00 = lerp(Hash(x, y, z), Hash(x + 1, y, z), s.x());
  const float c10 = lerp(Hash(x, y + 1, z), Hash(x + 1, y + 1, z), s.x());
  const float c01 = lerp(Hash(x, y, z + 1), Hash(x + 1, y, z + 1), s.x());
  const float c11 = lerp(Hash(x, y + 1, z + 1), Hash(x + 1, y + 1, z + 1), s.x());
  return lerp(lerp(c00, c10, s.y()), lerp(c01, c11, s.y()), s.z());
}

float Fract(float v) { return v - std::floor(v); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// The implicit body.

struct BodySurface {
  std::vector<Primitive> primitives;
  double k_torso, k_limb, k_union;
  Eigen::AlignedBox3d bounds;

  // Smooth union within the torso, each arm and each leg, then a tighter union of the five groups
  // (so arms and legs do not web into the trunk).
  double Value(const Vec3& p) const {
    double g[5] = {1e9, 1e9, 1e9, 1e9, 1e9};
    for (const Primitive& prim : primitives) {
      const double d = prim.Distance(p);
      g[prim.group] = SmoothMin(g[prim.group], d, prim.group == 0 ? k_torso : k_limb);
    }
    double v = g[0];
    for (int k = 1; k < 5; ++k) v = SmoothMin(v, g[k], k_union);
    return v;
  }

  // Distance to the nearest primitive of every part.
  std::array<double, kNumParts> PartDistances(const Vec3& p) const {
    std::array<double, kNumParts> d;
    d.fill(1e9);
    for (const Primitive& prim : primitives) d[prim.part] = std::min(d[prim.part], prim.Distance(p));
    return d;
  }
};

namespace {

BodySurface BuildSurface(const body::BodyModel& m, const SubjectSpec& spec) {
  const double s = spec.dims.height_m / 1.75;
  const BodyShape& b = spec.shape;
  const double g = b.girth_scale;
  BodySurface surf;
  surf.k_torso = 0.045 * s;
  surf.k_limb = 0.02 * s;
  surf.k_union = 0.014 * s;
  auto site = [&](const char* n) {
    const int i = m.FindSite(n);
    if (i < 0) throw Error(std::string("subject: body model has no site ") + n);
    return m.sites[i].point_in_rest;
  };
  const double hip_z = m.joint_in_rest[body::kHipL].z();
  const double shoulder_z = m.joint_in_rest[body::kShoulderL].z();
  const double l = shoulder_z - hip_z;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  auto& P = surf.primitives;
  // Trunk.
  P.push_back(Ellipsoid(kTorso, 0, Vec3(0, 0.005 * s, hip_z + 0.03 * s), I, Vec3(b.hip_half_width * s * g, b.hip_half_depth * s * g, 0.115 * s)));
  P.push_back(Ellipsoid(kTorso, 0, Vec3(0, 0.0, hip_z + 0.42 * l), I, Vec3(b.waist_half_width * s * g, b.waist_half_depth * s * g, 0.17 * l)));
  P.push_back(Ellipsoid(kTorso, 0, Vec3(0, -0.008 * s, hip_z + 0.72 * l), I, Vec3(b.chest_half_width * s * g, b.chest_half_depth * s * g, 0.27 * l)));
  const double sx = m.joint_in_rest[body::kShoulderL].x();
  for (double side : {1.0, -1.0}) {
    P.push_back(Cone(kTorso, 0, Vec3(side * 0.45 * sx, 0.0, shoulder_z - 0.035 * s), Vec3(side * sx, 0.0, shoulder_z - 0.005 * s), 0.062 * s * g,
                     0.055 * s * g));
  }
  P.push_back(Cone(kTorso, 0, Vec3(0, 0.01 * s, shoulder_z - 0.04 * s), site("neck") + Vec3(0, 0.01 * s, 0), b.neck_radius * s * g,
                   b.neck_radius * s * 0.95));
  const Vec3 head = site("head");
  P.push_back(Ellipsoid(kTorso, 0, head + Vec3(0, 0.004 * s, 0), I, Vec3(b.head_half_width * s, b.head_half_depth * s, b.head_half_height * s)));
  // Nose and chin give the face some relief.
  P.push_back(Ellipsoid(kTorso, 0, head + Vec3(0, -(b.head_half_depth - 0.004) * s, -0.012 * s), I, Vec3(0.011 * s, 0.016 * s, 0.022 * s)));
  // Limbs.
  const int arm_part[2] = {kUpperArmL, kUpperArmR};
  const int leg_part[2] = {kUpperLegL, kUpperLegR};
  for (int side = 0; side < 2; ++side) {
    const char* suf = side == 0 ? "_l" : "_r";
    const int sh = side == 0 ? body::kShoulderL : body::kShoulderR;
    const int hp = side == 0 ? body::kHipL : body::kHipR;
    const Vec3 shoulder = m.joint_in_rest[sh], elbow = m.joint_in_rest[sh + 1];
    const Vec3 wrist = site((std::string("wrist") + suf).c_str()), hand = site((std::string("hand") + suf).c_str());
    const Vec3 hip = m.joint_in_rest[hp], knee = m.joint_in_rest[hp + 1];
    const Vec3 ankle = site((std::string("ankle") + suf).c_str());
    const Vec3 heel = site((std::string("heel") + suf).c_str()), toe = site((std::string("toe") + suf).c_str());
    const int ga = 1 + side, gl = 3 + side;
    P.push_back(Cone(arm_part[side], ga, shoulder, elbow, b.upper_arm_radius * s * g, b.elbow_radius * s * g));
    P.push_back(Cone(arm_part[side] + 1, ga, elbow, wrist, b.elbow_radius * s * g, b.wrist_radius * s * g));
    const Vec3 arm_dir = (hand - wrist).normalized();
    P.push_back(Ellipsoid(arm_part[side] + 1, ga, 0.5 * (wrist + hand) - 0.01 * s * arm_dir, FrameAlong(arm_dir, Vec3(0, -1, 0)),
                          Vec3(0.5 * (hand - wrist).norm() + 0.01 * s, b.hand_half_width * s, b.hand_half_thickness * s)));
    P.push_back(Cone(leg_part[side], gl, hip, knee, b.thigh_radius * s * g, b.knee_radius * s * g));
    P.push_back(Cone(leg_part[side] + 1, gl, knee, ankle, b.knee_radius * s * g, b.ankle_radius * s * g));
    const Vec3 foot_axis = toe - heel;
    P.push_back(Ellipsoid(leg_part[side] + 1, gl, 0.5 * (heel + toe) + Vec3(0, 0, b.foot_half_height * s), FrameAlong(foot_axis, Vec3(0, 0, 1)),
                          Vec3(0.5 * foot_axis.norm() + 0.012 * s, b.foot_half_height * s, b.foot_half_width * s)));
  }
  surf.bounds.setEmpty();
  for (const Primitive& prim : P) {
    const double r = prim.kind == Primitive::kEllipsoid ? prim.radii.maxCoeff() : std::max(prim.ra, prim.rb);
    surf.bounds.extend(prim.a - Vec3::Constant(r));
    surf.bounds.extend(prim.a + Vec3::Constant(r));
    surf.bounds.extend(prim.b - Vec3::Constant(r));
    surf.bounds.extend(prim.b + Vec3::Constant(r));
  }
  return surf;
}

// Marching tetrahedra on a regular grid, each cube split into six tetrahedra around its main
// diagonal (Kuhn's triangulation, consistent between neighbouring cubes). The zero set of the
// piecewise-linear interpolant is then a closed 2-manifold wherever no grid value is exactly zero
// (zeros are nudged), and crossing points on shared grid edges are shared vertices.
raster::TriangleMesh Polygonize(const BodySurface& surf, double cell) {
  const Vec3 lo = surf.bounds.min() - Vec3::Constant(3 * cell);
  const Vec3 hi = surf.bounds.max() + Vec3::Constant(3 * cell);
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1;
  const int nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / cell)) + 1;
  std::vector<float> f(static_cast<size_t>(nx) * ny * nz);
  auto index = [&](int x, int y, int z) { return (static_cast<size_t>(z) * ny + y) * nx + x; };
  ParallelFor(nz, [&](int z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        float v = static_cast<float>(surf.Value(lo + Vec3(x, y, z) * cell));
        if (std::abs(v) < 1e-9f) v = 1e-9f;
        f[index(x, y, z)] = v;
      }
    }
  });
  raster::TriangleMesh mesh;
  std::unordered_map<uint64_t, int> edge_vertex;
  edge_vertex.reserve(1 << 18);
  auto vertex_on = [&](size_t ia, size_t ib, const Vec3& pa, const Vec3& pb) {
    const uint64_t key = ia < ib ? (static_cast<uint64_t>(ia) << 32 | ib) : (static_cast<uint64_t>(ib) << 32 | ia);
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const double fa = f[ia], fb = f[ib];
    const double t = fa / (fa - fb);
    mesh.vertices.push_back((pa + t * (pb - pa)).cast<float>());
    const int id = static_cast<int>(mesh.vertices.size()) - 1;
    edge_vertex.emplace(key, id);
    return id;
  };
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int z = 0; z + 1 < nz; ++z) {
    for (int y = 0; y + 1 < ny; ++y) {
      for (int x = 0; x + 1 < nx; ++x) {
        // Skip cubes whose eight values share a sign.
        bool pos = false, neg = false;
        for (int c = 0; c < 8; ++c) {
          const float v = f[index(x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1))];
          (v < 0 ? neg : pos) = true;
        }
        if (!(pos && neg)) continue;
        for (const auto& perm : perms) {
          // det[e_p0, e_p0 + e_p1, e_p0 + e_p1 + e_p2] = sign of the permutation.
          const int tet_sign = (perm[0] == 0 && perm[1] == 1) || (perm[0] == 1 && perm[1] == 2) || (perm[0] == 2 && perm[1] == 0) ? 1 : -1;
          int g[4][3];
          g[0][0] = x, g[0][1] = y, g[0][2] = z;
          for (int k = 1; k < 4; ++k) {
            for (int a = 0; a < 3; ++a) g[k][a] = g[k - 1][a];
            g[k][perm[k - 1]] += 1;
          }
          size_t id[4];
          Vec3 pt[4];
          float v[4];
          int inside[4], outside[4], ni = 0, no = 0;
          for (int k = 0; k < 4; ++k) {
            id[k] = index(g[k][0], g[k][1], g[k][2]);
            pt[k] = lo + Vec3(g[k][0], g[k][1], g[k][2]) * cell;
            v[k] = f[id[k]];
            if (v[k] < 0)
              inside[ni++] = k;
            else
              outside[no++] = k;
          }
          if (ni == 0 || no == 0) continue;
          // Orientation by combinatorics rather than by (possibly degenerate) triangle normals: a
          // positively oriented tet (a, b, c, d) puts triangle (ab, ac, ad) facing away from a,
          // and quad (a0b0, a0b1, a1b1, a1b0) facing from {a0, a1} towards {b0, b1}.
          auto sign_of = [&](int o0, int o1, int o2, int o3) {
            const int o[4] = {o0, o1, o2, o3};
            int inversions = 0;
            for (int i = 0; i < 4; ++i) {
              for (int j = i + 1; j < 4; ++j) inversions += o[i] > o[j];
            }
            return ((inversions & 1) ? -1 : 1) * tet_sign;
          };
          auto ev = [&](int a, int b2) { return vertex_on(id[a], id[b2], pt[a], pt[b2]); };
          auto emit = [&](int a, int b2, int c, bool keep) {
            if (keep)
              mesh.faces.emplace_back(a, b2, c);
            else
              mesh.faces.emplace_back(a, c, b2);
          };
          if (ni == 1 || no == 1) {
            const bool lone_inside = ni == 1;
            const int lone = lone_inside ? inside[0] : outside[0];
            const int* others = lone_inside ? outside : inside;
            const bool keep = (sign_of(lone, others[0], others[1], others[2]) > 0) == lone_inside;
            emit(ev(lone, others[0]), ev(lone, others[1]), ev(lone, others[2]), keep);
          } else {
            const int a0 = inside[0], a1 = inside[1], b0 = outside[0], b1 = outside[1];
            const bool keep = sign_of(a0, a1, b0, b1) > 0;
            const int q0 = ev(a0, b0), q1 = ev(a0, b1), q2 = ev(a1, b1), q3 = ev(a1, b0);
            emit(q0, q1, q2, keep);
            emit(q0, q2, q3, keep);
          }
        }
      }
    }
  }
  return mesh;
}

double SmoothStep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

bool Adjacent(int a, int b) { return body::PartParent(a) == b || body::PartParent(b) == a; }

}  // namespace

// ---------------------------------------------------------------------------------------------

const std::vector<std::string>& BuiltinSubjectNames() {
  static const std::vector<std::string> names = {"subject1", "subject2", "subject3"};
  return names;
}

SubjectSpec BuiltinSubject(const std::string& name) {
  SubjectSpec s;
  s.name = name;
  if (name == "subject1") {
    s.dims.height_m = 1.78;
    s.clothing = Clothing{};  // navy/white stripes, short sleeves, jeans
  } else if (name == "subject2") {
    s.dims.height_m = 1.60;
    s.dims.shoulder_half_width = 0.098;
    s.dims.hip_half_width = 0.056;
    s.dims.arm_length_scale = 0.97;
    s.shape.chest_half_width = 0.14;
    s.shape.chest_half_depth = 0.10;
    s.shape.waist_half_width = 0.115;
    s.shape.hip_half_width = 0.172;
    s.shape.thigh_radius = 0.082;
    s.shape.girth_scale = 1.06;
    s.clothing.skin = {0.72f, 0.52f, 0.40f};
    s.clothing.hair = {0.22f, 0.12f, 0.05f};
    s.clothing.hair_length = 0.9;
    s.clothing.hair_line = 0.45;
    s.clothing.shirt = {0.70f, 0.08f, 0.08f};
    s.clothing.shirt_second = {0.06f, 0.05f, 0.05f};
    s.clothing.shirt_pattern = Pattern::kChecks;
    s.clothing.pattern_period_m = 0.025;
    s.clothing.sleeve_length = 1.85;
    s.clothing.trousers = {0.62f, 0.52f, 0.34f};
    s.clothing.denim = false;
    s.clothing.shoes = {0.05f, 0.05f, 0.05f};
  } else if (name == "subject3") {
    s.dims.height_m = 1.93;
    s.dims.shoulder_half_width = 0.11;
    s.dims.hip_half_width = 0.055;
    s.shape.girth_scale = 1.12;
    s.shape.waist_half_width = 0.15;
    s.shape.waist_half_depth = 0.115;
    s.shape.thigh_radius = 0.078;
    s.clothing.skin = {0.45f, 0.30f, 0.20f};
    s.clothing.hair = {0.05f, 0.04f, 0.03f};
    s.clothing.hair_line = 0.55;
    s.clothing.shirt = {0.10f, 0.42f, 0.20f};
    s.clothing.shirt_second = {0.95f, 0.80f, 0.10f};
    s.clothing.shirt_pattern = Pattern::kLogo;
    s.clothing.sleeve_length = 0.35;
    s.clothing.trousers = {0.06f, 0.06f, 0.07f};
    s.clothing.denim = false;
    s.clothing.shoes = {0.90f, 0.90f, 0.88f};
  } else {
    throw Error("unknown built-in subject '" + name + "' (known: subject1, subject2, subject3)");
  }
  return s;
}

double Subject::Implicit(const Eigen::Vector3d& point_in_rest) const { return surface->Value(point_in_rest); }

Subject MakeSubject(const SubjectSpec& spec) {
  if (!(spec.cell_m > 0.001) || spec.cell_m > 0.05) throw Error("subject " + spec.name + ": cell_m must be in (1 mm, 5 cm]");
  Subject subj;
  subj.spec = spec;
  subj.model = body::MakeBodyModel(spec.dims, spec.name);
  auto surface = std::make_shared<BodySurface>(BuildSurface(subj.model, spec));
  subj.surface = surface;
  const BodySurface& surf = *surface;
  subj.rest = Polygonize(surf, spec.cell_m);
  if (spec.target_edge_m > 0) {
    // Equilateral triangles of edge L have area sqrt(3)/4 L^2.
    const double area = raster::SurfaceArea(subj.rest);
    const int target = static_cast<int>(area / (0.4330127 * spec.target_edge_m * spec.target_edge_m));
    subj.rest = Decimate(subj.rest, std::max(target, 1000));
  }

  // Landmarks for the albedo.
  const body::BodyModel& m = subj.model;
  const auto site = [&](const char* n) { return m.sites[m.FindSite(n)].point_in_rest.cast<float>(); };
  AlbedoLandmarks& lm = subj.landmarks;
  lm.scale = static_cast<float>(spec.dims.height_m / 1.75);
  lm.head = site("head");
  lm.neck_z = site("neck").z();
  lm.shoulder_z = static_cast<float>(m.joint_in_rest[body::kShoulderL].z());
  lm.belt_z = static_cast<float>(m.joint_in_rest[body::kHipL].z() + 0.07 * lm.scale);
  lm.chest_z = lm.shoulder_z - 0.17f * lm.scale;
  lm.head_half_height = static_cast<float>(spec.shape.head_half_height) * lm.scale;
  lm.ankle_z = site("ankle_l").z();
  const char* tips[4] = {"wrist_l", "wrist_r", "ankle_l", "ankle_r"};
  for (int part = 1; part < kNumParts; ++part) {
    const int j = body::PartJoint(part);
    lm.bone_from[part] = m.joint_in_rest[j].cast<float>();
    const bool upper = part == kUpperArmL || part == kUpperArmR || part == kUpperLegL || part == kUpperLegR;
    const int tip = part == kLowerArmL ? 0 : part == kLowerArmR ? 1 : part == kLowerLegL ? 2 : 3;
    lm.bone_to[part] = upper ? m.joint_in_rest[j + 1].cast<float>() : site(tips[tip]);
  }

  // Normals from the gradient of the implicit function (outward: towards positive values).
  const double h = 0.25 * spec.cell_m;
  const size_t nv = subj.rest.vertices.size();
  subj.rest_normals.resize(nv);
  subj.skin.resize(nv);
  subj.vertex_part.resize(nv);
  const double s = spec.dims.height_m / 1.75;
  ParallelFor(static_cast<int>(nv), [&](int v) {
    const Vec3 p = subj.rest.vertices[v].cast<double>();
    Vec3 gr;
    for (int a = 0; a < 3; ++a) {
      Vec3 e = Vec3::Zero();
      e[a] = h;
      gr[a] = surf.Value(p + e) - surf.Value(p - e);
    }
    subj.rest_normals[v] = gr.normalized().cast<float>();
    // Skinning: the nearest part, blended with the nearest adjacent part within a band.
    const auto d = surf.PartDistances(p);
    int k1 = 0;
    for (int k = 1; k < kNumParts; ++k) {
      if (d[k] < d[k1]) k1 = k;
    }
    int k2 = -1;
    for (int k = 0; k < kNumParts; ++k) {
      if (k != k1 && Adjacent(k, k1) && (k2 < 0 || d[k] < d[k2])) k2 = k;
    }
    raster::SkinInfluence w;
    w.part = {static_cast<uint8_t>(k1), static_cast<uint8_t>(k2 < 0 ? k1 : k2)};
    w.weight = {1.0f, 0.0f};
    if (k2 >= 0) {
      const bool trunk_joint = k1 == kTorso || k2 == kTorso;
      const double band = (trunk_joint ? 0.045 : 0.03) * s;
      const double w2 = 0.5 * (1.0 - SmoothStep(0.0, band, d[k2] - d[k1]));
      w.weight = {static_cast<float>(1.0 - w2), static_cast<float>(w2)};
    }
    subj.skin[v] = w;
    subj.vertex_part[v] = static_cast<uint8_t>(k1);
  });
  subj.face_part.resize(subj.rest.faces.size());
  for (size_t fi = 0; fi < subj.rest.faces.size(); ++fi) {
    const auto& f = subj.rest.faces[fi];
    const uint8_t a = subj.vertex_part[f[0]], b = subj.vertex_part[f[1]], c = subj.vertex_part[f[2]];
    subj.face_part[fi] = (b == c) ? b : a;
  }
  return subj;
}

void PoseSurface(const Subject& subject, const body::Pose& pose, std::vector<Eigen::Vector3f>* vertices, std::vector<Eigen::Vector3f>* normals) {
  raster::Skin(subject.rest.vertices, subject.skin, body::WorldFromParts(subject.model, pose), vertices, &subject.rest_normals, normals);
}

// ---------------------------------------------------------------------------------------------
// Albedo: clothing, skin, hair and a face, as functions of the rest-pose point.

Eigen::Vector3f Subject::Albedo(const Eigen::Vector3f& p, int part) const {
  const Clothing& c = spec.clothing;
  const float s = static_cast<float>(spec.dims.height_m / 1.75);
  // The noises are made only where a branch below reads them (the blotches only on skin): they are
  // most of what an image of the subject costs.
  auto grain_at = [&] { return ValueNoise(p, 0.006f * s); };  // fine texture, a few pixels across
  auto skin = [&]() -> Eigen::Vector3f {
    const float blotch = ValueNoise(p + Eigen::Vector3f(7.1f, 3.3f, 1.7f), 0.03f * s);
    return c.skin * (0.92f + 0.10f * grain_at() + 0.06f * blotch);
  };
  auto shirt = [&]() -> Eigen::Vector3f {
    const float period = static_cast<float>(c.pattern_period_m);
    bool second = false;
    switch (c.shirt_pattern) {
      case Pattern::kPlain:
        break;
      case Pattern::kStripes:
        second = Fract(p.z() / period) < 0.5f;
        break;
      case Pattern::kChecks: {
        const int parity = static_cast<int>(std::floor(p.x() / period) + std::floor(p.y() / period) + std::floor(p.z() / period));
        second = (parity & 1) != 0;
        // A thin crossing line every period, as a tartan has.
        if (Fract(p.z() / period) < 0.12f) return Eigen::Vector3f(0.85f, 0.80f, 0.70f) * (0.9f + 0.1f * grain_at());
        break;
      }
      case Pattern::kLogo: {
        // A five-pointed star in a ring on the chest, seen from the front (y < 0).
        if (part == kTorso && p.y() < 0) {
          const float u = p.x(), v = p.z() - landmarks.chest_z;
          const float r = std::hypot(u, v), a = std::atan2(v, u);
          const float star = 0.035f * s * (0.62f + 0.38f * std::cos(5.0f * (a - static_cast<float>(M_PI) / 2)));
          second = r < star || (r > 0.055f * s && r < 0.065f * s);
        }
        break;
      }
    }
    return (second ? c.shirt_second : c.shirt) * (0.88f + 0.18f * grain_at());
  };
  auto trousers = [&]() -> Eigen::Vector3f {
    float k = 0.85f + 0.2f * grain_at();
    if (c.denim) k *= 0.85f + 0.3f * (Fract((p.x() + p.y() + p.z()) / (0.007f * s)) < 0.5f ? 1.0f : 0.0f);
    return c.trousers * k;
  };

  const AlbedoLandmarks& lm = landmarks;
  // Position along a part's bone: 0 at its joint, 1 at its distal end.
  auto along = [&](int pt) {
    const Eigen::Vector3f d = lm.bone_to[pt] - lm.bone_from[pt];
    return (p - lm.bone_from[pt]).dot(d) / d.squaredNorm();
  };

  switch (part) {
    case kTorso: {
      if (p.z() < lm.belt_z) {
        if (p.z() > lm.belt_z - 0.035f * s) return Eigen::Vector3f(0.12f, 0.08f, 0.05f) * (0.9f + 0.2f * grain_at());  // belt
        return trousers();
      }
      if (p.z() < lm.neck_z - 0.03f * s) {
        // Round neckline at the front.
        const float dz = p.z() - (lm.shoulder_z - 0.02f * s);
        if (p.y() < 0 && dz > 0 && std::abs(p.x()) < 0.07f * s) return skin();
        return shirt();
      }
      // Head and neck.
      const Eigen::Vector3f q = p - lm.head;
      const float hh = lm.head_half_height;
      const bool front = q.y() < -0.03f * s;
      if (q.z() > c.hair_line * hh && (q.y() > -0.06f * s || q.z() > (c.hair_line + 0.25f) * hh)) {
        return c.hair * (0.8f + 0.4f * Fract((q.x() * 0.3f + q.z()) / (0.004f * s)));
      }
      if (q.y() > 0.0f && q.z() > -c.hair_length * hh) return c.hair * (0.8f + 0.4f * grain_at());
      if (front) {
        const float x = std::abs(q.x()), z = q.z();
        auto ell = [&](float cx, float cz, float rx, float rz) {
          const float u = (x - cx) / (rx * s), w = (z - cz) / (rz * s);
          return u * u + w * w < 1.0f;
        };
        if (ell(0.032f * s, 0.013f * s, 0.006f, 0.006f)) return Eigen::Vector3f(0.20f, 0.12f, 0.06f);  // iris
        if (ell(0.032f * s, 0.013f * s, 0.014f, 0.0075f)) return Eigen::Vector3f(0.92f, 0.92f, 0.90f);  // eye white
        if (ell(0.032f * s, 0.034f * s, 0.019f, 0.0045f)) return c.hair * 0.8f;  // brow
        const float u = q.x() / (0.025f * s), w = (z + 0.052f * s) / (0.0085f * s);
        if (u * u + w * w < 1.0f) return Eigen::Vector3f(0.62f, 0.22f, 0.22f);  // mouth
        const float nu = q.x() / (0.012f * s), nw = (z + 0.02f * s) / (0.006f * s);
        if (nu * nu + nw * nw < 1.0f) return skin() * 0.75f;  // nostrils' shadow
      }
      return skin();
    }
    case kUpperArmL:
    case kUpperArmR:
      return along(part) < c.sleeve_length ? shirt() : skin();
    case kLowerArmL:
    case kLowerArmR:
      return 1.0f + along(part) < c.sleeve_length ? shirt() : skin();
    case kUpperLegL:
    case kUpperLegR:
      return trousers();
    default: {
      if (p.z() < lm.ankle_z + 0.012f * s) {
        const float sole = p.z() < 0.012f * s ? 0.5f : 1.0f;
        return c.shoes * sole * (0.9f + 0.2f * grain_at());
      }
      return along(part) < c.trouser_length ? trousers() : skin();
    }
  }
}

}  // namespace mmt::synth
