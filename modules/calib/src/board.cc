#include "mmt/calib/board.h"

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/text.h"
#include "mmt/core/units.h"

namespace mmt::calib {
namespace {

constexpr uint8_t kDark = 25, kLight = 230;  // printed black and white, as a camera sees paper

// OpenCV's predefined dictionaries by name.
int DictionaryId(const std::string& name) {
  static const std::vector<std::pair<const char*, int>> kNames = {{"DICT_4X4_50", cv::aruco::DICT_4X4_50},
                                                                  {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
                                                                  {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
                                                                  {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
                                                                  {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
                                                                  {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
                                                                  {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
                                                                  {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
                                                                  {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
                                                                  {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
                                                                  {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
                                                                  {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
                                                                  {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
                                                                  {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
                                                                  {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
                                                                  {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
                                                                  {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
                                                                  {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
                                                                  {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
                                                                  {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
                                                                  {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11}};
  for (const auto& [n, id] : kNames)
    if (name == n) return id;
  std::string known;
  for (const auto& [n, id] : kNames) known += (known.empty() ? "" : ", ") + std::string(n);
  throw Error("--board: dictionary '" + Excerpt(name) + "' is not one of OpenCV's (" + known + ")");
}

// OpenCV's board (made once per thread and board: making one costs milliseconds).
cv::Ptr<cv::aruco::CharucoBoard> MakeCharuco(const BoardSpec& b) {
  thread_local std::string cached;
  thread_local cv::Ptr<cv::aruco::CharucoBoard> board;
  const std::string key = b.Text();
  if (!board || key != cached) {
    board = cv::aruco::CharucoBoard::create(b.cols, b.rows, static_cast<float>(b.square_m), static_cast<float>(b.marker_m),
                                            cv::aruco::getPredefinedDictionary(DictionaryId(b.dictionary)));
    cached = key;
  }
  return board;
}

cv::Mat Grey(const Image8& image) {
  if (image.channels != 1 && image.channels != 3) throw Error("board detection: a 1- or 3-channel image is needed");
  const cv::Mat m(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1, const_cast<uint8_t*>(image.data.data()));
  if (image.channels == 1) return m.clone();
  cv::Mat g;
  cv::cvtColor(m, g, cv::COLOR_RGB2GRAY);
  return g;
}

std::string Length(double m) { return FormatDouble(std::round(m * 1e7) / 1e4) + "mm"; }

// The printed ChArUco board (OpenCV's drawing), its pixels per metre, for rendering views of it.
struct CharucoTexture {
  cv::Mat image;
  double px_per_m = 0;
};

const CharucoTexture& TextureOf(const BoardSpec& b) {
  thread_local std::string cached;
  thread_local CharucoTexture texture;
  if (texture.image.empty() || cached != b.Text()) {
    texture.px_per_m = 40.0 / b.square_m * 4;  // 160 px a square
    const cv::Size size(static_cast<int>(std::lround(b.cols * b.square_m * texture.px_per_m)),
                        static_cast<int>(std::lround(b.rows * b.square_m * texture.px_per_m)));
    MakeCharuco(b)->draw(size, texture.image, 0, 1);
    cached = b.Text();
  }
  return texture;
}

}  // namespace

std::vector<Eigen::Vector3d> BoardSpec::Corners() const {
  std::vector<Eigen::Vector3d> out;
  if (kind == Kind::kCheckerboard) {
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) out.emplace_back(c * square_m, r * square_m, 0.0);
    return out;
  }
  for (const cv::Point3f& p : MakeCharuco(*this)->chessboardCorners) out.emplace_back(p.x, p.y, p.z);
  return out;
}

std::string BoardSpec::Text() const {
  const std::string dims = std::to_string(cols) + "x" + std::to_string(rows);
  if (kind == Kind::kCheckerboard) return "checkerboard:" + dims + ":" + Length(square_m);
  return "charuco:" + dims + ":" + Length(square_m) + ":" + Length(marker_m) + ":" + dictionary;
}

BoardSpec ParseBoardSpec(const std::string& text) {
  const auto fields = SplitFields(text, ':');
  auto fail = [&](const std::string& why) -> BoardSpec {
    throw Error("--board " + Excerpt(text) + ": " + why + " (checkerboard:COLSxROWS:SQUARE or charuco:COLSxROWS:SQUARE:MARKER:DICT)");
  };
  if (fields.empty()) return fail("empty");
  BoardSpec b;
  const std::string kind(fields[0]);
  if (kind == "checkerboard" || kind == "chessboard") {
    b.kind = BoardSpec::Kind::kCheckerboard;
    if (fields.size() != 3) return fail("a checkerboard has three fields");
  } else if (kind == "charuco") {
    b.kind = BoardSpec::Kind::kCharuco;
    if (fields.size() != 5) return fail("a ChArUco board has five fields");
  } else {
    return fail("'" + Excerpt(kind) + "' is not a board kind");
  }
  const std::string dims(fields[1]);
  const size_t x = dims.find('x');
  long long c = 0, r = 0;
  if (x == std::string::npos || !ParseInteger(std::string_view(dims).substr(0, x), &c) || !ParseInteger(std::string_view(dims).substr(x + 1), &r)) {
    return fail("'" + Excerpt(dims) + "' is not COLSxROWS");
  }
  const long long lo = b.kind == BoardSpec::Kind::kCheckerboard ? 2 : 3;
  if (c < lo || r < lo || c > 100 || r > 100) return fail("COLSxROWS must be " + std::to_string(lo) + " to 100 each");
  b.cols = static_cast<int>(c);
  b.rows = static_cast<int>(r);
  try {
    b.square_m = ParseLength(std::string(fields[2]));
    if (b.kind == BoardSpec::Kind::kCharuco) b.marker_m = ParseLength(std::string(fields[3]));
  } catch (const Error& e) {
    return fail(e.what());
  }
  if (!(b.square_m > 1e-4 && b.square_m < 1.0)) return fail("the square's side must lie between 0.1 mm and 1 m");
  if (b.kind == BoardSpec::Kind::kCharuco) {
    if (!(b.marker_m > 0 && b.marker_m < b.square_m)) return fail("the marker must be smaller than the square");
    b.dictionary = std::string(fields[4]);
    DictionaryId(b.dictionary);
    const int markers = (b.cols * b.rows) / 2;
    if (markers > static_cast<int>(cv::aruco::getPredefinedDictionary(DictionaryId(b.dictionary))->bytesList.rows)) {
      return fail("the board needs " + std::to_string(markers) + " markers, more than " + b.dictionary + " has");
    }
  }
  return b;
}

BoardDetection DetectBoard(const Image8& image, const BoardSpec& board, int min_charuco_corners) {
  const cv::Mat grey = Grey(image);
  BoardDetection d;
  if (board.kind == BoardSpec::Kind::kCheckerboard) {
    std::vector<cv::Point2f> corners;
    const cv::Size pattern(board.cols, board.rows);
    // OpenCV's sector-based detector first: robust to noise, blur and steep views, and quick when
    // there is no board. It misses some small boards in large images that the classic detector
    // finds (pose2sim-demo's 1088x1920 views); that one comes second, with its quick rejection (it
    // can take seconds to give up on a steep or partial board otherwise).
    if (!cv::findChessboardCornersSB(grey, pattern, corners, cv::CALIB_CB_NORMALIZE_IMAGE) &&
        !cv::findChessboardCorners(grey, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK)) {
      d.reason = "no " + std::to_string(board.cols) + " x " + std::to_string(board.rows) + " checkerboard found (the whole board must be in view)";
      return d;
    }
    // The refinement window: a quarter of the smallest square side seen (along rows and columns: a
    // steep view shortens one), at least 2 px. A corner the refinement moves by more than a quarter
    // of that side has jumped towards a neighbour's edges: it keeps the detector's position.
    double square_px = 1e9;
    for (int r = 0; r < board.rows; ++r)
      for (int c = 0; c < board.cols; ++c) {
        const cv::Point2f& p = corners[r * board.cols + c];
        if (c + 1 < board.cols) square_px = std::min<double>(square_px, cv::norm(corners[r * board.cols + c + 1] - p));
        if (r + 1 < board.rows) square_px = std::min<double>(square_px, cv::norm(corners[(r + 1) * board.cols + c] - p));
      }
    const int half = std::clamp(static_cast<int>(square_px / 4), 2, 15);
    const std::vector<cv::Point2f> detected = corners;
    cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
    for (size_t i = 0; i < corners.size(); ++i)
      if (cv::norm(corners[i] - detected[i]) > 0.25 * square_px) corners[i] = detected[i];
    // OpenCV may list the corners from either end: the board's own colours decide. The square
    // between the first two rows and columns of inner corners is dark (RenderBoardView draws it so,
    // and any printed board reads the same way in every view).
    const cv::Point2f centre = 0.25f * (corners[0] + corners[1] + corners[board.cols] + corners[board.cols + 1]);
    const cv::Point2f far = 0.25f * (corners[corners.size() - 1] + corners[corners.size() - 2] + corners[corners.size() - 1 - board.cols] +
                                     corners[corners.size() - 2 - board.cols]);
    auto at = [&](const cv::Point2f& p) {
      const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, grey.cols - 1),
                y = std::clamp(static_cast<int>(std::lround(p.y)), 0, grey.rows - 1);
      return static_cast<int>(grey.at<uint8_t>(y, x));
    };
    // The square at the far end has the first one's colour when cols + rows is even: such a board
    // looks the same turned half round, and OpenCV's order is kept.
    const bool same_colour = (board.cols + board.rows) % 2 == 0;
    if (!same_colour && at(centre) > at(far)) std::reverse(corners.begin(), corners.end());
    for (size_t i = 0; i < corners.size(); ++i) {
      d.ids.push_back(static_cast<int>(i));
      d.pixels.emplace_back(corners[i].x, corners[i].y);
    }
    return d;
  }
  const cv::Ptr<cv::aruco::CharucoBoard> cb = MakeCharuco(board);
  std::vector<std::vector<cv::Point2f>> markers;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(grey, cb->dictionary, markers, marker_ids);
  if (marker_ids.empty()) {
    d.reason = "no marker of " + board.dictionary + " found";
    return d;
  }
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(markers, marker_ids, grey, cb, corners, ids);
  if (!corners.empty()) {
    // OpenCV 4.6 refines the interpolated corners with a window that leaves them about half a pixel
    // off (measured on exact renderings): refined again here, as the checkerboard's, with a window
    // of a quarter of a square (the markers' own bits stay outside it).
    double square_px = 1e9;
    for (size_t m = 0; m < markers.size(); ++m)
      square_px = std::min<double>(square_px, cv::norm(markers[m][1] - markers[m][0]) * board.square_m / board.marker_m);
    const int half = std::clamp(static_cast<int>(square_px / 4), 2, 15);
    cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  }
  if (static_cast<int>(ids.size()) < min_charuco_corners) {
    d.reason = std::to_string(ids.size()) + " ChArUco corners found, fewer than " + std::to_string(min_charuco_corners);
    return d;
  }
  std::vector<size_t> order(ids.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return ids[a] < ids[b]; });
  for (size_t i : order) {
    d.ids.push_back(ids[i]);
    d.pixels.emplace_back(corners[i].x, corners[i].y);
  }
  return d;
}

BoardViewRenderer::BoardViewRenderer(const capture::Camera& camera, int samples) : camera_(camera), samples_(samples) {
  if (samples < 1 || samples > 16) throw Error("board view: samples must be 1 to 16");
  rays_.resize(static_cast<size_t>(camera.width) * camera.height * samples * samples);
  ParallelFor(camera.height, [&](int py) {
    size_t i = static_cast<size_t>(py) * camera.width * samples * samples;
    for (int px = 0; px < camera.width; ++px)
      for (int sy = 0; sy < samples; ++sy)
        for (int sx = 0; sx < samples; ++sx) {
          const Eigen::Vector2d pixel(px - 0.5 + (sx + 0.5) / samples, py - 0.5 + (sy + 0.5) / samples);
          const Eigen::Vector2d xn = camera.Undistort(camera.DistortedOf(pixel));
          rays_[i++] = Eigen::Vector3d(xn.x(), xn.y(), 1.0);
        }
  });
}

Image8 BoardViewRenderer::Render(const BoardSpec& board, const Rigid3d& world_from_board, uint8_t background) const {
  // The board's plane in the camera frame: points q = R (x, y, 0) + t, with R, t cam_from_board.
  const Rigid3d cam_from_board = camera_.cam_from_world * world_from_board;
  const Eigen::Matrix3d R = cam_from_board.rotation;
  const Eigen::Vector3d t = cam_from_board.translation, n = R.col(2);
  const double s = board.square_m;
  const CharucoTexture* texture = board.kind == BoardSpec::Kind::kCharuco ? &TextureOf(board) : nullptr;
  // Reflectance at a point of the board plane; -1 off the board.
  auto reflectance = [&](double x, double y) -> int {
    if (!texture) {
      // Squares from one square beyond the inner corners, a white margin of one square around them.
      if (x < -2 * s || y < -2 * s || x > (board.cols + 1) * s || y > (board.rows + 1) * s) return -1;
      if (x < -s || y < -s || x > board.cols * s || y > board.rows * s) return kLight;
      const int i = static_cast<int>(std::floor(x / s)) + 1, j = static_cast<int>(std::floor(y / s)) + 1;
      return (i + j) % 2 == 0 ? kDark : kLight;
    }
    // OpenCV draws the ChArUco board with its board frame's y axis down the image.
    const double w = board.cols * s, h = board.rows * s, margin = s;
    if (x < -margin || y < -margin || x > w + margin || y > h + margin) return -1;
    if (x < 0 || y < 0 || x >= w || y >= h) return kLight;
    const int u = std::clamp(static_cast<int>(x * texture->px_per_m), 0, texture->image.cols - 1);
    const int v = std::clamp(static_cast<int>(y * texture->px_per_m), 0, texture->image.rows - 1);
    return texture->image.at<uint8_t>(v, u) > 127 ? kLight : kDark;
  };
  const int ss = samples_ * samples_;
  Image8 out(camera_.width, camera_.height, 1, background);
  ParallelFor(camera_.height, [&](int py) {
    size_t i = static_cast<size_t>(py) * camera_.width * ss;
    for (int px = 0; px < camera_.width; ++px) {
      int sum = 0;
      for (int k = 0; k < ss; ++k, ++i) {
        // The ray d (camera frame, from the centre) meets the plane n . (q - t) = 0 at l = n.t / n.d.
        const Eigen::Vector3d& d = rays_[i];
        const double nd = n.dot(d);
        int value = background;
        if (std::abs(nd) > 1e-12) {
          const double l = n.dot(t) / nd;
          if (l > 0) {
            const Eigen::Vector3d q = R.transpose() * (l * d - t);
            const int r = reflectance(q.x(), q.y());
            if (r >= 0) value = r;
          }
        }
        sum += value;
      }
      out.at(px, py) = static_cast<uint8_t>((sum + ss / 2) / ss);
    }
  });
  return out;
}

Image8 RenderBoardView(const capture::Camera& camera, const BoardSpec& board, const Rigid3d& world_from_board, int samples, uint8_t background) {
  return BoardViewRenderer(camera, samples).Render(board, world_from_board, background);
}

}  // namespace mmt::calib
