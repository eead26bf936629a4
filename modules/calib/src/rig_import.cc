// Calibrations from other tools, each format's conventions in one reader and one writer.

#include "mmt/calib/rig_import.h"

#include <yaml-cpp/yaml.h>

#include <toml++/toml.h>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <pugixml.hpp>
#include <sstream>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"

namespace mmt::calib {
namespace {

namespace fs = std::filesystem;
using capture::Camera;
using capture::Rig;

// Qualisys intrinsics are in sub-pixels: 64 a pixel (the sensor's span sensorMaxU is 64 x the
// last pixel's index).
constexpr double kQualisysSubpixels = 64.0;

// A camera's rotation as a file gives it: orthonormal to capture::kRotationTolerance, replaced by
// the nearest rotation (noted), else an error naming the camera and field.
Eigen::Matrix3d CheckedRotation(const Eigen::Matrix3d& r, const std::string& file, int line, const std::string& field,
                                std::vector<std::string>* notes) {
  if (!r.allFinite()) ThrowInputError(file, line, field, "not finite");
  double dev = 0;
  const std::optional<Eigen::Matrix3d> accepted = capture::AcceptRotation(r, &dev);
  if (!accepted) {
    std::ostringstream m;
    m << "not a rotation (|R^T R - I| = " << dev << ", det " << r.determinant() << "; at most " << capture::kRotationTolerance << " is accepted)";
    ThrowInputError(file, line, field, m.str());
  }
  if (dev > 1e-12) {
    std::ostringstream m;
    m << file << ": " << field << ": orthonormalised (|R^T R - I| was " << dev << ")";
    notes->push_back(m.str());
  }
  return *accepted;
}

Rigid3d FromRodrigues(const Eigen::Vector3d& rvec, const Eigen::Vector3d& t) { return Rigid3d(AngleAxisToRotation<double>(rvec), t); }

// ---------------------------------------------------------------------------------------------
// Qualisys QCA XML.

double Attr(const pugi::xml_node& node, const char* name, const std::string& file, const std::string& field, int line) {
  const pugi::xml_attribute a = node.attribute(name);
  if (!a) ThrowInputError(file, line, field + "." + name, "missing");
  double v = 0;
  if (ParseNumber(a.value(), &v) != NumberStatus::kOk)
    ThrowInputError(file, line, field + "." + name, "not a number: \"" + Excerpt(a.value()) + "\"");
  return v;
}

Rig ReadQualisys(const fs::path& path, double metres_per_unit) {
  const std::string text = ReadTextFile(path);
  const std::string file = path.string();
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size());
  if (!parsed)
    ThrowInputError(file, LineOfOffset(text, static_cast<size_t>(parsed.offset)), "", std::string("malformed XML: ") + parsed.description());
  auto line_of = [&](const pugi::xml_node& n) { return LineOfOffset(text, static_cast<size_t>(n.offset_debug())); };
  const pugi::xml_node cameras = doc.child("calibration").child("cameras");
  if (!cameras) ThrowInputError(file, 0, "calibration.cameras", "missing (not a Qualisys .qca calibration)");
  Rig rig;
  int index = 0;
  for (pugi::xml_node cam = cameras.child("camera"); cam; cam = cam.next_sibling("camera"), ++index) {
    const int line = line_of(cam);
    std::string name = cam.attribute("serial").value();
    if (name.empty()) name = "cam" + std::to_string(index + 1);
    const std::string field = "camera " + name;
    if (cam.attribute("active") && std::string(cam.attribute("active").value()) == "0") {
      rig.notes.push_back(file + ": " + field + ": inactive, left out");
      continue;
    }
    const double rotation = cam.attribute("viewrotation") ? Attr(cam, "viewrotation", file, field, line) : 0;
    if (rotation != 0) ThrowInputError(file, line, field + ".viewrotation", "only 0 is read (a rotated view's axes are not established)");
    const pugi::xml_node fov = cam.child("fov_video");
    const pugi::xml_node tr = cam.child("transform");
    const pugi::xml_node in = cam.child("intrinsic");
    if (!fov) ThrowInputError(file, line, field + ".fov_video", "missing");
    if (!tr) ThrowInputError(file, line, field + ".transform", "missing");
    if (!in) ThrowInputError(file, line, field + ".intrinsic", "missing");
    const std::string ff = field + ".fov_video", tf = field + ".transform", inf = field + ".intrinsic";
    const double left = Attr(fov, "left", file, ff, line_of(fov)), top = Attr(fov, "top", file, ff, line_of(fov));
    const double right = Attr(fov, "right", file, ff, line_of(fov)), bottom = Attr(fov, "bottom", file, ff, line_of(fov));
    Camera c;
    c.name = name;
    c.width = static_cast<int>(right - left + 1);
    c.height = static_cast<int>(bottom - top + 1);
    const int tl = line_of(tr);
    Eigen::Matrix3d r;
    const char* keys[3][3] = {{"r11", "r12", "r13"}, {"r21", "r22", "r23"}, {"r31", "r32", "r33"}};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r(i, j) = Attr(tr, keys[i][j], file, tf, tl);
    const Eigen::Vector3d centre =
        Eigen::Vector3d(Attr(tr, "x", file, tf, tl), Attr(tr, "y", file, tf, tl), Attr(tr, "z", file, tf, tl)) * metres_per_unit;
    // Established on pose2sim-demo (docs/formats.md): the rows of r are the camera's axes in the
    // world (x right, y up, z backward: the view along -z), x y z its centre in millimetres. OpenCV's
    // camera has y down and z forward: flip both.
    const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
    const Eigen::Matrix3d cam_from_world = flip * CheckedRotation(r, file, tl, tf + ".r", &rig.notes);
    c.cam_from_world = Rigid3d(cam_from_world, -cam_from_world * centre);
    const int il = line_of(in);
    c.fx = Attr(in, "focalLengthU", file, inf, il) / kQualisysSubpixels;
    c.fy = Attr(in, "focalLengthV", file, inf, il) / kQualisysSubpixels;
    c.cx = Attr(in, "centerPointU", file, inf, il) / kQualisysSubpixels - left;
    c.cy = Attr(in, "centerPointV", file, inf, il) / kQualisysSubpixels - top;
    c.skew = in.attribute("skew") ? Attr(in, "skew", file, inf, il) / kQualisysSubpixels : 0;
    c.distortion[0] = Attr(in, "radialDistortion1", file, inf, il);
    c.distortion[1] = Attr(in, "radialDistortion2", file, inf, il);
    c.distortion[4] = in.attribute("radialDistortion3") ? Attr(in, "radialDistortion3", file, inf, il) : 0;
    c.distortion[2] = Attr(in, "tangentalDistortion1", file, inf, il);
    c.distortion[3] = Attr(in, "tangentalDistortion2", file, inf, il);
    rig.cameras.push_back(c);
  }
  if (rig.cameras.empty()) ThrowInputError(file, line_of(cameras), "calibration.cameras", "no active camera");
  return rig;
}

void WriteQualisys(const Rig& rig, const fs::path& out) {
  std::ostringstream s;
  s.precision(17);
  s << "<?xml version='1.0' encoding='ASCII'?>\n<calibration source=\"mmt\" type=\"regular\">\n  <cameras>\n";
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  for (const Camera& c : rig.cameras) {
    const Eigen::Matrix3d r = flip * c.cam_from_world.rotation;
    const Eigen::Vector3d p = c.CenterInWorld() * 1000.0;
    const double u = kQualisysSubpixels;
    s << "    <camera active=\"1\" serial=\"" << c.name << "\" viewrotation=\"0\">\n";
    s << "      <fov_video left=\"0\" top=\"0\" right=\"" << c.width - 1 << "\" bottom=\"" << c.height - 1 << "\"/>\n";
    s << "      <transform";
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s << " r" << i + 1 << j + 1 << "=\"" << r(i, j) << "\"";
    s << " x=\"" << p.x() << "\" y=\"" << p.y() << "\" z=\"" << p.z() << "\"/>\n";
    s << "      <intrinsic focalLengthU=\"" << c.fx * u << "\" focalLengthV=\"" << c.fy * u << "\" centerPointU=\"" << c.cx * u
      << "\" centerPointV=\"" << c.cy * u << "\" skew=\"" << c.skew * u << "\" radialDistortion1=\"" << c.distortion[0] << "\" radialDistortion2=\""
      << c.distortion[1] << "\" radialDistortion3=\"" << c.distortion[4] << "\" tangentalDistortion1=\"" << c.distortion[2]
      << "\" tangentalDistortion2=\"" << c.distortion[3] << "\" sensorMinU=\"0\" sensorMaxU=\"" << (c.width - 1) * u
      << "\" sensorMinV=\"0\" sensorMaxV=\"" << (c.height - 1) * u << "\"/>\n";
    s << "    </camera>\n";
  }
  s << "  </cameras>\n</calibration>\n";
  WriteFileAtomic(out, s.str());
}

// ---------------------------------------------------------------------------------------------
// Pose2Sim and Anipose TOML: [cam_NN] tables of name, size, matrix, distortions, rotation,
// translation (fisheye = true is refused: its model is not OpenCV's pinhole).

int LineOf(const toml::node* n) { return n ? static_cast<int>(n->source().begin.line) : 0; }

std::vector<double> Numbers(const toml::table& t, const char* key, size_t count, const std::string& file, const std::string& field) {
  const toml::node* n = t.get(key);
  if (!n) ThrowInputError(file, LineOf(&t), field + "." + key, "missing");
  const toml::array* a = n->as_array();
  if (!a) ThrowInputError(file, LineOf(n), field + "." + key, "must be an array");
  std::vector<double> out;
  a->for_each([&](const toml::node& e) {
    if (const toml::array* row = e.as_array()) {
      row->for_each([&](const toml::node& x) {
        const std::optional<double> v = x.value<double>();
        if (!v || !std::isfinite(*v)) ThrowInputError(file, LineOf(&x), field + "." + key, "holds something that is not a finite number");
        out.push_back(*v);
      });
    } else {
      const std::optional<double> v = e.value<double>();
      if (!v || !std::isfinite(*v)) ThrowInputError(file, LineOf(&e), field + "." + key, "holds something that is not a finite number");
      out.push_back(*v);
    }
  });
  if (count != 0 && out.size() != count)
    ThrowInputError(file, LineOf(n), field + "." + key, "has " + std::to_string(out.size()) + " numbers; " + std::to_string(count) + " expected");
  return out;
}

Rig ReadToml(const fs::path& path, double metres_per_unit) {
  const std::string file = path.string();
  const std::string text = ReadTextFile(path);
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    ThrowInputError(file, static_cast<int>(e.source().begin.line), "", std::string("malformed TOML: ") + std::string(e.description()));
  }
  Rig rig;
  for (const auto& [key, node] : root) {
    if (key.str() == "metadata") continue;
    const toml::table* t = node.as_table();
    if (!t) continue;
    const std::string field(key.str());
    Camera c;
    const toml::node* name = t->get("name");
    c.name = name && name->is_string() ? std::string(*name->value<std::string>()) : field;
    if (const toml::node* fe = t->get("fisheye"); fe && fe->value<bool>().value_or(false))
      ThrowInputError(file, LineOf(fe), field + ".fisheye", "a fisheye camera is not OpenCV's pinhole model: not read");
    const std::vector<double> size = Numbers(*t, "size", 2, file, field);
    c.width = static_cast<int>(std::lround(size[0]));
    c.height = static_cast<int>(std::lround(size[1]));
    const std::vector<double> k = Numbers(*t, "matrix", 9, file, field);
    c.fx = k[0];
    c.skew = k[1];
    c.cx = k[2];
    c.fy = k[4];
    c.cy = k[5];
    if (k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
      ThrowInputError(file, LineOf(t->get("matrix")), field + ".matrix", "not a camera matrix (rows 2 and 3 must be [0 fy cy], [0 0 1])");
    const std::vector<double> d = Numbers(*t, "distortions", 0, file, field);
    if (d.size() != 4 && d.size() != 5 && d.size() != 8)
      ThrowInputError(file, LineOf(t->get("distortions")), field + ".distortions",
                      "has " + std::to_string(d.size()) + " coefficients; 4, 5 or 8 (OpenCV's order) are read");
    for (size_t i = 0; i < d.size(); ++i) c.distortion[i] = d[i];
    const std::vector<double> rv = Numbers(*t, "rotation", 3, file, field);
    const std::vector<double> tv = Numbers(*t, "translation", 3, file, field);
    c.cam_from_world = FromRodrigues(Eigen::Vector3d(rv[0], rv[1], rv[2]), Eigen::Vector3d(tv[0], tv[1], tv[2]) * metres_per_unit);
    rig.cameras.push_back(c);
  }
  if (rig.cameras.empty()) ThrowInputError(file, 0, "", "no camera tables ([cam_01] with size, matrix, distortions, rotation, translation)");
  return rig;
}

void WriteToml(const Rig& rig, const fs::path& out, double units_per_metre, int distortion_count, bool pose2sim) {
  toml::table root;
  for (size_t k = 0; k < rig.cameras.size(); ++k) {
    const Camera& c = rig.cameras[k];
    toml::table t;
    t.insert("name", c.name);
    t.insert("size", toml::array{static_cast<double>(c.width), static_cast<double>(c.height)});
    t.insert("matrix", toml::array{toml::array{c.fx, c.skew, c.cx}, toml::array{0.0, c.fy, c.cy}, toml::array{0.0, 0.0, 1.0}});
    toml::array d;
    for (int i = 0; i < distortion_count; ++i) d.push_back(c.distortion[i]);
    t.insert("distortions", d);
    const Eigen::Vector3d r = RotationToAngleAxis(c.cam_from_world.rotation);
    const Eigen::Vector3d tr = c.cam_from_world.translation * units_per_metre;
    t.insert("rotation", toml::array{r.x(), r.y(), r.z()});
    t.insert("translation", toml::array{tr.x(), tr.y(), tr.z()});
    t.insert("fisheye", false);
    char key[32];
    std::snprintf(key, sizeof key, pose2sim ? "cam_%02zu" : "cam_%zu", pose2sim ? k + 1 : k);
    root.insert(key, t);
  }
  root.insert("metadata", toml::table{{"adjusted", false}, {"error", 0.0}});
  std::ostringstream s;
  s.precision(17);
  s << root << "\n";
  WriteFileAtomic(out, s.str());
}

// ---------------------------------------------------------------------------------------------
// COLMAP's text model.

struct ColmapFiles {
  fs::path cameras, images;
};

ColmapFiles FindPair(const std::vector<fs::path>& files, const char* first, const char* second, const char* format) {
  ColmapFiles f;
  for (const fs::path& p : files) {
    if (fs::is_directory(p)) {
      if (fs::exists(p / first)) f.cameras = p / first;
      if (fs::exists(p / second)) f.images = p / second;
    } else if (p.filename() == first) {
      f.cameras = p;
    } else if (p.filename() == second) {
      f.images = p;
    } else {
      throw InputError(p.string(), 0, "", std::string("not one of ") + format + "'s files (" + first + ", " + second + ", or their folder)");
    }
  }
  if (f.cameras.empty()) throw Error(std::string(format) + ": no " + first + " among the files given");
  if (f.images.empty()) throw Error(std::string(format) + ": no " + second + " among the files given");
  return f;
}

Rig ReadColmap(const std::vector<fs::path>& files, double metres_per_unit) {
  const ColmapFiles f = FindPair(files, "cameras.txt", "images.txt", "colmap");
  std::map<long long, Camera> intrinsics;
  {
    const std::string file = f.cameras.string();
    const std::string text = ReadTextFile(f.cameras);
    const auto lines = SplitLines(text);
    for (size_t i = 0; i < lines.size(); ++i) {
      const int line = static_cast<int>(i) + 1;
      const auto w = SplitWhitespace(lines[i]);
      if (w.empty() || w[0][0] == '#') continue;
      if (w.size() < 4) ThrowInputError(file, line, "", "a camera line is CAMERA_ID MODEL WIDTH HEIGHT PARAMS...");
      long long id = 0, width = 0, height = 0;
      if (!ParseInteger(w[0], &id)) ThrowInputError(file, line, "CAMERA_ID", "not an integer: \"" + Excerpt(w[0]) + "\"");
      if (!ParseInteger(w[2], &width) || !ParseInteger(w[3], &height) || width <= 0 || height <= 0 || width > capture::kMaxImageSide ||
          height > capture::kMaxImageSide)
        ThrowInputError(file, line, "WIDTH HEIGHT", "not an image size");
      std::vector<double> p;
      for (size_t j = 4; j < w.size(); ++j) {
        double v = 0;
        if (ParseNumber(w[j], &v) != NumberStatus::kOk) ThrowInputError(file, line, "PARAMS", "not a number: \"" + Excerpt(w[j]) + "\"");
        p.push_back(v);
      }
      const std::string model(w[1]);
      // Parameters per model (COLMAP's src/colmap/sensor/models.h); the pinhole family only.
      const std::map<std::string, size_t> counts = {{"SIMPLE_PINHOLE", 3}, {"PINHOLE", 4}, {"SIMPLE_RADIAL", 4},
                                                    {"RADIAL", 5},         {"OPENCV", 8},  {"FULL_OPENCV", 12}};
      const auto it = counts.find(model);
      if (it == counts.end())
        ThrowInputError(file, line, "MODEL",
                        "\"" + Excerpt(model) + "\" is not read (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV are)");
      if (p.size() != it->second)
        ThrowInputError(file, line, "PARAMS", model + " takes " + std::to_string(it->second) + " parameters, not " + std::to_string(p.size()));
      Camera c;
      c.width = static_cast<int>(width);
      c.height = static_cast<int>(height);
      const bool one_focal = model == "SIMPLE_PINHOLE" || model == "SIMPLE_RADIAL" || model == "RADIAL";
      c.fx = p[0];
      c.fy = one_focal ? p[0] : p[1];
      const size_t pc = one_focal ? 1 : 2;
      // COLMAP puts the image origin at the top-left pixel's corner; OpenCV at its centre.
      c.cx = p[pc] - 0.5;
      c.cy = p[pc + 1] - 0.5;
      for (size_t j = pc + 2, i = 0; j < p.size(); ++j, ++i) {
        // OPENCV / FULL_OPENCV: k1 k2 p1 p2 [k3 k4 k5 k6], OpenCV's order; (SIMPLE_)RADIAL: k [k2].
        c.distortion[i] = p[j];
      }
      intrinsics[id] = c;
    }
    if (intrinsics.empty()) ThrowInputError(file, 0, "", "no cameras");
  }
  Rig rig;
  const std::string file = f.images.string();
  const std::string text = ReadTextFile(f.images);
  const auto lines = SplitLines(text);
  bool points_line = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int line = static_cast<int>(i) + 1;
    const auto w = SplitWhitespace(lines[i]);
    if (!w.empty() && w[0][0] == '#') continue;
    if (points_line) {  // every image line is followed by its POINTS2D line (maybe empty)
      points_line = false;
      continue;
    }
    if (w.empty()) continue;
    if (w.size() < 10) ThrowInputError(file, line, "", "an image line is IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    double v[7];
    for (int j = 0; j < 7; ++j)
      if (ParseNumber(w[1 + j], &v[j]) != NumberStatus::kOk)
        ThrowInputError(file, line, "QW QX QY QZ TX TY TZ", "not a number: \"" + Excerpt(w[1 + j]) + "\"");
    long long cam_id = 0;
    if (!ParseInteger(w[8], &cam_id) || !intrinsics.count(cam_id))
      ThrowInputError(file, line, "CAMERA_ID", "\"" + Excerpt(w[8]) + "\" is not in " + f.cameras.string());
    Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    if (std::abs(q.norm() - 1) > 1e-4) ThrowInputError(file, line, "QW QX QY QZ", "not a unit quaternion (norm " + FormatDouble(q.norm()) + ")");
    q.normalize();
    Camera c = intrinsics[cam_id];
    std::string name(w[9]);
    for (size_t j = 10; j < w.size(); ++j) name += " " + std::string(w[j]);
    c.name = fs::path(name).stem().string();
    c.cam_from_world = Rigid3d(q.toRotationMatrix(), Eigen::Vector3d(v[4], v[5], v[6]) * metres_per_unit);
    rig.cameras.push_back(c);
    points_line = true;
  }
  if (rig.cameras.empty()) ThrowInputError(file, 0, "", "no images");
  return rig;
}

void WriteColmap(const Rig& rig, const fs::path& dir) {
  fs::create_directories(dir);
  std::ostringstream cams, ims;
  cams.precision(17);
  ims.precision(17);
  cams << "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  ims << "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, "
         "POINT3D_ID)\n";
  for (size_t k = 0; k < rig.cameras.size(); ++k) {
    const Camera& c = rig.cameras[k];
    if (c.skew != 0) throw Error("colmap: " + c.name + ": COLMAP's models have no skew");
    const auto& d = c.distortion;
    const bool rational = d[5] != 0 || d[6] != 0 || d[7] != 0 || d[4] != 0;
    cams << k + 1 << (rational ? " FULL_OPENCV " : " OPENCV ") << c.width << " " << c.height << " " << c.fx << " " << c.fy << " " << c.cx + 0.5 << " "
         << c.cy + 0.5;
    for (int i = 0; i < (rational ? 8 : 4); ++i) cams << " " << d[i];
    cams << "\n";
    const Eigen::Quaterniond q(c.cam_from_world.rotation);
    const Eigen::Vector3d& t = c.cam_from_world.translation;
    ims << k + 1 << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << " " << t.x() << " " << t.y() << " " << t.z() << " " << k + 1
        << " " << c.name << ".png\n\n";
  }
  WriteFileAtomic(dir / "cameras.txt", cams.str());
  WriteFileAtomic(dir / "images.txt", ims.str());
}

// ---------------------------------------------------------------------------------------------
// EasyMocap's intri.yml / extri.yml (OpenCV FileStorage), read by yaml-cpp as the rig reader does.

YAML::Node LoadFileStorage(const fs::path& path) {
  std::string text = ReadTextFile(path);
  if (text.rfind("%YAML:", 0) == 0) text.replace(0, std::min(text.find('\n'), text.size()), "");
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ThrowInputError(path.string(), e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "malformed YAML: " + e.msg);
  }
}

Eigen::MatrixXd OpenCVMatrix(const YAML::Node& root, const std::string& key, int rows, int cols, const fs::path& file, bool required = true) {
  const YAML::Node n = root[key];
  const int line = n && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
  if (!n) {
    if (!required) return {};
    ThrowInputError(file.string(), 0, key, "missing");
  }
  try {
    const int r = n["rows"].as<int>(), c = n["cols"].as<int>();
    const std::vector<double> data = n["data"].as<std::vector<double>>();
    if (static_cast<int>(data.size()) != r * c)
      ThrowInputError(file.string(), line, key,
                      "data holds " + std::to_string(data.size()) + " numbers for " + std::to_string(r) + "x" + std::to_string(c));
    if (rows > 0 && r * c != rows * cols)
      ThrowInputError(file.string(), line, key,
                      std::to_string(r) + "x" + std::to_string(c) + "; " + std::to_string(rows) + "x" + std::to_string(cols) + " expected");
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = data[i * c + j];
    if (!m.allFinite()) ThrowInputError(file.string(), line, key, "not finite");
    return m;
  } catch (const YAML::Exception& e) {
    ThrowInputError(file.string(), line, key, "not an OpenCV matrix (rows, cols, dt, data)");
  }
}

Rig ReadEasyMocap(const std::vector<fs::path>& files, const RigImportOptions& options, double metres_per_unit) {
  const ColmapFiles f = FindPair(files, "intri.yml", "extri.yml", "easymocap");
  const YAML::Node intri = LoadFileStorage(f.cameras), extri = LoadFileStorage(f.images);
  const YAML::Node names = intri["names"];
  if (!names || !names.IsSequence() || names.size() == 0) ThrowInputError(f.cameras.string(), 0, "names", "missing (a sequence of camera names)");
  Rig rig;
  for (const YAML::Node& nn : names) {
    const std::string name = nn.as<std::string>();
    Camera c;
    c.name = name;
    const Eigen::MatrixXd k = OpenCVMatrix(intri, "K_" + name, 3, 3, f.cameras);
    c.fx = k(0, 0);
    c.skew = k(0, 1);
    c.cx = k(0, 2);
    c.fy = k(1, 1);
    c.cy = k(1, 2);
    const Eigen::MatrixXd d = OpenCVMatrix(intri, "dist_" + name, 0, 0, f.cameras);
    if (d.size() != 4 && d.size() != 5 && d.size() != 8)
      ThrowInputError(f.cameras.string(), 0, "dist_" + name, "has " + std::to_string(d.size()) + " coefficients; 4, 5 or 8 are read");
    for (int i = 0; i < d.size(); ++i) c.distortion[i] = d.data()[i];
    const YAML::Node h = intri["H_" + name], w = intri["W_" + name];
    if (h && w) {
      c.height = h.as<int>();
      c.width = w.as<int>();
    } else if (options.image_width > 0 && options.image_height > 0) {
      c.width = options.image_width;
      c.height = options.image_height;
    } else {
      ThrowInputError(f.cameras.string(), 0, "H_" + name, "missing: the image size is not in the file (give it with --image-size WxH)");
    }
    const Eigen::MatrixXd rot = OpenCVMatrix(extri, "Rot_" + name, 3, 3, f.images, false);
    Eigen::Matrix3d r;
    if (rot.size() == 9) {
      r = CheckedRotation(rot, f.images.string(), 0, "Rot_" + name, &rig.notes);
    } else {
      const Eigen::MatrixXd rv = OpenCVMatrix(extri, "R_" + name, 3, 1, f.images);
      r = AngleAxisToRotation<double>(Eigen::Vector3d(rv(0), rv(1), rv(2)));
    }
    const Eigen::MatrixXd t = OpenCVMatrix(extri, "T_" + name, 3, 1, f.images);
    c.cam_from_world = Rigid3d(r, Eigen::Vector3d(t(0), t(1), t(2)) * metres_per_unit);
    rig.cameras.push_back(c);
  }
  return rig;
}

void WriteMatrix(std::ostream& s, const std::string& key, const Eigen::MatrixXd& m) {
  s << key << ": !!opencv-matrix\n   rows: " << m.rows() << "\n   cols: " << m.cols() << "\n   dt: d\n   data: [";
  for (int i = 0; i < m.rows(); ++i)
    for (int j = 0; j < m.cols(); ++j) s << (i || j ? ", " : " ") << m(i, j);
  s << " ]\n";
}

void WriteEasyMocap(const Rig& rig, const fs::path& dir) {
  fs::create_directories(dir);
  std::ostringstream in, ex;
  in.precision(17);
  ex.precision(17);
  in << "%YAML:1.0\n---\nnames:\n";
  ex << "%YAML:1.0\n---\nnames:\n";
  for (const Camera& c : rig.cameras) {
    in << "  - \"" << c.name << "\"\n";
    ex << "  - \"" << c.name << "\"\n";
  }
  for (const Camera& c : rig.cameras) {
    WriteMatrix(in, "K_" + c.name, c.K());
    Eigen::MatrixXd d(1, 5);
    for (int i = 0; i < 5; ++i) d(0, i) = c.distortion[i];
    WriteMatrix(in, "dist_" + c.name, d);
    in << "H_" << c.name << ": " << c.height << "\nW_" << c.name << ": " << c.width << "\n";
    WriteMatrix(ex, "R_" + c.name, RotationToAngleAxis(c.cam_from_world.rotation));
    WriteMatrix(ex, "Rot_" + c.name, c.cam_from_world.rotation);
    WriteMatrix(ex, "T_" + c.name, c.cam_from_world.translation);
  }
  WriteFileAtomic(dir / "intri.yml", in.str());
  WriteFileAtomic(dir / "extri.yml", ex.str());
}

double DefaultMetresPerUnit(RigFormat format) {
  switch (format) {
    case RigFormat::kQualisys:
      return 1e-3;
    case RigFormat::kAnipose:
      return 1e-3;
    default:
      return 1.0;
  }
}

}  // namespace

RigFormat ParseRigFormat(const std::string& name) {
  const std::string n = ToLower(name);
  if (n == "qualisys") return RigFormat::kQualisys;
  if (n == "pose2sim") return RigFormat::kPose2Sim;
  if (n == "anipose") return RigFormat::kAnipose;
  if (n == "colmap") return RigFormat::kColmap;
  if (n == "easymocap") return RigFormat::kEasyMocap;
  throw Error("--from: \"" + Excerpt(name) + "\" is not a format mmt reads (qualisys, pose2sim, anipose, colmap, easymocap)");
}

const char* RigFormatName(RigFormat format) {
  switch (format) {
    case RigFormat::kQualisys:
      return "qualisys";
    case RigFormat::kPose2Sim:
      return "pose2sim";
    case RigFormat::kAnipose:
      return "anipose";
    case RigFormat::kColmap:
      return "colmap";
    case RigFormat::kEasyMocap:
      return "easymocap";
  }
  return "?";
}

Rig ImportRig(RigFormat format, const std::vector<fs::path>& files, const RigImportOptions& options) {
  if (files.empty()) throw Error(std::string(RigFormatName(format)) + ": no file given");
  const double unit = options.metres_per_unit > 0 ? options.metres_per_unit : DefaultMetresPerUnit(format);
  Rig rig;
  switch (format) {
    case RigFormat::kQualisys:
    case RigFormat::kPose2Sim:
    case RigFormat::kAnipose:
      if (files.size() != 1) throw Error(std::string(RigFormatName(format)) + ": one file is read, not " + std::to_string(files.size()));
      rig = format == RigFormat::kQualisys ? ReadQualisys(files[0], unit) : ReadToml(files[0], unit);
      break;
    case RigFormat::kColmap:
      rig = ReadColmap(files, unit);
      break;
    case RigFormat::kEasyMocap:
      rig = ReadEasyMocap(files, options, unit);
      break;
  }
  try {
    rig.Check();
  } catch (const Error& e) {
    throw Error(files[0].string() + ": " + e.what());
  }
  return rig;
}

std::vector<fs::path> ExportRig(const Rig& rig, RigFormat format, const fs::path& out) {
  switch (format) {
    case RigFormat::kQualisys:
      WriteQualisys(rig, out);
      return {out};
    case RigFormat::kPose2Sim:
      WriteToml(rig, out, 1.0, 4, true);
      return {out};
    case RigFormat::kAnipose:
      WriteToml(rig, out, 1e3, 5, false);
      return {out};
    case RigFormat::kColmap:
      WriteColmap(rig, out);
      return {out / "cameras.txt", out / "images.txt"};
    case RigFormat::kEasyMocap:
      WriteEasyMocap(rig, out);
      return {out / "intri.yml", out / "extri.yml"};
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Points of known coordinates, and the checks.

PointObservations ReadPointObservations(const fs::path& path) {
  const std::string file = path.string();
  const YAML::Node root = LoadFileStorage(path);
  auto line = [](const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; };
  if (!root.IsMap()) ThrowInputError(file, 0, "", "not a map of points and cameras");
  const YAML::Node pts = root["points"], cams = root["cameras"];
  if (!pts || !pts.IsMap() || pts.size() == 0) ThrowInputError(file, 0, "points", "missing (a map of NAME: [x, y, z] in metres)");
  // No cameras: points only (mmt calibrate rig's <stem>_targets.yaml); whoever needs pixels says so.
  if (cams && !cams.IsNull() && !cams.IsMap()) ThrowInputError(file, line(cams), "cameras", "must be a map of CAMERA: {NAME: [u, v]}");
  PointObservations obs;
  auto numbers = [&](const YAML::Node& n, size_t count, const std::string& field) {
    std::vector<double> v;
    if (n.IsSequence() && n.size() == count) {
      for (const YAML::Node& e : n) {
        double x = 0;
        if (!e.IsScalar() || ParseNumber(e.Scalar(), &x) != NumberStatus::kOk) ThrowInputError(file, line(e), field, "not a finite number");
        v.push_back(x);
      }
      return v;
    }
    ThrowInputError(file, line(n), field, "must be " + std::to_string(count) + " numbers");
  };
  for (const auto& p : pts) {
    const std::string name = p.first.as<std::string>();
    const std::vector<double> x = numbers(p.second, 3, "points." + name);
    obs.points[name] = Eigen::Vector3d(x[0], x[1], x[2]);
  }
  for (const auto& c : cams&& cams.IsMap() ? cams : YAML::Node(YAML::NodeType::Map)) {
    const std::string cam = c.first.as<std::string>();
    if (!c.second.IsMap()) ThrowInputError(file, line(c.second), "cameras." + cam, "must be a map of NAME: [u, v]");
    for (const auto& p : c.second) {
      const std::string name = p.first.as<std::string>();
      if (!obs.points.count(name)) ThrowInputError(file, line(p.first), "cameras." + cam + "." + name, "is not one of the points");
      const std::vector<double> uv = numbers(p.second, 2, "cameras." + cam + "." + name);
      obs.pixels[cam][name] = Eigen::Vector2d(uv[0], uv[1]);
    }
  }
  return obs;
}

void WritePointObservations(const PointObservations& obs, const fs::path& path) {
  std::ostringstream s;
  s << "# Points of known world coordinates (metres) and their pixels in each camera (OpenCV's pixel convention).\npoints:\n";
  for (const auto& [name, x] : obs.points)
    s << "  " << name << ": [" << FormatDouble(x.x()) << ", " << FormatDouble(x.y()) << ", " << FormatDouble(x.z()) << "]\n";
  s << (obs.pixels.empty() ? "cameras: {}\n" : "cameras:\n");
  for (const auto& [cam, pts] : obs.pixels) {
    s << "  " << cam << ":\n";
    for (const auto& [name, uv] : pts) s << "    " << name << ": [" << FormatDouble(uv.x()) << ", " << FormatDouble(uv.y()) << "]\n";
  }
  WriteFileAtomic(path, s.str());
}

namespace {

double Rms(const Rig& rig, const PointObservations& obs, bool inverted, std::vector<PointResidual>* out, std::map<std::string, double>* per_camera) {
  double sum = 0;
  int n = 0;
  for (const Camera& c0 : rig.cameras) {
    const auto it = obs.pixels.find(c0.name);
    if (it == obs.pixels.end()) continue;
    Camera c = c0;
    if (inverted) c.cam_from_world = c.cam_from_world.Inverse();
    double cs = 0;
    int cn = 0;
    for (const auto& [name, uv] : it->second) {
      Eigen::Vector2d px;
      PointResidual r{c.name, name, uv, Eigen::Vector2d::Zero(), std::numeric_limits<double>::infinity()};
      if (c.Project(obs.points.at(name), &px)) {
        r.projected = px;
        r.error_px = (px - uv).norm();
      }
      // A point behind the camera counts as the image's diagonal.
      const double e = std::isfinite(r.error_px) ? r.error_px : std::hypot(c.width, c.height);
      cs += e * e;
      ++cn;
      if (out) out->push_back(r);
    }
    if (per_camera && cn) (*per_camera)[c.name] = std::sqrt(cs / cn);
    sum += cs;
    n += cn;
  }
  return n ? std::sqrt(sum / n) : 0;
}

}  // namespace

ReprojectionCheck CheckReprojection(const Rig& rig, const PointObservations& obs) {
  ReprojectionCheck check;
  for (const auto& [cam, pts] : obs.pixels) {
    bool found = false;
    for (const Camera& c : rig.cameras) found |= c.name == cam;
    if (!found) check.problems.push_back("camera " + cam + " of the points is not in the rig");
  }
  for (const Camera& c : rig.cameras) {
    const auto it = obs.pixels.find(c.name);
    if (it == obs.pixels.end() || it->second.empty()) check.problems.push_back("camera " + c.name + " sees none of the points");
  }
  check.rms_all_px = Rms(rig, obs, false, &check.residuals, &check.rms_px);
  check.rms_inverted_px = Rms(rig, obs, true, nullptr, nullptr);
  if (check.rms_inverted_px < 0.5 * check.rms_all_px) {
    std::ostringstream m;
    m.precision(3);
    m << "the transforms look inverted: the points reproject to " << check.rms_all_px << " px RMS as read, " << check.rms_inverted_px
      << " px with every transform inverted (a file whose transform maps the other way)";
    check.problems.push_back(m.str());
  }
  for (const PointResidual& r : check.residuals)
    if (!std::isfinite(r.error_px)) check.problems.push_back("camera " + r.camera + ": point " + r.point + " is behind the camera");
  return check;
}

std::vector<std::string> CheckRigGeometry(const Rig& rig) {
  std::vector<std::string> problems;
  if (rig.size() < 2) return problems;
  // Two cameras in one place: a rig that is symmetric about its centre (a ring looking inwards) has
  // every inverted transform's centre at the same point.
  for (int a = 0; a < rig.size(); ++a)
    for (int b = a + 1; b < rig.size(); ++b)
      if ((rig[a].CenterInWorld() - rig[b].CenterInWorld()).norm() < 1e-3)
        problems.push_back("cameras " + rig[a].name + " and " + rig[b].name +
                           " stand in one place: are the transforms inverted (camera-to-world read as world-to-camera)?");
  if (!problems.empty()) return problems;
  // The point nearest every optical axis: sum over cameras of (I - d d^T)(x - c) = 0.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Camera& c : rig.cameras) {
    const Eigen::Vector3d d = c.cam_from_world.rotation.row(2).transpose();
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += p;
    b += p * c.CenterInWorld();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(2) < 1e-6 * svd.singularValues()(0)) return problems;  // parallel axes: nothing to tell
  const Eigen::Vector3d x = svd.solve(b);
  for (const Camera& c : rig.cameras) {
    const double depth = (c.cam_from_world * x).z();
    if (depth <= 0) {
      std::ostringstream m;
      m.precision(3);
      m << "camera " << c.name << " faces away from the point its fellows look at (" << x.x() << ", " << x.y() << ", " << x.z() << "), " << -depth
        << " m behind it: is its transform inverted (camera-to-world read as world-to-camera)?";
      problems.push_back(m.str());
    }
  }
  return problems;
}

}  // namespace mmt::calib
