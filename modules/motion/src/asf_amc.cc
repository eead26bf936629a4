#include "mmt/motion/asf_amc.h"

#include <cmath>
#include <map>

#include "mmt/core/error.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"

namespace mmt::motion {
namespace {

constexpr double kDeg = M_PI / 180.0;

// One degree of freedom of a bone: rotation (rx, ry, rz) or translation (tx, ty, tz) about an axis.
struct Dof {
  bool rotation = true;
  int axis = 0;
};

struct AsfBone {
  std::string name;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double length = 0.0;
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();  // C: world_from_bone at rest
  std::vector<Dof> dofs;
  int parent = -1;  // bone index, -1 = root
  int line = 0;
};

struct AsfSkeleton {
  double length_unit = 1.0;  // ASF `units length`: file lengths are inches * length_unit
  bool degrees = true;
  std::vector<Dof> root_order;
  Eigen::Matrix3d root_axis = Eigen::Matrix3d::Identity();
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  std::vector<AsfBone> bones;
  std::map<std::string, int> index;
};

class LineReader {
 public:
  LineReader(std::string_view text, std::string file) : lines_(SplitLines(text)), file_(std::move(file)) {}
  bool Next(std::vector<std::string_view>* tokens, int* line) {
    while (pos_ < lines_.size()) {
      const std::string_view l = lines_[pos_++];
      auto t = SplitWhitespace(l);
      if (t.empty() || t[0].front() == '#') continue;
      *tokens = std::move(t);
      *line = static_cast<int>(pos_);
      return true;
    }
    return false;
  }
  void Back() { --pos_; }
  const std::string& file() const { return file_; }

 private:
  std::vector<std::string_view> lines_;
  size_t pos_ = 0;
  std::string file_;
};

[[noreturn]] void Fail(const std::string& file, int line, const std::string& field, const std::string& msg) {
  ThrowInputError(file, line, field, msg);
}

double Num(std::string_view s, const std::string& file, int line, const std::string& field) {
  double v = 0;
  switch (ParseNumber(s, &v)) {
    case NumberStatus::kOk:
      return v;
    case NumberStatus::kNotFinite:
      Fail(file, line, field, "'" + Excerpt(s) + "' is not a finite number");
    case NumberStatus::kSyntax:
      break;
  }
  Fail(file, line, field, "expected a number, found '" + Excerpt(s) + "'");
}

bool ParseDof(std::string_view name, Dof* d) {
  const std::string n = ToLower(name);
  if (n.size() != 2 || (n[0] != 'r' && n[0] != 't') || n[1] < 'x' || n[1] > 'z') return false;
  d->rotation = n[0] == 'r';
  d->axis = n[1] - 'x';
  return true;
}

// `axis ax ay az XYZ`: the axis listed first is applied first (innermost), as for AMC values:
// C = R_Z(az) R_Y(ay) R_X(ax) for "XYZ" - the convention of the CMU database's own viewer.
Eigen::Matrix3d AxisFrame(const std::vector<std::string_view>& t, size_t first, bool degrees, const std::string& file, int line,
                          const std::string& field) {
  if (t.size() != first + 4) Fail(file, line, field, "expected three angles and an axis order");
  Eigen::Vector3d a;
  for (int k = 0; k < 3; ++k) a[k] = Num(t[first + k], file, line, field) * (degrees ? kDeg : 1.0);
  const std::string order = ToLower(t[first + 3]);
  if (!IsTaitBryanOrder(order)) Fail(file, line, field, "axis order must be three distinct axes, found '" + Excerpt(t[first + 3]) + "'");
  Eigen::Matrix3d c = Eigen::Matrix3d::Identity();
  for (char axis : order) c = AxisRotation(axis - 'x', a[axis - 'x']) * c;
  return c;
}

AsfSkeleton ParseAsf(std::string_view text, const std::string& file) {
  AsfSkeleton s;
  LineReader r(text, file);
  std::vector<std::string_view> t;
  int line = 0;
  bool have_bonedata = false, have_hierarchy = false;
  std::string section;
  while (r.Next(&t, &line)) {
    if (t[0].front() == ':') {
      section = ToLower(t[0].substr(1));
      if (section == "bonedata") have_bonedata = true;
      if (section == "hierarchy") have_hierarchy = true;
      continue;
    }
    const std::string key = ToLower(t[0]);
    if (section == "units") {
      if (key == "length") {
        if (t.size() < 2) Fail(file, line, "units.length", "missing value");
        s.length_unit = Num(t[1], file, line, "units.length");
        if (!(s.length_unit > 0)) Fail(file, line, "units.length", "must be positive");
      } else if (key == "angle") {
        if (t.size() < 2) Fail(file, line, "units.angle", "missing value");
        const std::string u = ToLower(t[1]);
        if (u != "deg" && u != "rad") Fail(file, line, "units.angle", "must be deg or rad, found '" + Excerpt(t[1]) + "'");
        s.degrees = u == "deg";
      }
    } else if (section == "root") {
      if (key == "order") {
        s.root_order.clear();
        for (size_t k = 1; k < t.size(); ++k) {
          Dof d;
          if (!ParseDof(t[k], &d)) Fail(file, line, "root.order", "unknown channel '" + Excerpt(t[k]) + "'");
          s.root_order.push_back(d);
        }
      } else if (key == "axis") {
        if (t.size() != 2 || !IsTaitBryanOrder(ToLower(t[1]))) Fail(file, line, "root.axis", "expected an axis order such as XYZ");
      } else if (key == "position" || key == "orientation") {
        if (t.size() != 4) Fail(file, line, "root." + key, "expected three numbers");
        Eigen::Vector3d v;
        for (int k = 0; k < 3; ++k) v[k] = Num(t[1 + k], file, line, "root." + key);
        if (key == "position") {
          s.root_position = v;
        } else {
          const Eigen::Vector3d r = v * (s.degrees ? kDeg : 1.0);
          s.root_axis = AxisRotation(2, r.z()) * AxisRotation(1, r.y()) * AxisRotation(0, r.x());
        }
      }
    } else if (section == "bonedata") {
      if (key != "begin") Fail(file, line, "bonedata", "expected 'begin', found '" + Excerpt(t[0]) + "'");
      AsfBone b;
      b.line = line;
      bool have_dir = false, have_len = false;
      while (true) {
        if (!r.Next(&t, &line)) Fail(file, line, "bonedata", "unexpected end of file inside a bone (truncated?)");
        const std::string k = ToLower(t[0]);
        const std::string field = "bonedata." + (b.name.empty() ? std::string("?") : Excerpt(b.name));
        if (k == "end") break;
        if (k == "name") {
          if (t.size() != 2) Fail(file, line, field + ".name", "expected one name");
          b.name = std::string(t[1]);
        } else if (k == "direction") {
          if (t.size() != 4) Fail(file, line, field + ".direction", "expected three numbers");
          for (int a = 0; a < 3; ++a) b.direction[a] = Num(t[1 + a], file, line, field + ".direction");
          have_dir = true;
        } else if (k == "length") {
          if (t.size() != 2) Fail(file, line, field + ".length", "expected one number");
          b.length = Num(t[1], file, line, field + ".length");
          if (b.length < 0) Fail(file, line, field + ".length", "negative");
          have_len = true;
        } else if (k == "axis") {
          b.axis = AxisFrame(t, 1, s.degrees, file, line, field + ".axis");
        } else if (k == "dof") {
          for (size_t a = 1; a < t.size(); ++a) {
            Dof d;
            if (!ParseDof(t[a], &d)) Fail(file, line, field + ".dof", "unknown or unsupported dof '" + Excerpt(t[a]) + "'");
            if (!d.rotation) Fail(file, line, field + ".dof", "bone translation dof '" + Excerpt(t[a]) + "' is not supported");
            b.dofs.push_back(d);
          }
        } else if (k == "limits") {
          // Limits continue on following lines "(lo hi)"; they are informative only here.
          while (r.Next(&t, &line)) {
            if (t[0].front() != '(') {
              r.Back();
              break;
            }
          }
        }
        // id, bodymass, cofmass and other keys carry nothing the skeleton needs.
      }
      if (b.name.empty()) Fail(file, b.line, "bonedata", "bone without a name");
      if (!have_dir || !have_len) Fail(file, b.line, "bonedata." + Excerpt(b.name), "needs direction and length");
      const double n = b.direction.norm();
      if (n < 1e-12) Fail(file, b.line, "bonedata." + Excerpt(b.name) + ".direction", "zero vector");
      b.direction /= n;
      if (s.index.count(b.name) || b.name == "root") Fail(file, b.line, "bonedata." + Excerpt(b.name), "bone name used twice");
      s.index[b.name] = static_cast<int>(s.bones.size());
      s.bones.push_back(std::move(b));
    } else if (section == "hierarchy") {
      if (key == "begin" || key == "end") continue;
      const std::string parent(t[0]);
      int p = -1;
      if (parent != "root") {
        auto it = s.index.find(parent);
        if (it == s.index.end()) Fail(file, line, "hierarchy", "unknown bone '" + Excerpt(parent) + "'");
        p = it->second;
      }
      for (size_t k = 1; k < t.size(); ++k) {
        auto it = s.index.find(std::string(t[k]));
        if (it == s.index.end()) Fail(file, line, "hierarchy", "unknown bone '" + Excerpt(t[k]) + "'");
        s.bones[it->second].parent = p;
      }
    }
  }
  if (!have_bonedata) Fail(file, 0, "bonedata", "missing section");
  if (!have_hierarchy) Fail(file, 0, "hierarchy", "missing section");
  if (s.root_order.empty()) Fail(file, 0, "root.order", "missing");
  return s;
}

// Rotation M of an AMC line: elementary rotations composed in dof order, the first listed applied
// first (innermost), M = R_n ... R_2 R_1 - the CMU viewer's convention (e.g. rx ry rz -> Rz Ry Rx).
Eigen::Matrix3d DofRotation(const std::vector<Dof>& dofs, const std::vector<double>& values, bool degrees) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  for (size_t k = 0; k < dofs.size(); ++k) {
    if (dofs[k].rotation) m = AxisRotation(dofs[k].axis, values[k] * (degrees ? kDeg : 1.0)) * m;
  }
  return m;
}

}  // namespace

MotionClip ParseAsfAmc(std::string_view asf_text, const std::string& asf_name, std::string_view amc_text, const std::string& amc_name,
                       const AmcOptions& options) {
  const AsfSkeleton s = ParseAsf(asf_text, asf_name);
  if (!(options.fps > 0)) throw Error("AMC frame rate must be positive");

  MotionClip clip;
  clip.format = "ASF/AMC";
  clip.frame_time_s = 1.0 / options.fps;
  clip.metres_per_unit = 0.0254 / s.length_unit;

  // Joint 0 = root; bones follow in a depth-first order from the hierarchy (parents first).
  SkeletonJoint root;
  root.name = "root";
  root.offset = s.root_position;
  for (const Dof& d : s.root_order) {
    if (!d.rotation) root.channels.push_back(static_cast<Channel>(d.axis));
  }
  for (Channel c : {Channel::kZrotation, Channel::kYrotation, Channel::kXrotation}) root.channels.push_back(c);
  clip.AddJoint(root);
  // Bones in depth-first order from the root, with an explicit stack (an ASF hierarchy can be
  // nested far deeper than the call stack could follow), each child list in file order.
  std::vector<std::vector<int>> children(s.bones.size() + 1);  // [0]: the root's, [b + 1]: bone b's
  for (size_t b = 0; b < s.bones.size(); ++b) children[s.bones[b].parent + 1].push_back(static_cast<int>(b));
  std::vector<int> joint_of_bone(s.bones.size(), -1);
  std::vector<int> order;
  struct Visit {
    int bone, depth;  // bone -1: the root
  };
  std::vector<Visit> stack = {{-1, 1}};
  while (!stack.empty()) {
    const Visit v = stack.back();
    stack.pop_back();
    const std::vector<int>& kids = children[v.bone + 1];
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back({*it, v.depth + 1});
    if (v.bone < 0) continue;
    const AsfBone& bone = s.bones[v.bone];
    if (v.depth > kMaxJointDepth) {
      Fail(asf_name, bone.line, "hierarchy",
           "bones nested more than " + std::to_string(kMaxJointDepth) + " deep (no skeleton of a body is; a damaged file?)");
    }
    SkeletonJoint j;
    j.name = bone.name;
    j.parent = bone.parent < 0 ? 0 : joint_of_bone[bone.parent];
    j.offset = bone.parent < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(s.bones[bone.parent].direction * s.bones[bone.parent].length);
    j.channels = {Channel::kZrotation, Channel::kYrotation, Channel::kXrotation};
    joint_of_bone[v.bone] = clip.AddJoint(j);
    order.push_back(v.bone);
  }
  std::vector<bool> has_child(clip.joints.size(), false);
  for (const SkeletonJoint& j : clip.joints)
    if (j.parent >= 0) has_child[j.parent] = true;
  for (size_t b = 0; b < s.bones.size(); ++b) {
    if (joint_of_bone[b] < 0) Fail(asf_name, s.bones[b].line, "hierarchy", "bone '" + Excerpt(s.bones[b].name) + "' is not connected to the root");
    if (!has_child[joint_of_bone[b]]) {
      clip.joints[joint_of_bone[b]].has_end_site = true;
      clip.joints[joint_of_bone[b]].end_site = s.bones[b].direction * s.bones[b].length;
    }
  }

  // AMC: header lines (#, :FULLY-SPECIFIED, :DEGREES), then per frame its number and one line per bone.
  LineReader r(amc_text, amc_name);
  std::vector<std::string_view> t;
  int line = 0;
  bool degrees = s.degrees;
  std::vector<double> frame;
  std::vector<bool> seen;
  long long expected_number = -1;
  int frame_line = 0;
  auto finish_frame = [&]() {
    if (frame.empty()) return;
    for (size_t j = 0; j < seen.size(); ++j) {
      if (!seen[j] && (j == 0 || !s.bones[order[j - 1]].dofs.empty())) {
        const std::string name = j == 0 ? std::string("root") : s.bones[order[j - 1]].name;
        Fail(amc_name, frame_line, "frame " + std::to_string(expected_number) + "." + name, "missing from the frame (truncated?)");
      }
    }
    clip.frames.push_back(frame);
  };
  while (r.Next(&t, &line)) {
    if (t[0].front() == ':') {
      const std::string k = ToLower(t[0]);
      if (k == ":degrees") degrees = true;
      if (k == ":radians") degrees = false;
      continue;
    }
    long long number = 0;
    if (t.size() == 1 && ParseInteger(t[0], &number)) {
      finish_frame();
      if (expected_number >= 0 && number != expected_number + 1) {
        Fail(amc_name, line, "frame number", "expected " + std::to_string(expected_number + 1) + ", found " + std::to_string(number));
      }
      expected_number = number;
      frame_line = line;
      frame.assign(clip.num_channels, 0.0);
      seen.assign(s.bones.size() + 1, false);
      continue;
    }
    if (frame.empty()) Fail(amc_name, line, "frame number", "bone values before the first frame number");
    const std::string bone(t[0]);
    const std::string field = "frame " + std::to_string(expected_number) + "." + Excerpt(bone);
    std::vector<double> v;
    for (size_t k = 1; k < t.size(); ++k) v.push_back(Num(t[k], amc_name, line, field));
    if (bone == "root") {
      if (v.size() != s.root_order.size()) {
        Fail(amc_name, line, field, "expected " + std::to_string(s.root_order.size()) + " values, found " + std::to_string(v.size()));
      }
      if (seen[0]) Fail(amc_name, line, field, "given twice in one frame");
      seen[0] = true;
      int pos = 0;
      for (size_t k = 0; k < v.size(); ++k) {
        if (!s.root_order[k].rotation) frame[clip.joints[0].first_channel + pos++] = v[k];
      }
      const Eigen::Matrix3d m = DofRotation(s.root_order, v, degrees);
      SetJointLocalRotation(clip, 0, s.root_axis * m * s.root_axis.transpose(), frame.data());
      continue;
    }
    auto it = s.index.find(bone);
    if (it == s.index.end()) Fail(amc_name, line, field, "bone not in the skeleton " + asf_name);
    const AsfBone& b = s.bones[it->second];
    if (v.size() != b.dofs.size()) {
      Fail(amc_name, line, field, "expected " + std::to_string(b.dofs.size()) + " values (dof of the ASF), found " + std::to_string(v.size()));
    }
    size_t slot = 1;
    while (order[slot - 1] != it->second) ++slot;
    if (seen[slot]) Fail(amc_name, line, field, "given twice in one frame");
    seen[slot] = true;
    // Local rotation in the parent's rest-aligned frame: L = C M C^-1.
    const Eigen::Matrix3d l = b.axis * DofRotation(b.dofs, v, degrees) * b.axis.transpose();
    SetJointLocalRotation(clip, joint_of_bone[it->second], l, frame.data());
  }
  finish_frame();
  if (clip.frames.empty()) Fail(amc_name, line, "frames", "no frames");
  return clip;
}

MotionClip ReadAsfAmc(const std::filesystem::path& asf, const std::filesystem::path& amc, const AmcOptions& options) {
  const std::string a = ReadTextFile(asf);
  const std::string m = ReadTextFile(amc);
  return ParseAsfAmc(a, asf.string(), m, amc.string(), options);
}

std::filesystem::path FindAsfForAmc(const std::filesystem::path& amc) {
  namespace fs = std::filesystem;
  const fs::path dir = amc.has_parent_path() ? amc.parent_path() : fs::path(".");
  const std::string stem = amc.stem().string();
  const size_t us = stem.find('_');
  std::error_code ec;
  if (us != std::string::npos) {
    const fs::path cmu = dir / (stem.substr(0, us) + ".asf");
    if (fs::exists(cmu, ec)) return cmu;
  }
  const fs::path same = dir / (stem + ".asf");
  if (fs::exists(same, ec)) return same;
  fs::path only;
  int count = 0;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".asf" || e.path().extension() == ".ASF") {
      only = e.path();
      ++count;
    }
  }
  return count == 1 ? only : fs::path();
}

}  // namespace mmt::motion
