#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <regex>

#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"

namespace mmt::capture {
namespace {

// The line of key `key` in camera item `index` of the "cameras:" sequence (or of the item itself),
// by scanning the text (block or flow style as FileStorage writes them), for fields that are
// missing and so have no mark of their own; 0 when it cannot be told.
int LocateLine(std::string_view text, int index, const std::string& key) {
  const auto lines = SplitLines(text);
  if (index < 0) {
    if (key.empty()) return 0;
    const std::regex top("^" + key + "\\s*:");
    for (size_t i = 0; i < lines.size(); ++i) {
      if (std::regex_search(std::string(lines[i]), top)) return static_cast<int>(i) + 1;
    }
    return 0;
  }
  int cameras_line = -1;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (std::regex_search(std::string(lines[i]), std::regex("^\\s*cameras\\s*:"))) {
      cameras_line = static_cast<int>(i);
      break;
    }
  }
  if (cameras_line < 0) return 0;
  int item = -1, item_line = 0;
  const std::regex item_start("^\\s*-");
  const std::regex key_re("(^|[\\s{,-])" + key + "\\s*:");
  for (size_t i = cameras_line + 1; i < lines.size(); ++i) {
    const std::string l(lines[i]);
    if (std::regex_search(l, item_start)) {
      if (item == index) break;  // reached the next item without the key
      ++item;
      item_line = static_cast<int>(i) + 1;
    }
    if (item == index && !key.empty() && std::regex_search(l, key_re)) return static_cast<int>(i) + 1;
  }
  return item == index ? item_line : 0;
}

int LineOf(std::string_view text, size_t pos) {
  int line = 1;
  for (size_t i = 0; i < pos && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

// yaml-cpp's 0-based mark as a 1-based line; 0 when the mark is unknown.
int LineOf(const YAML::Mark& mark) { return mark.line >= 0 ? mark.line + 1 : 0; }

// The rig reader: OpenCV FileStorage's YAML (a "%YAML:1.0" header, !!opencv-matrix maps of rows,
// cols, dt and data), parsed by yaml-cpp alone. OpenCV 4.6's own parser loops for ever on some
// damaged files (four such inputs found by fuzz_rig, tests/fuzz/regressions/rig/); yaml-cpp ends on
// every input and tells where each node is. Files are still written by cv::FileStorage (FormatRig),
// so what OpenCV reads and writes is the format.
class RigReader {
 public:
  RigReader(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  Rig Read() {
    if (text_.find_first_not_of(" \t\r\n") == std::string_view::npos) Fail(-1, "", 1, "empty rig file");
    CheckText();
    YAML::Node root;
    try {
      root = YAML::Load(WithoutOpenCVHeader());  // one document (LoadAll can loop on a bad directive: found by fuzz_rig)
    } catch (const YAML::Exception& e) {
      Fail(-1, "", LineOf(e.mark), "malformed YAML: " + e.msg);
    }
    if (!root.IsMap()) Fail(-1, "", 0, "not a rig (a map of num_cameras and cameras)");
    const YAML::Node cams = root["cameras"];
    if (!cams || cams.IsNull()) Fail(-1, "cameras", 0, "missing");
    if (!cams.IsSequence()) Fail(-1, "cameras", LineOfKey(root, "cameras"), "must be a sequence of cameras");
    Rig rig;
    notes_ = &rig.notes;
    for (int k = 0; k < static_cast<int>(cams.size()); ++k) rig.cameras.push_back(ReadCamera(cams[k], k));
    const YAML::Node count = root["num_cameras"];
    if (count && !count.IsNull()) {
      const int line = LineOfKey(root, "num_cameras");
      int n = 0;
      if (!IntegerOf(count, &n)) Fail(-1, "num_cameras", line, "must be an integer");
      if (n != rig.size()) {
        Fail(-1, "num_cameras", line, "says " + std::to_string(n) + " but the file lists " + std::to_string(rig.size()) + " cameras");
      }
    }
    if (rig.cameras.empty()) Fail(-1, "cameras", 0, "no cameras");
    for (int k = 0; k < rig.size(); ++k) {
      for (int m = 0; m < k; ++m) {
        if (rig.cameras[k].name == rig.cameras[m].name) Fail(k, "name", 0, "'" + rig.cameras[k].name + "' used twice");
      }
    }
    return rig;
  }

 private:
  // A rig file is text: control characters mean a damaged or binary file, and bytes that are not
  // UTF-8 (a lead byte without its continuation bytes) a file in another encoding.
  void CheckText() const {
    for (size_t i = 0; i < text_.size(); ++i) {
      const unsigned char ch = static_cast<unsigned char>(text_[i]);
      if ((ch < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') || ch == 0x7f) {
        Fail(-1, "", LineOf(text_, i), "control character " + std::to_string(ch) + " (not a text file)");
      }
      if (ch >= 0x80) {
        const int more = ch >= 0xf0 && ch < 0xf5 ? 3 : ch >= 0xe0 && ch < 0xf0 ? 2 : ch >= 0xc2 && ch < 0xe0 ? 1 : -1;
        bool ok = more > 0 && i + more < text_.size();
        for (int m = 1; ok && m <= more; ++m) ok = (static_cast<unsigned char>(text_[i + m]) & 0xc0) == 0x80;
        if (!ok) Fail(-1, "", LineOf(text_, i), "not UTF-8 text (byte " + std::to_string(ch) + ")");
        i += more;
      }
    }
  }

  // OpenCV's "%YAML:1.0" is not a YAML 1.2 directive: blank that line (keeping the line count).
  std::string WithoutOpenCVHeader() const {
    std::string plain(text_);
    if (plain.rfind("%YAML:", 0) == 0) plain.replace(0, std::min(plain.find('\n'), plain.size()), "");
    return plain;
  }

  [[noreturn]] void Fail(int cam, const std::string& key, int line, const std::string& msg) const {
    std::string field = cam >= 0 ? "cameras[" + std::to_string(cam) + "]" : "";
    if (!key.empty()) field += (field.empty() ? "" : ".") + key;
    if (line == 0) line = LocateLine(text_, cam, key);
    ThrowInputError(file_, line, field, msg);
  }

  // The line of `key` in `map` (1-based), from yaml-cpp's mark of the key; 0 when absent.
  static int LineOfKey(const YAML::Node& map, const std::string& key) {
    if (!map.IsMap()) return 0;
    for (const auto& kv : map) {
      if (kv.first.IsScalar() && kv.first.Scalar() == key) return LineOf(kv.first.Mark());
    }
    return 0;
  }

  // An integer scalar, as OpenCV reads one: digits with an optional sign, within int's range.
  static bool IntegerOf(const YAML::Node& n, int* value) {
    if (!n.IsScalar()) return false;
    const std::string& s = n.Scalar();
    static const std::regex integer("[-+]?[0-9]{1,10}");
    if (!std::regex_match(s, integer)) return false;
    const long long v = std::stoll(s);
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) return false;
    *value = static_cast<int>(v);
    return true;
  }

  // A real number as OpenCV writes one ("600.", "5.95e+01", ".nan", ".Inf", "-.Inf") or an integer.
  static bool RealOf(const YAML::Node& n, double* value) {
    if (!n.IsScalar()) return false;
    std::string s = n.Scalar();
    std::string lower = s;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower == ".nan") return *value = std::numeric_limits<double>::quiet_NaN(), true;
    if (lower == ".inf" || lower == "+.inf") return *value = std::numeric_limits<double>::infinity(), true;
    if (lower == "-.inf") return *value = -std::numeric_limits<double>::infinity(), true;
    static const std::regex real("[-+]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][-+]?[0-9]+)?");
    if (s.size() > 64 || !std::regex_match(s, real)) return false;
    *value = std::strtod(s.c_str(), nullptr);
    return true;
  }

  // An !!opencv-matrix (rows, cols, dt, data) as a rows x cols matrix of doubles. Its elements are
  // read as OpenCV would store them for its dt (float data rounded to float), then widened.
  Eigen::MatrixXd Matrix(const YAML::Node& c, int k, const std::string& key, int rows, const std::vector<int>& cols) const {
    const YAML::Node n = c[key];
    if (!n || n.IsNull()) Fail(k, key, 0, "missing");
    const int line = LineOfKey(c, key);
    const auto bad = [&](const std::string& why) { Fail(k, key, line, "not an OpenCV matrix: " + why); };
    if (!n.IsMap()) Fail(k, key, line, "not an OpenCV matrix (!!opencv-matrix with rows, cols, dt, data)");
    int r = 0, cc = 0;
    if (!n["rows"] || !IntegerOf(n["rows"], &r) || r < 0) bad("rows must be a non-negative integer");
    if (!n["cols"] || !IntegerOf(n["cols"], &cc) || cc < 0) bad("cols must be a non-negative integer");
    // A rig's matrices are at most 3 x 3 (or 8 coefficients); found by fuzz_rig: rows and cols in the billions.
    if (static_cast<long long>(r) * cc > 64) Fail(k, key, line, "a " + std::to_string(r) + " x " + std::to_string(cc) + " matrix (at most 3 x 3)");
    const YAML::Node dt = n["dt"];
    if (!dt || !dt.IsScalar()) bad("dt missing (one of u c w s i f d)");
    std::string type = dt.Scalar();
    if (type.size() == 2 && type[0] == '1') type = type.substr(1);
    if (type.size() != 1 || std::string("ucwsifd").find(type[0]) == std::string::npos) {
      bad("dt '" + dt.Scalar() + "' is not a one-channel OpenCV type (u c w s i f d)");
    }
    const YAML::Node data = n["data"];
    if (!data || !data.IsSequence()) bad("data must be a sequence of numbers");
    if (static_cast<long long>(data.size()) != static_cast<long long>(r) * cc) {
      bad("data has " + std::to_string(data.size()) + " values, rows x cols is " + std::to_string(r * cc));
    }
    if (r * cc == 0) Fail(k, key, line, "not an OpenCV matrix (!!opencv-matrix with rows, cols, dt, data)");
    Eigen::MatrixXd m(r, cc);
    for (int i = 0; i < r * cc; ++i) {
      double v = 0;
      if (!RealOf(data[i], &v)) bad("data[" + std::to_string(i) + "] is not a number");
      if (type[0] == 'f') v = static_cast<float>(v);
      if (type[0] != 'f' && type[0] != 'd' && std::isfinite(v)) v = std::nearbyint(v);  // OpenCV rounds into integer types
      m(i / cc, i % cc) = v;
    }
    // Vectors (distortion, t) may be written as a row or a column.
    const bool vector = rows == 1 || (cols.size() == 1 && cols[0] == 1);
    bool shape_ok = false;
    for (int want : cols) {
      shape_ok |= vector ? (m.size() == rows * want && (m.rows() == 1 || m.cols() == 1)) : (m.rows() == rows && m.cols() == want);
    }
    if (!shape_ok) {
      std::string want;
      for (int w : cols) want += (want.empty() ? "" : " or ") + std::to_string(rows) + "x" + std::to_string(w);
      Fail(k, key, line, "is " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()) + ", expected " + want);
    }
    if (!m.allFinite()) Fail(k, key, line, "has a value that is not finite");
    if (vector && m.rows() == 1) m.transposeInPlace();  // a column, read in order
    return m;
  }

  int Int(const YAML::Node& c, int k, const std::string& key) const {
    const YAML::Node n = c[key];
    if (!n || n.IsNull()) Fail(k, key, 0, "missing");
    int v = 0;
    if (!IntegerOf(n, &v)) Fail(k, key, LineOfKey(c, key), "must be an integer");
    if (v <= 0) Fail(k, key, LineOfKey(c, key), "must be positive");
    // Image sides: the largest sensors are about 15,000 pixels wide; more is a damaged file, and
    // would be allocated by every stage that reads the images.
    if (v > kMaxImageSide) Fail(k, key, LineOfKey(c, key), std::to_string(v) + " pixels, more than " + std::to_string(kMaxImageSide));
    return v;
  }

  Camera ReadCamera(const YAML::Node& c, int k) const {
    if (!c.IsMap()) Fail(k, "", LineOf(c.Mark()), "must be a map of camera fields");
    Camera cam;
    const YAML::Node name = c["name"];
    if (!name || name.IsNull()) {
      char buf[16];
      std::snprintf(buf, sizeof(buf), "cam%02d", k);
      cam.name = buf;
    } else {
      if (!name.IsScalar()) Fail(k, "name", LineOfKey(c, "name"), "must be a string");
      cam.name = name.Scalar();
    }
    cam.width = Int(c, k, "image_width");
    cam.height = Int(c, k, "image_height");
    const Eigen::MatrixXd kmat = Matrix(c, k, "K", 3, {3});
    const int kline = LineOfKey(c, "K");
    if (kmat(1, 0) != 0 || kmat(2, 0) != 0 || kmat(2, 1) != 0 || kmat(2, 2) != 1) Fail(k, "K", kline, "must be [fx s cx; 0 fy cy; 0 0 1]");
    cam.skew = kmat(0, 1);
    cam.fx = kmat(0, 0);
    cam.fy = kmat(1, 1);
    cam.cx = kmat(0, 2);
    cam.cy = kmat(1, 2);
    if (!(cam.fx > 0) || !(cam.fy > 0)) Fail(k, "K", kline, "focal lengths must be positive");
    const YAML::Node dn = c["distortion"];
    if (dn && !dn.IsNull()) {
      // OpenCV's models as calibrateCamera returns them: k1 k2 (p1 p2 zero), k1 k2 p1 p2,
      // k1 k2 p1 p2 k3, and the rational k1 k2 p1 p2 k3 k4 k5 k6. Thin-prism (12) and tilted (14)
      // models are refused by the shape check.
      const Eigen::MatrixXd d = Matrix(c, k, "distortion", 1, {2, 4, 5, 8});
      for (int i = 0; i < static_cast<int>(d.size()); ++i) cam.distortion[i] = d(i);
    }
    const Eigen::MatrixXd r = Matrix(c, k, "R", 3, {3});
    const Eigen::MatrixXd t = Matrix(c, k, "t", 3, {1});
    cam.cam_from_world.rotation = r;
    cam.cam_from_world.translation = t.col(0);
    // Real calibrations store rotations rounded to a few digits: orthonormal to 1e-5 is a rotation,
    // replaced by the nearest one (the deviation noted); beyond that, or a reflection, it is not.
    const Eigen::Matrix3d& rr = cam.cam_from_world.rotation;
    double deviation = 0;
    const std::optional<Eigen::Matrix3d> accepted = AcceptRotation(rr, &deviation);
    if (!accepted) {
      Fail(k, "R", LineOfKey(c, "R"),
           "not a rotation matrix (orthonormal with determinant +1, to 1e-5: |R^T R - I| is " + FormatDouble(deviation) +
               (rr.determinant() < 0 ? ", a reflection" : "") + ")");
    }
    if (deviation > 1e-12) {
      cam.cam_from_world.rotation = *accepted;
      notes_->push_back(file_ + ": " + cam.name + ": R orthonormalised (|R^T R - I| was " + FormatDouble(deviation) + ")");
    }
    return cam;
  }

  std::string_view text_;
  std::string file_;
  std::vector<std::string>* notes_ = nullptr;  // the rig being read's
};

cv::Mat ToMat(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int i = 0; i < m.rows(); ++i) {
    for (int j = 0; j < m.cols(); ++j) out.at<double>(i, j) = m(i, j);
  }
  return out;
}

}  // namespace

Rig ParseRig(std::string_view yaml_text, const std::string& file_name) {
  try {
    return RigReader(yaml_text, file_name).Read();
  } catch (const YAML::Exception& e) {
    // A node of the wrong kind where the reader did not expect one: one line naming the file, as
    // every other bad input.
    ThrowInputError(file_name, LineOf(e.mark), "", "not a rig (" + e.msg + ")");
  }
}

Rig ReadRig(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path);
  return ParseRig(text, path.string());
}

std::string FormatRig(const Rig& rig) {
  rig.Check();
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs.writeComment("mmt camera rig: R, t = cam_from_world (OpenCV camera frame), world in metres, Z up");
  fs << "num_cameras" << rig.size();
  fs << "cameras"
     << "[";
  for (const Camera& cam : rig.cameras) {
    fs << "{";
    fs << "name" << cam.name << "image_width" << cam.width << "image_height" << cam.height;
    fs << "K" << ToMat(cam.K());
    int nd = 5;
    if (cam.distortion[5] != 0 || cam.distortion[6] != 0 || cam.distortion[7] != 0) nd = 8;
    Eigen::MatrixXd d(1, nd);
    for (int i = 0; i < nd; ++i) d(0, i) = cam.distortion[i];
    fs << "distortion" << ToMat(d);
    fs << "R" << ToMat(cam.cam_from_world.rotation);
    fs << "t" << ToMat(cam.cam_from_world.translation);
    fs << "}";
  }
  fs << "]";
  return fs.releaseAndGetString();
}

void WriteRig(const Rig& rig, const std::filesystem::path& path) { WriteFileAtomic(path, FormatRig(rig)); }

}  // namespace mmt::capture
