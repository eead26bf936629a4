#include "mmt/body/model_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::body {
namespace {

constexpr double kDeg = M_PI / 180.0;

YAML::Node Vec(const Eigen::Vector3d& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int k = 0; k < 3; ++k) n.push_back(v[k]);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

double Deg(double rad) { return std::isfinite(rad) ? rad / kDeg : (rad > 0 ? 1e300 : -1e300); }

}  // namespace

std::string FormatBodyModel(const BodyModel& m) {
  m.Check();
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("mmt body model: 9 parts, 8 joints, 22 DOF; rest pose, metres, Z up, subject facing -Y");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "mmt-body-model-1";
  out << YAML::Key << "name" << YAML::Value << m.name;
  out << YAML::Key << "root" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "position" << YAML::Value << Vec(m.root_in_rest);
  out << YAML::Key << "rotation_limits_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int d = 3; d < 6; ++d) out << YAML::Flow << std::vector<double>{Deg(m.limits[d].lower), Deg(m.limits[d].upper)};
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "joints" << YAML::Value << YAML::BeginSeq;
  for (int j = 0; j < kNumJoints; ++j) {
    const JointInfo& info = JointTable(j);
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << info.name;
    out << YAML::Key << "position" << YAML::Value << Vec(m.joint_in_rest[j]);
    out << YAML::Key << "frame" << YAML::Value << YAML::Comment("columns: flexion (hinge) axis, y = z x x, bone") << YAML::BeginSeq;
    for (int r = 0; r < 3; ++r) out << Vec(m.rest_from_joint[j].row(r).transpose());
    out << YAML::EndSeq;
    out << YAML::Key << "limits_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int k = 0; k < info.dof; ++k) {
      const DofLimit& l = m.limits[info.pose_offset + k];
      out << YAML::Flow << std::vector<double>{Deg(l.lower), Deg(l.upper)};
    }
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "sites" << YAML::Value << YAML::BeginSeq;
  for (const Site& s : m.sites) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name << YAML::Key << "part" << YAML::Value << PartName(s.part)
        << YAML::Key << "position" << YAML::Value << Vec(s.point_in_rest) << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void WriteBodyModel(const BodyModel& m, const std::filesystem::path& path) { WriteFileAtomic(path, FormatBodyModel(m)); }

static BodyModel ParseBodyModelYaml(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    ThrowInputError(file, e.mark.line + 1, "", "malformed YAML: " + e.msg);
  }
  auto fail = [&](const YAML::Node& n, const std::string& field, const std::string& msg) {
    ThrowInputError(file, n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0, field, msg);
  };
  if (!root.IsMap()) fail(root, "", "a body model is a map (format, name, root, joints, sites)");
  auto number = [&](const YAML::Node& n, const std::string& field) {
    double v = 0;
    if (!n.IsScalar() || ParseNumber(n.Scalar(), &v) != NumberStatus::kOk) fail(n, field, "must be a finite number");
    return v;
  };
  auto vec3 = [&](const YAML::Node& n, const std::string& field) {
    if (!n || !n.IsSequence() || n.size() != 3) fail(n, field, "must be three numbers");
    return Eigen::Vector3d(number(n[0], field), number(n[1], field), number(n[2], field));
  };
  auto limit = [&](const YAML::Node& n, const std::string& field) {
    if (!n.IsSequence() || n.size() != 2) fail(n, field, "must be [lower, upper] in degrees");
    const double lo = number(n[0], field), hi = number(n[1], field);
    if (lo > hi) fail(n, field, "lower bound above upper bound");
    return DofLimit{std::abs(lo) >= 1e299 ? lo : lo * kDeg, std::abs(hi) >= 1e299 ? hi : hi * kDeg};
  };
  BodyModel m;
  if (root["format"] && root["format"].as<std::string>() != "mmt-body-model-1") fail(root["format"], "format", "expected mmt-body-model-1");
  m.name = root["name"] ? root["name"].as<std::string>() : "unnamed";
  const YAML::Node r = root["root"];
  if (!r) fail(root, "root", "missing");
  m.root_in_rest = vec3(r["position"], "root.position");
  if (const YAML::Node rl = r["rotation_limits_deg"]) {
    if (!rl.IsSequence() || rl.size() != 3) fail(rl, "root.rotation_limits_deg", "must be three [lower, upper] pairs");
    for (int k = 0; k < 3; ++k) m.limits[3 + k] = limit(rl[k], "root.rotation_limits_deg");
  }
  const YAML::Node joints = root["joints"];
  if (!joints || !joints.IsSequence() || joints.size() != kNumJoints) fail(joints, "joints", "must list the 8 joints");
  std::array<bool, kNumJoints> seen{};
  for (const auto& jn : joints) {
    const std::string name = jn["name"] ? jn["name"].as<std::string>() : "";
    const int j = JointFromName(name);
    if (j < 0) fail(jn, "joints", "unknown joint '" + name + "'");
    if (seen[j]) fail(jn, "joints." + name, "listed twice");
    seen[j] = true;
    const std::string f = "joints." + name;
    m.joint_in_rest[j] = vec3(jn["position"], f + ".position");
    const YAML::Node fr = jn["frame"];
    if (!fr || !fr.IsSequence() || fr.size() != 3) fail(fr, f + ".frame", "must be three rows of three numbers");
    for (int row = 0; row < 3; ++row) m.rest_from_joint[j].row(row) = vec3(fr[row], f + ".frame").transpose();
    const YAML::Node lim = jn["limits_deg"];
    const int dof = JointTable(j).dof;
    if (!lim || !lim.IsSequence() || static_cast<int>(lim.size()) != dof)
      fail(lim, f + ".limits_deg", "must be " + std::to_string(dof) + " [lower, upper] pairs");
    for (int k = 0; k < dof; ++k) m.limits[JointTable(j).pose_offset + k] = limit(lim[k], f + ".limits_deg");
  }
  if (const YAML::Node sites = root["sites"]) {
    for (const auto& sn : sites) {
      Site s;
      s.name = sn["name"] ? sn["name"].as<std::string>() : "";
      const std::string part = sn["part"] ? sn["part"].as<std::string>() : "";
      s.part = PartFromName(part);
      if (s.name.empty() || s.part < 0) fail(sn, "sites", "each site needs a name and a part (torso, upper_arm_l, ...)");
      s.point_in_rest = vec3(sn["position"], "sites." + s.name + ".position");
      m.sites.push_back(s);
    }
  }
  try {
    m.Check();
  } catch (const Error& e) {
    ThrowInputError(file, 0, "", e.what());
  }
  return m;
}

BodyModel ReadBodyModel(const std::filesystem::path& path) { return ParseBodyModel(ReadTextFile(path), path.string()); }

bool ReadPoseRow(const std::filesystem::path& csv, int frame, Pose* pose) {
  std::error_code ec;
  if (!std::filesystem::exists(csv, ec)) return false;
  const std::string text = ReadTextFile(csv);
  const auto lines = SplitLines(text);
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string_view> cells = SplitFields(lines[i]);
    long long f = -1;
    if (cells.size() != 2 + kNumDof || !ParseInteger(cells[0], &f)) {
      ThrowInputError(csv.string(), static_cast<int>(i) + 1, "", "expected frame, time_s and 22 DOF values");
    }
    if (f != frame) continue;
    for (int d = 0; d < kNumDof; ++d) {
      if (ParseNumber(cells[2 + d], &(*pose)[d]) != NumberStatus::kOk) {
        ThrowInputError(csv.string(), static_cast<int>(i) + 1, DofName(d), "not a finite number");
      }
    }
    return true;
  }
  return false;
}

BodyModel ParseBodyModel(const std::string& text, const std::string& file) {
  // yaml-cpp throws its own exceptions for values of the wrong kind (a map where a string is
  // expected, ...): one line naming the file and the line, as every other bad input.
  try {
    return ParseBodyModelYaml(text, file);
  } catch (const YAML::Exception& e) {
    ThrowInputError(file, e.mark.is_null() ? 0 : e.mark.line + 1, "", "unexpected value: " + e.msg);
  }
}

}  // namespace mmt::body
