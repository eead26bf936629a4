#include <yaml-cpp/yaml.h>

#include <opencv2/core.hpp>
#include <regex>

#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::capture {
namespace {

// cv::FileStorage does not report where a node is. For error messages, find the line of key `key`
// in camera item `index` of the "cameras:" sequence by scanning the text (block or flow style as
// FileStorage writes them); 0 when it cannot be told.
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

class RigReader {
 public:
  RigReader(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  Rig Read() {
    cv::FileStorage fs;
    try {
      if (text_.find_first_not_of(" \t\r\n") == std::string_view::npos) Fail(-1, "", 1, "empty rig file");
      // A rig file is text: control characters mean a damaged or binary file, which OpenCV 4.6's
      // parser can loop on for ever (found by fuzz_rig).
      for (size_t i = 0; i < text_.size(); ++i) {
        const unsigned char ch = static_cast<unsigned char>(text_[i]);
        if ((ch < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') || ch == 0x7f) {
          Fail(-1, "", LineOf(text_, i), "control character " + std::to_string(ch) + " (not a text file)");
        }
        // ... and so can bytes that are not UTF-8: a lead byte must be followed by its continuation bytes.
        if (ch >= 0x80) {
          const int more = ch >= 0xf0 && ch < 0xf5 ? 3 : ch >= 0xe0 ? 2 : ch >= 0xc2 && ch < 0xe0 ? 1 : -1;
          bool ok = more > 0 && i + more < text_.size() + 0;
          for (int m = 1; ok && m <= more; ++m) ok = (static_cast<unsigned char>(text_[i + m]) & 0xc0) == 0x80;
          if (!ok || ch >= 0xf5) Fail(-1, "", LineOf(text_, i), "not UTF-8 text (byte " + std::to_string(ch) + ")");
          i += more;
        }
      }
      // ... and so can some indentation mistakes (a less indented scalar line between keys; found
      // by fuzz_rig): the text must first be YAML to yaml-cpp, whose parser ends on any input.
      // OpenCV's "%YAML:1.0" header is not a YAML 1.2 directive, so it is left out of that check.
      {
        std::string plain(text_);
        if (plain.rfind("%YAML:", 0) == 0) plain.replace(0, plain.find('\n') == std::string::npos ? plain.size() : plain.find('\n'), "");
        try {
          (void)YAML::Load(plain);  // one document (LoadAll can loop on a bad directive: found by fuzz_rig)
        } catch (const YAML::Exception& e) {
          Fail(-1, "", e.mark.line >= 0 ? e.mark.line + 1 : 0, "malformed YAML: " + e.msg);
        }
      }
      fs.open(std::string(text_), cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception& e) {
      // OpenCV's parser message carries the line as "(N)"; keep its own wording.
      Fail(-1, "", 0, "malformed YAML: " + std::string(e.err));
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {  // e.g. std::length_error from inside the parser (found by fuzz_rig)
      Fail(-1, "", 0, "malformed YAML (" + std::string(e.what()) + ")");
    }
    if (!fs.isOpened()) Fail(-1, "", 0, "cannot be parsed as OpenCV FileStorage YAML");
    const cv::FileNode cams = fs["cameras"];
    if (cams.empty() || cams.isNone()) Fail(-1, "cameras", 0, "missing");
    if (!cams.isSeq()) Fail(-1, "cameras", 0, "must be a sequence of cameras");
    const cv::FileNode count = fs["num_cameras"];
    Rig rig;
    for (int k = 0; k < static_cast<int>(cams.size()); ++k) rig.cameras.push_back(ReadCamera(cams[k], k));
    if (!count.empty() && !count.isNone()) {
      if (!count.isInt()) Fail(-1, "num_cameras", 0, "must be an integer");
      if (static_cast<int>(count) != rig.size()) {
        Fail(-1, "num_cameras", 0, "says " + std::to_string(static_cast<int>(count)) + " but the file lists " +
                                       std::to_string(rig.size()) + " cameras");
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
  [[noreturn]] void Fail(int cam, const std::string& key, int line, const std::string& msg) const {
    std::string field = cam >= 0 ? "cameras[" + std::to_string(cam) + "]" : "";
    if (!key.empty()) field += (field.empty() ? "" : ".") + key;
    if (line == 0) line = LocateLine(text_, cam, key.empty() ? "" : key);
    ThrowInputError(file_, line, field, msg);
  }

  cv::Mat Matrix(const cv::FileNode& c, int k, const std::string& key, int rows, const std::vector<int>& cols) const {
    const cv::FileNode n = c[key];
    if (n.empty() || n.isNone()) Fail(k, key, 0, "missing");
    cv::Mat m;
    try {
      // A rig's matrices are at most 3 x 3 (or 8 coefficients): refuse a header claiming more
      // before OpenCV allocates it (found by fuzz_rig: rows and cols in the billions).
      if (n.isMap() && !n["rows"].empty() && !n["cols"].empty()) {
        const long long r = static_cast<int>(n["rows"]), cc = static_cast<int>(n["cols"]);
        if (r < 0 || cc < 0 || r * cc > 64) Fail(k, key, 0, "a " + std::to_string(r) + " x " + std::to_string(cc) + " matrix (at most 3 x 3)");
      }
      n >> m;
    } catch (const cv::Exception& e) {
      Fail(k, key, 0, "not an OpenCV matrix: " + std::string(e.err));
    }
    if (m.empty()) Fail(k, key, 0, "not an OpenCV matrix (!!opencv-matrix with rows, cols, dt, data)");
    m.convertTo(m, CV_64F);
    // Vectors (distortion, t) may be written as a row or a column.
    const bool vector = rows == 1 || (cols.size() == 1 && cols[0] == 1);
    bool shape_ok = false;
    for (int cc : cols) {
      const int n = rows * cc;
      shape_ok |= vector ? (static_cast<int>(m.total()) == n && (m.rows == 1 || m.cols == 1))
                         : (m.rows == rows && m.cols == cc);
    }
    if (!shape_ok) {
      std::string want;
      for (int cc : cols) want += (want.empty() ? "" : " or ") + std::to_string(rows) + "x" + std::to_string(cc);
      Fail(k, key, 0, "is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + ", expected " + want);
    }
    for (int i = 0; i < m.rows; ++i) {
      for (int j = 0; j < m.cols; ++j) {
        if (!std::isfinite(m.at<double>(i, j))) Fail(k, key, 0, "has a value that is not finite");
      }
    }
    return m;
  }

  int Int(const cv::FileNode& c, int k, const std::string& key) const {
    const cv::FileNode n = c[key];
    if (n.empty() || n.isNone()) Fail(k, key, 0, "missing");
    if (!n.isInt()) Fail(k, key, 0, "must be an integer");
    const int v = static_cast<int>(n);
    if (v <= 0) Fail(k, key, 0, "must be positive");
    return v;
  }

  Camera ReadCamera(const cv::FileNode& c, int k) const {
    if (!c.isMap()) Fail(k, "", 0, "must be a map of camera fields");
    Camera cam;
    const cv::FileNode name = c["name"];
    if (name.empty() || name.isNone()) {
      char buf[16];
      std::snprintf(buf, sizeof(buf), "cam%02d", k);
      cam.name = buf;
    } else {
      if (!name.isString()) Fail(k, "name", 0, "must be a string");
      cam.name = static_cast<std::string>(name);
    }
    cam.width = Int(c, k, "image_width");
    cam.height = Int(c, k, "image_height");
    const cv::Mat kmat = Matrix(c, k, "K", 3, {3});
    if (kmat.at<double>(1, 0) != 0 || kmat.at<double>(2, 0) != 0 || kmat.at<double>(2, 1) != 0 ||
        kmat.at<double>(2, 2) != 1) {
      Fail(k, "K", 0, "must be [fx s cx; 0 fy cy; 0 0 1]");
    }
    if (kmat.at<double>(0, 1) != 0) Fail(k, "K", 0, "skew is not supported (K(0,1) must be 0)");
    cam.fx = kmat.at<double>(0, 0);
    cam.fy = kmat.at<double>(1, 1);
    cam.cx = kmat.at<double>(0, 2);
    cam.cy = kmat.at<double>(1, 2);
    if (!(cam.fx > 0) || !(cam.fy > 0)) Fail(k, "K", 0, "focal lengths must be positive");
    const cv::FileNode dn = c["distortion"];
    if (!dn.empty() && !dn.isNone()) {
      const cv::Mat d = Matrix(c, k, "distortion", 1, {4, 5, 8});
      for (int i = 0; i < static_cast<int>(d.total()); ++i) cam.distortion[i] = d.at<double>(i);
    }
    const cv::Mat r = Matrix(c, k, "R", 3, {3});
    const cv::Mat t = Matrix(c, k, "t", 3, {1});
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) cam.cam_from_world.rotation(i, j) = r.at<double>(i, j);
      cam.cam_from_world.translation[i] = t.at<double>(i);
    }
    const Eigen::Matrix3d& rr = cam.cam_from_world.rotation;
    if ((rr.transpose() * rr - Eigen::Matrix3d::Identity()).norm() > 1e-6 || rr.determinant() < 0) {
      Fail(k, "R", 0, "not a rotation matrix (orthonormal with determinant +1, to 1e-6)");
    }
    return cam;
  }

  std::string_view text_;
  std::string file_;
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
  } catch (const cv::Exception& e) {
    // FileStorage asserts on documents of the wrong shape (e.g. a root that is not a map; found by
    // fuzz_rig): one line naming the file, as every other bad input.
    ThrowInputError(file_name, 0, "", "not a rig (" + std::string(e.err) + ")");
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
  fs << "cameras" << "[";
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
