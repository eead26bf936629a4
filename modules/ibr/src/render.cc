#include "mmt/ibr/render.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/raster/rasterizer.h"

namespace mmt::ibr {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Bilinear colour of an RGB image at pixel coordinates (centres at integers), edges clamped.
Eigen::Vector3f Sample(const Image8& im, const Eigen::Vector2d& p) {
  const double x = std::clamp(p.x(), 0.0, im.width - 1.0), y = std::clamp(p.y(), 0.0, im.height - 1.0);
  const int x0 = std::max(0, std::min(static_cast<int>(x), im.width - 2)), y0 = std::max(0, std::min(static_cast<int>(y), im.height - 2));
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  Eigen::Vector3f c;
  for (int ch = 0; ch < 3; ++ch) {
    const float top = (1 - fx) * im.at(x0, y0, ch) + fx * im.at(x1, y0, ch);
    const float bottom = (1 - fx) * im.at(x0, y1, ch) + fx * im.at(x1, y1, ch);
    c[ch] = (1 - fy) * top + fy * bottom;
  }
  return c;
}

// Catmull-Rom bicubic colour at pixel coordinates (centres at integers), edges clamped: sharper
// than bilinear where the sources carry detail near their resolution (bench render: +1.1 dB).
Eigen::Vector3f SampleCubic(const Image8& im, const Eigen::Vector2d& p) {
  const int x1 = static_cast<int>(std::floor(p.x())), y1 = static_cast<int>(std::floor(p.y()));
  const double fx = p.x() - x1, fy = p.y() - y1;
  auto w = [](double t, double* k) {
    const double t2 = t * t, t3 = t2 * t;
    k[0] = 0.5 * (-t3 + 2 * t2 - t);
    k[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
    k[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
    k[3] = 0.5 * (t3 - t2);
  };
  double kx[4], ky[4];
  w(fx, kx);
  w(fy, ky);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const int x = std::clamp(x1 - 1 + i, 0, im.width - 1), y = std::clamp(y1 - 1 + j, 0, im.height - 1);
      for (int ch = 0; ch < 3; ++ch) c[ch] += kx[i] * ky[j] * im.at(x, y, ch);
    }
  return c.cast<float>();
}

}  // namespace

// The six weights of the Lanczos kernel with a = 3, L(t) = sinc(t) sinc(t / 3), at taps t = m - f
// (m = -2..3, weight m + 2) for a fraction f in [0, 1), normalised to sum to one. Three trigonometric
// calls: sin(pi (m - f)) = -(-1)^m sin(pi f), and sin(pi (m - f) / 3) is sin(-pi f / 3) rotated by
// pi m / 3, whose sines and cosines are constants.
void LanczosWeights(double f, double* k) {
  constexpr double kPi = 3.14159265358979323846, kH = 0.86602540378443864676;  // sqrt(3) / 2
  constexpr double kCos[6] = {-0.5, 0.5, 1.0, 0.5, -0.5, -1.0};  // cos(pi m / 3), m = -2..3
  constexpr double kSin[6] = {-kH, -kH, 0.0, kH, kH, 0.0};  // sin(pi m / 3)
  if (f < 1e-9) {  // on a pixel centre: that pixel alone
    for (int i = 0; i < 6; ++i) k[i] = i == 2 ? 1.0 : 0.0;
    return;
  }
  const double s = std::sin(kPi * f), x = -kPi * f / 3, sx = std::sin(x), cx = std::cos(x);
  double sum = 0;
  for (int i = 0; i < 6; ++i) {
    const int m = i - 2;
    const double t = m - f;
    const double sin_pt = (m % 2 == 0 ? -s : s);  // sin(pi (m - f))
    const double sin_pt3 = sx * kCos[i] + cx * kSin[i];  // sin(pi (m - f) / 3)
    k[i] = 3 * sin_pt * sin_pt3 / (kPi * kPi * t * t);
    sum += k[i];
  }
  for (int i = 0; i < 6; ++i) k[i] /= sum;
}

namespace {

// LanczosWeights at fractions i / kLanczosSteps, interpolated linearly between them (within 2e-6 of
// the kernel, far below a grey level): three sines per axis per sample were a third of step 3.
constexpr int kLanczosSteps = 256;
const std::array<std::array<double, 6>, kLanczosSteps + 1>& LanczosTable() {
  static const auto table = [] {
    std::array<std::array<double, 6>, kLanczosSteps + 1> t{};
    for (int i = 0; i < kLanczosSteps; ++i) LanczosWeights(static_cast<double>(i) / kLanczosSteps, t[i].data());
    t[kLanczosSteps] = {0, 0, 0, 1, 0, 0};  // f = 1: the next pixel alone
    return t;
  }();
  return table;
}

void TableLanczosWeights(double f, double* k) {
  const auto& t = LanczosTable();
  const double u = std::clamp(f, 0.0, 1.0) * kLanczosSteps;
  const int i = std::min(static_cast<int>(u), kLanczosSteps - 1);
  const double b = u - i, a = 1 - b;
  for (int m = 0; m < 6; ++m) k[m] = a * t[i][m] + b * t[i + 1][m];
}

// Lanczos-3 colour (6 x 6 taps) at pixel coordinates (centres at integers), edges clamped: its
// response stays flatter than Catmull-Rom's up to the sources' Nyquist frequency, where the
// subjects' stripes sit (bench render: +0.33 dB for n = 5; docs/rendering.md).
Eigen::Vector3f SampleLanczos(const Image8& im, const Eigen::Vector2d& p) {
  const int x1 = static_cast<int>(std::floor(p.x())), y1 = static_cast<int>(std::floor(p.y()));
  double kx[6], ky[6];
  TableLanczosWeights(p.x() - x1, kx);
  TableLanczosWeights(p.y() - y1, ky);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int j = 0; j < 6; ++j) {
    const int y = std::clamp(y1 - 2 + j, 0, im.height - 1);
    Eigen::Vector3d row = Eigen::Vector3d::Zero();
    for (int i = 0; i < 6; ++i) {
      const int x = std::clamp(x1 - 2 + i, 0, im.width - 1);
      for (int ch = 0; ch < 3; ++ch) row[ch] += kx[i] * im.at(x, y, ch);
    }
    c += ky[j] * row;
  }
  return c.cast<float>();
}

// The source's colour at `px` by the widest kernel whose taps all show the same surface: Lanczos-3
// (6 x 6), else Catmull-Rom (4 x 4), else bilinear (2 x 2), else the nearest pixel (at silhouette
// edges, so the colour never mixes in what lies behind). `on_surface(x, y)` tells whether pixel
// (x, y) of the source shows the surface point.
template <typename OnSurface>
Eigen::Vector3f SampleOnSurface(const Image8& image, const Eigen::Vector2d& px, OnSurface on_surface) {
  const int x0 = static_cast<int>(std::floor(px.x())), y0 = static_cast<int>(std::floor(px.y()));
  // The taps of the square [from, to]^2 around (x0, y0) on its border: the squares grow by one
  // pixel each side, so each tap is looked up once.
  auto border_on_surface = [&](int from, int to) {
    for (int dy = from; dy <= to; ++dy) {
      const int step = dy == from || dy == to ? 1 : to - from;
      for (int dx = from; dx <= to; dx += step)
        if (!on_surface(x0 + dx, y0 + dy)) return false;
    }
    return true;
  };
  if (border_on_surface(0, 1)) {
    if (border_on_surface(-1, 2)) return border_on_surface(-2, 3) ? SampleLanczos(image, px) : SampleCubic(image, px);
    return Sample(image, px);
  }
  const int x = std::clamp(static_cast<int>(std::lround(px.x())), 0, image.width - 1);
  const int y = std::clamp(static_cast<int>(std::lround(px.y())), 0, image.height - 1);
  return Eigen::Vector3f(image.at(x, y, 0), image.at(x, y, 1), image.at(x, y, 2));
}

// How a source view shows a surface point.
enum class Seen {
  kNo,  // outside the image, hidden, or off the silhouette
  kEdge,  // visible, within a pixel of the surface's edge in the view (its colour may hold the background's)
  kClean,  // visible, the 3 x 3 pixels around the nearest all on the same surface
};

// Step 3 for one source: the colour where `point` projects, when that view's depth map shows the
// point itself there (within `tol` either way: a point in front of the map would be off the
// silhouette, one behind it hidden). kClean when the 3 x 3 pixels around the nearest show the same
// surface (within 3 tol, allowing for its slope): the depth map's sign (MarkInside) says whether
// they all lie on the silhouette, then their depths are checked (bench render on paper_area.yaml:
// 2 x 2 31.69 dB, 3 x 3 32.71, 4 x 4 32.77, 6 x 6 32.13). Otherwise kEdge. Either is sampled by
// SampleOnSurface, an edge point not at all when `clean_only` asks for clean points alone.
Seen VisibleColor(const capture::Camera& cam, const std::vector<float>& depth, const Image8& image, const Eigen::Vector3d& point, double tol,
                  Eigen::Vector3f* color, bool clean_only = false) {
  Eigen::Vector2d px;
  double d;
  if (!cam.Project(point, &px, &d) || !cam.InImage(px)) return Seen::kNo;
  const int w = cam.width, h = cam.height;
  auto on_surface = [&](int x, int y, double t) {
    const float z = std::abs(depth[static_cast<size_t>(std::clamp(y, 0, h - 1)) * w + std::clamp(x, 0, w - 1)]);
    return std::isfinite(z) && std::abs(d - z) <= t;
  };
  const int x0 = static_cast<int>(std::lround(px.x())), y0 = static_cast<int>(std::lround(px.y()));
  if (!on_surface(x0, y0, tol)) return Seen::kNo;
  if (x0 >= 0 && y0 >= 0 && x0 < w && y0 < h && depth[static_cast<size_t>(y0) * w + x0] < 0) {  // MarkInside: the 3 x 3 on the silhouette
    bool same = true;
    for (int y = y0 - 1; y <= y0 + 1 && same; ++y) {
      const float* row = &depth[static_cast<size_t>(y) * w];
      for (int x = x0 - 1; x <= x0 + 1; ++x) same &= std::abs(d - std::abs(row[x])) <= 3 * tol;
    }
    if (same) {
      *color = SampleOnSurface(image, px, [&](int x, int y) { return on_surface(x, y, 3 * tol); });
      return Seen::kClean;
    }
  }
  if (!clean_only) *color = SampleOnSurface(image, px, [&](int x, int y) { return on_surface(x, y, 3 * tol); });
  return Seen::kEdge;
}

// Negates the depth of every pixel whose 3 x 3 pixels around all lie inside the image on the
// silhouette: a point whose nearest pixel it is lies at least a pixel inside the edge, beyond most
// of the sensor's blur of what lies behind. The sign rides in the depth map, so step 3 finds both
// in one memory access. Computed separably, within the silhouette's bounding box only.
void MarkInside(std::vector<float>* depth, int w, int h) {
  const std::vector<float>& z = *depth;
  std::vector<uint8_t> inside(z.size(), 0);
  int x_lo = w, x_hi = -1, y_lo = h, y_hi = -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::isfinite(z[static_cast<size_t>(y) * w + x])) {
        x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
        y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
      }
  // Along rows: the pixel and its two neighbours all finite; then the same down the columns.
  std::vector<uint8_t> rows(z.size(), 0);
  for (int y = y_lo; y <= y_hi; ++y)
    for (int x = std::max(x_lo, 1); x <= std::min(x_hi, w - 2); ++x) {
      bool all = true;
      for (int dx = -1; dx <= 1 && all; ++dx) all = std::isfinite(z[static_cast<size_t>(y) * w + x + dx]);
      rows[static_cast<size_t>(y) * w + x] = all;
    }
  for (int y = std::max(y_lo, 1); y <= std::min(y_hi, h - 2); ++y)
    for (int x = x_lo; x <= x_hi; ++x) {
      bool all = true;
      for (int dy = -1; dy <= 1 && all; ++dy) all = rows[static_cast<size_t>(y + dy) * w + x];
      inside[static_cast<size_t>(y) * w + x] = all;
    }
  for (size_t p = 0; p < inside.size(); ++p)
    if (inside[p]) (*depth)[p] = -(*depth)[p];
}

// Bit s set: the rasteriser's sample s of the pixel (0 the centre, 1-4 the colour samples) lies on
// the mesh.
std::vector<uint8_t> CoverageBits(const raster::Rasterizer& r, int pixels) {
  std::vector<uint8_t> bits(pixels, 0);
  for (int p = 0; p < pixels; ++p)
    for (int s = 0; s < raster::kSamples; ++s) bits[p] |= static_cast<uint8_t>((r.Face(p, s) >= 0) << s);
  return bits;
}

// Whether the frame's silhouette goes through the sensor (AntialiasEdges), so needs CoverageBits:
// supersampling blends the edge's pixels with the background already.
bool DrawsEdgesThroughSensor(const RenderOptions& o) { return o.antialias_edges && !o.supersample; }

// Per pixel of the item buffer: the face its centre sees and the point's barycentrics; with
// `samples` > 1 also those of the rasteriser's anti-aliasing samples 1..4 ([p * 4 + s - 1]).
struct ItemBuffer {
  std::vector<int32_t> face;
  std::vector<Eigen::Vector3f> bary;
  std::vector<int32_t> sub_face;
  std::vector<Eigen::Vector3f> sub_bary;
  std::vector<uint8_t> coverage;  // CoverageBits, when asked for (else empty)
};

ItemBuffer Step1(const capture::Camera& camera, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces,
                 bool supersample, bool coverage) {
  // One rasteriser a thread, cleared where it was drawn: a fresh one memsets 12 MB a 640 x 480 frame.
  thread_local raster::Rasterizer r;
  if (r.width() != camera.width || r.height() != camera.height) {
    r.Reset(camera.width, camera.height);
  } else {
    r.Clear();
  }
  r.Draw(camera, vertices, faces, /*cull_back_faces=*/true);
  ItemBuffer ib;
  const int n = camera.width * camera.height;
  ib.face.resize(n);
  ib.bary.resize(n);
  if (coverage) ib.coverage = CoverageBits(r, n);
  if (supersample) {
    ib.sub_face.assign(static_cast<size_t>(n) * raster::kColorSamples, -1);
    ib.sub_bary.resize(static_cast<size_t>(n) * raster::kColorSamples);
  }
  const auto& off = raster::SampleOffsets();
  for (int p = 0; p < n; ++p) {
    const int x = p % camera.width, y = p / camera.width;
    ib.face[p] = r.Face(p, 0);
    if (ib.face[p] >= 0) ib.bary[p] = r.Barycentric(ib.face[p], x, y);
    if (!supersample || ib.face[p] < 0) continue;
    for (int s = 1; s <= raster::kColorSamples; ++s) {
      const int f = r.Face(p, s);
      const size_t i = static_cast<size_t>(p) * raster::kColorSamples + s - 1;
      ib.sub_face[i] = f;
      if (f >= 0) ib.sub_bary[i] = r.Barycentric(f, x + off[s].x(), y + off[s].y());
    }
  }
  return ib;
}

// Source camera centres and the virtual camera's, moved into the reference frame with each part's
// motion: a point x of part Z in frame j is x_1 = A_1(Z) A_j(Z)^-1 x there (eq. 4's T_j; for the
// target pose, T). The cameras move with the point: T_j(C^k) and T(C^virtual).
struct ReferenceCameras {
  std::array<std::vector<Eigen::Vector3d>, body::kNumParts> source;  // [Z][j * K + k]
  std::array<Eigen::Vector3d, body::kNumParts> virtual_camera;
  // The same source centres in float, x, y, z apart ([Z][3 * padded + ...]), padded to a multiple
  // of four with copies of the last, for AngleKeys.
  std::array<std::vector<float>, body::kNumParts> soa;
  int padded = 0;
};

// Key of a source that sees the back of the point's face (AngleKeys): after every other.
constexpr float kBehind = 2.0f;

// The order of the sources by their angle at P_1 from the virtual camera's direction `dv` (unit):
// keys[s] = -cos theta in float, ascending = most frontal first; kBehind for a source on the back
// side of the face (normal `nf` in the reference frame), which cannot see it (the depth maps cull
// back faces). Float, four sources at a time, because every body pixel ranks every source; the same
// arithmetic in the same order on every path, so the fast and the reference renderers rank alike.
// (The weights take cos theta again in double for the sources chosen.)
void AngleKeys(const ReferenceCameras& rc, int z, const Eigen::Vector3d& p1, const Eigen::Vector3d& dv, const Eigen::Vector3f& nf, float* keys) {
  const int P = rc.padded;
  const float* sx = rc.soa[z].data();
  const float* sy = sx + P;
  const float* sz = sy + P;
  const float px = static_cast<float>(p1.x()), py = static_cast<float>(p1.y()), pz = static_cast<float>(p1.z());
  const float vx = static_cast<float>(dv.x()), vy = static_cast<float>(dv.y()), vz = static_cast<float>(dv.z());
#if defined(__SSE2__)
  const __m128 Px = _mm_set1_ps(px), Py = _mm_set1_ps(py), Pz = _mm_set1_ps(pz);
  const __m128 Vx = _mm_set1_ps(vx), Vy = _mm_set1_ps(vy), Vz = _mm_set1_ps(vz), zero = _mm_setzero_ps();
  const __m128 Nx = _mm_set1_ps(nf.x()), Ny = _mm_set1_ps(nf.y()), Nz = _mm_set1_ps(nf.z()), behind = _mm_set1_ps(kBehind);
  for (int s = 0; s < P; s += 4) {
    const __m128 dx = _mm_sub_ps(_mm_loadu_ps(sx + s), Px), dy = _mm_sub_ps(_mm_loadu_ps(sy + s), Py), dz = _mm_sub_ps(_mm_loadu_ps(sz + s), Pz);
    const __m128 dot = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, Vx), _mm_mul_ps(dy, Vy)), _mm_mul_ps(dz, Vz));
    const __m128 n2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    const __m128 facing = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, Nx), _mm_mul_ps(dy, Ny)), _mm_mul_ps(dz, Nz));
    const __m128 key = _mm_sub_ps(zero, _mm_div_ps(dot, _mm_sqrt_ps(n2)));
    const __m128 front = _mm_cmpgt_ps(facing, zero);
    _mm_storeu_ps(keys + s, _mm_or_ps(_mm_and_ps(front, key), _mm_andnot_ps(front, behind)));
  }
#else
  for (int s = 0; s < P; ++s) {
    const float dx = sx[s] - px, dy = sy[s] - py, dz = sz[s] - pz;
    const float dot = (dx * vx + dy * vy) + dz * vz;
    const float n2 = (dx * dx + dy * dy) + dz * dz;
    const float facing = (dx * nf.x() + dy * nf.y()) + dz * nf.z();
    keys[s] = facing > 0.0f ? 0.0f - dot / std::sqrt(n2) : kBehind;
  }
#endif
}

// cos theta of source s at P_1 in double, for its weight.
double SourceCos(const ReferenceCameras& rc, int z, int s, const Eigen::Vector3d& p1, const Eigen::Vector3d& dv) {
  const Eigen::Vector3d ds = rc.source[z][s] - p1;
  return ds.dot(dv) / ds.norm();
}

ReferenceCameras MoveCameras(const SourceSet& s, const PartTransforms& target, const Eigen::Vector3d& virtual_centre) {
  ReferenceCameras rc;
  const int J = s.num_frames(), K = s.num_cameras();
  for (int z = 0; z < body::kNumParts; ++z) {
    const Rigid3d& ref = s.frames[0][z];
    rc.virtual_camera[z] = ref * (target[z].Inverse() * virtual_centre);
    rc.source[z].resize(static_cast<size_t>(J) * K);
    for (int j = 0; j < J; ++j) {
      const Rigid3d to_ref = ref * s.frames[j][z].Inverse();
      for (int k = 0; k < K; ++k) rc.source[z][j * K + k] = to_ref * s.rig.cameras[k].CenterInWorld();
    }
  }
  const int S = J * K;
  rc.padded = (S + 3) / 4 * 4;
  for (int z = 0; z < body::kNumParts; ++z) {
    rc.soa[z].resize(3 * static_cast<size_t>(rc.padded));
    for (int q = 0; q < rc.padded; ++q)
      for (int c = 0; c < 3; ++c) rc.soa[z][c * rc.padded + q] = static_cast<float>(rc.source[z][std::min(q, S - 1)][c]);
  }
  return rc;
}

// Step 4's weights for the chosen sources: the paper's are the weights themselves; ULR's come from
// the angles of the n + 1 best (Buehler et al. 2001: w = (1 - theta / theta_thresh) / theta).
void BlendWeights(Weighting weighting, const std::vector<double>& cos_theta, double threshold_cos, std::vector<double>* w) {
  w->resize(cos_theta.size());
  if (weighting == Weighting::kPaper) {
    for (size_t i = 0; i < cos_theta.size(); ++i) (*w)[i] = PaperWeight(cos_theta[i]);
    return;
  }
  const double thresh = std::acos(std::clamp(threshold_cos, -1.0, 1.0));
  double sum = 0;
  for (size_t i = 0; i < cos_theta.size(); ++i) {
    const double theta = std::acos(std::clamp(cos_theta[i], -1.0, 1.0));
    const double penalty = std::max(theta, 1e-6);
    (*w)[i] = thresh > 0 ? std::max(0.0, 1.0 - theta / thresh) / penalty : 1.0;
    sum += (*w)[i];
  }
  if (!(sum > 0)) std::fill(w->begin(), w->end(), 1.0);  // every angle equal: a plain average
}

void FillHoles(RenderedFrame* f) {
  const int w = f->color.width, h = f->color.height;
  std::vector<uint8_t> known(static_cast<size_t>(w) * h, 0);
  for (int p = 0; p < w * h; ++p) known[p] = f->body.data[p] && !f->hole.data[p];
  std::vector<int> pending;
  for (int p = 0; p < w * h; ++p)
    if (f->hole.data[p]) pending.push_back(p);
  // Rings inwards: each pass fills the holes that touch a known pixel of their own part with the
  // mean of those neighbours.
  while (!pending.empty()) {
    std::vector<std::pair<int, Eigen::Vector3f>> filled;
    std::vector<int> still;
    for (int p : pending) {
      const int x = p % w, y = p / w;
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int qx = x + dx, qy = y + dy;
          if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
          const int q = qy * w + qx;
          if (!known[q] || f->part.data[q] != f->part.data[p]) continue;
          for (int c = 0; c < 3; ++c) sum[c] += f->color.data[3 * q + c];
          ++n;
        }
      if (n > 0) {
        filled.emplace_back(p, sum / static_cast<float>(n));
      } else {
        still.push_back(p);
      }
    }
    if (filled.empty()) {
      // The rest touch no known pixel of their part: the part's mean colour on the frame, else grey.
      std::array<Eigen::Vector3d, body::kNumParts + 1> sum;
      std::array<int, body::kNumParts + 1> count{};
      sum.fill(Eigen::Vector3d::Zero());
      for (int q = 0; q < w * h; ++q) {
        if (!known[q]) continue;
        for (int c = 0; c < 3; ++c) sum[f->part.data[q]][c] += f->color.data[3 * q + c];
        ++count[f->part.data[q]];
      }
      for (int q : pending) {
        const int part = f->part.data[q];
        for (int c = 0; c < 3; ++c) {
          f->color.data[3 * q + c] = count[part] ? static_cast<uint8_t>(std::lround(sum[part][c] / count[part])) : 128;
        }
      }
      break;
    }
    for (const auto& [p, c] : filled) {
      for (int ch = 0; ch < 3; ++ch) f->color.data[3 * p + ch] = static_cast<uint8_t>(std::lround(std::clamp(c[ch], 0.0f, 255.0f)));
      known[p] = 1;
    }
    pending.swap(still);
  }
}

// The background's colour at pixel p (no shadow).
Eigen::Vector3f BackgroundColor(const RenderOptions& o, int p) {
  if (o.background_image && o.background_image->channels == 3 && static_cast<size_t>(3 * p + 2) < o.background_image->data.size()) {
    const auto& d = o.background_image->data;
    return Eigen::Vector3f(d[3 * p], d[3 * p + 1], d[3 * p + 2]);
  }
  return (255.0 * o.background).cast<float>();
}

// The silhouette through the target camera's sensor (synth::Sensor's area model): a pixel within
// reach of the silhouette is alpha F + (1 - alpha) B, alpha the body's coverage under the pixel's
// box convolved with the Gaussian point spread, taken on the five rasteriser samples of the pixels
// around it; F the pixel's body colour (off the body: its body neighbours' mean), B its
// background. Pixels wholly on or off the body are left as they are.
void AntialiasEdges(int w, int h, const std::vector<uint8_t>& bits, const std::vector<uint8_t>& background, double sigma, RenderedFrame* f) {
  const int R = 1 + static_cast<int>(std::ceil(2 * sigma));
  const auto& off = raster::SampleOffsets();
  const int side = 2 * R + 1;
  std::vector<float> weight(static_cast<size_t>(side) * side * raster::kSamples);
  double total = 0;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx)
      for (int s = 0; s < raster::kSamples; ++s) {
        const double v = raster::PixelResponse(dx + off[s].x(), sigma) * raster::PixelResponse(dy + off[s].y(), sigma);
        weight[((dy + R) * side + dx + R) * raster::kSamples + s] = static_cast<float>(v);
        total += v;
      }
  for (float& v : weight) v = static_cast<float>(v / total);
  constexpr uint8_t kAll = (1 << raster::kSamples) - 1;
  // Pixels within R of a sample boundary: a pixel partly covered, or beside one in another state.
  std::vector<uint8_t> edge(static_cast<size_t>(w) * h, 0), band(edge.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int p = y * w + x;
      const uint8_t b = bits[p];
      edge[p] = (b != 0 && b != kAll) || (x + 1 < w && bits[p + 1] != b) || (y + 1 < h && bits[p + w] != b);
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!edge[y * w + x]) continue;
      for (int yy = std::max(0, y - R); yy <= std::min(h - 1, y + R + 1); ++yy)
        for (int xx = std::max(0, x - R); xx <= std::min(w - 1, x + R + 1); ++xx) band[yy * w + xx] = 1;
    }
  const std::vector<uint8_t> color = f->color.data;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int p = y * w + x;
      if (!band[p]) continue;
      double alpha = 0;
      for (int dy = -R; dy <= R; ++dy) {
        const int yy = std::clamp(y + dy, 0, h - 1);
        for (int dx = -R; dx <= R; ++dx) {
          const uint8_t b = bits[yy * w + std::clamp(x + dx, 0, w - 1)];
          if (!b) continue;
          const float* wt = &weight[((dy + R) * side + dx + R) * raster::kSamples];
          for (int s = 0; s < raster::kSamples; ++s)
            if (b & (1 << s)) alpha += wt[s];
        }
      }
      alpha = std::clamp(alpha, 0.0, 1.0);
      Eigen::Vector3d fg = Eigen::Vector3d::Zero();
      if (f->body.data[p]) {
        fg = Eigen::Vector3d(color[3 * p], color[3 * p + 1], color[3 * p + 2]);
      } else {
        int count = 0;
        for (int r = 1; r <= R && count == 0; ++r)
          for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy)
            for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
              const int q = yy * w + xx;
              if (!f->body.data[q]) continue;
              fg += Eigen::Vector3d(color[3 * q], color[3 * q + 1], color[3 * q + 2]);
              ++count;
            }
        if (count == 0) continue;
        fg /= count;
      }
      for (int c = 0; c < 3; ++c) {
        const double v = alpha * fg[c] + (1 - alpha) * background[3 * p + c];
        f->color.data[3 * p + c] = static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
      }
    }
}

// The background (with the planar shadow, when asked) where the body is not, then the silhouette's
// edges through the sensor when `coverage` (CoverageBits) is given (not empty).
void Background(const capture::Camera& camera, const std::vector<Eigen::Vector3i>& faces, const std::vector<Eigen::Vector3f>& target_vertices,
                const RenderOptions& o, const std::vector<uint8_t>& coverage, RenderedFrame* f, double* ms_shadow) {
  const int w = camera.width, h = camera.height;
  Timer t;
  std::vector<uint8_t> shadow(static_cast<size_t>(w) * h, 0);
  if (o.shadows && o.light_direction.z() < 0) {
    // Planar shadow (Blinn 1988): every vertex pushed along the light onto the floor, drawn from the
    // virtual camera with both sides.
    const Eigen::Vector3d L = o.light_direction.normalized();
    std::vector<Eigen::Vector3f> flat(target_vertices.size());
    for (size_t v = 0; v < flat.size(); ++v) {
      const Eigen::Vector3d p = target_vertices[v].cast<double>();
      flat[v] = (p - (p.z() / L.z()) * L + Eigen::Vector3d(0, 0, 1e-3)).cast<float>();
    }
    raster::Rasterizer r;
    r.Reset(w, h);
    r.Draw(camera, flat, faces, /*cull_back_faces=*/false);
    for (int p = 0; p < w * h; ++p) shadow[p] = r.Face(p, 0) >= 0;
  }
  *ms_shadow = t.ElapsedMs();
  const bool image = o.background_image && o.background_image->width == w && o.background_image->height == h && o.background_image->channels == 3;
  std::vector<uint8_t> background(static_cast<size_t>(w) * h * 3);
  for (int p = 0; p < w * h; ++p) {
    for (int c = 0; c < 3; ++c) {
      const double b = image ? o.background_image->data[3 * p + c] : 255.0 * o.background[c];
      background[3 * p + c] = static_cast<uint8_t>(std::lround(std::clamp(b * (shadow[p] ? o.shadow_darkening : 1.0), 0.0, 255.0)));
    }
    if (!f->body.data[p]) std::copy_n(&background[3 * p], 3, &f->color.data[3 * p]);
  }
  if (!coverage.empty()) AntialiasEdges(w, h, coverage, background, o.psf_sigma_px, f);
}

RenderedFrame EmptyFrame(const capture::Camera& camera) {
  RenderedFrame f;
  const int w = camera.width, h = camera.height;
  f.color = Image8(w, h, 3);
  f.body = Image8(w, h, 1);
  f.hole = Image8(w, h, 1);
  f.part = Image8(w, h, 1);
  f.provenance.assign(static_cast<size_t>(w) * h, -1);
  return f;
}

// One pixel's result of steps 2-4.
struct PixelResult {
  Eigen::Vector3f color = Eigen::Vector3f::Zero();
  int provenance = -1;
  bool hole = true;
};

void Store(const PixelResult& r, int p, int part, RenderedFrame* f) {
  f->body.data[p] = 255;
  f->part.data[p] = static_cast<uint8_t>(part + 1);
  f->provenance[p] = r.provenance;
  f->hole.data[p] = r.hole ? 255 : 0;
  for (int c = 0; c < 3; ++c) f->color.data[3 * p + c] = static_cast<uint8_t>(std::lround(std::clamp(r.color[c], 0.0f, 255.0f)));
}

// Step 4's blend of the chosen sources (best first, at most `want`: ULR's last one only sets its
// threshold): the weighted average colour, the best source as provenance; a hole when none.
PixelResult Average(Weighting weighting, int want, std::vector<double>* cosv, std::vector<Eigen::Vector3f>* colors, std::vector<int>* used,
                    std::vector<double>* wv) {
  PixelResult r;
  if (used->empty()) return r;
  double threshold_cos = -1.0;
  if (weighting == Weighting::kUlr && static_cast<int>(used->size()) == want) {
    threshold_cos = cosv->back();
    cosv->pop_back();
    colors->pop_back();
    used->pop_back();
  }
  BlendWeights(weighting, *cosv, threshold_cos, wv);
  double sum = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < wv->size(); ++i) {
    c += (*wv)[i] * (*colors)[i].cast<double>();
    sum += (*wv)[i];
  }
  r.color = (c / sum).cast<float>();
  r.provenance = used->front();
  r.hole = false;
  return r;
}

// The frame's counts, then hole filling (when asked), the shadow and the background.
void Finish(const capture::Camera& camera, const std::vector<Eigen::Vector3i>& faces, const std::vector<Eigen::Vector3f>& target_vertices,
            const RenderOptions& o, bool fill, const std::vector<uint8_t>& coverage, RenderedFrame* f, StepTimes* tm) {
  for (size_t p = 0; p < f->body.data.size(); ++p) {
    f->body_pixels += f->body.data[p] != 0;
    f->hole_pixels += f->hole.data[p] != 0;
  }
  Timer t;
  if (fill) FillHoles(f);
  tm->ms_holes = t.ElapsedMs();
  Background(camera, faces, target_vertices, o, coverage, f, &tm->ms_shadow);
}

}  // namespace

double PaperWeight(double cos_theta) { return 1.0 / std::max(1.0 - cos_theta, 1e-9); }

Renderer::Depth Renderer::DepthMap(const capture::Camera& camera, const std::vector<Eigen::Vector3f>& vertices,
                                   const std::vector<Eigen::Vector3i>& faces) {
  raster::Rasterizer r;
  r.Reset(camera.width, camera.height);
  r.Draw(camera, vertices, faces, /*cull_back_faces=*/true);
  Depth d;
  d.width = camera.width;
  d.height = camera.height;
  d.z.resize(static_cast<size_t>(d.width) * d.height);
  for (int p = 0; p < d.width * d.height; ++p) d.z[p] = r.Depth(p, 0);
  MarkInside(&d.z, d.width, d.height);
  return d;
}

void RenderOptions::Check() const {
  auto range = [](const char* what, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      throw Error(std::string("render: ") + what + " is " + FormatDouble(v) + ", outside [" + FormatDouble(lo) + ", " + FormatDouble(hi) + "]");
  };
  range("n (source pixels averaged per target pixel, --n)", n, 1, 256);
  range("depth_tolerance_m", depth_tolerance_m, 1e-6, 1);
  range("shadow_darkening", shadow_darkening, 0, 1);
  range("threads", threads, 0, 256);
  range("psf_sigma_px", psf_sigma_px, 0, 4);
  for (int c = 0; c < 3; ++c) {
    range("background", background[c], 0, 1);
    range("light_direction", light_direction[c], -1e6, 1e6);
  }
}

Renderer::Renderer(const raster::SkinnedMesh& mesh, const SourceSet& sources, const RenderOptions& options)
    : mesh_(mesh), sources_(sources), options_(options) {
  if (mesh.rest.faces.empty()) throw Error("render: the mesh has no faces");
  if (mesh.face_part.size() != mesh.rest.faces.size()) throw Error("render: the mesh needs a part per face (mesh.ply face property 'part')");
  if (mesh.skin.size() != mesh.rest.vertices.size()) throw Error("render: the mesh needs skinning weights per vertex");
  if (sources.num_frames() == 0 || sources.num_cameras() == 0) throw Error("render: no source images");
  if (static_cast<int>(sources.images.size()) != sources.num_frames()) throw Error("render: source images and source frames differ in number");
  for (const auto& frame : sources.images) {
    if (static_cast<int>(frame.size()) != sources.num_cameras()) throw Error("render: a source frame lacks images of some cameras");
    for (int k = 0; k < sources.num_cameras(); ++k) {
      if (frame[k].width != sources.rig.cameras[k].width || frame[k].height != sources.rig.cameras[k].height || frame[k].channels != 3) {
        throw Error("render: source image of camera " + sources.rig.cameras[k].name + " is not the camera's size in RGB");
      }
    }
  }
  options.Check();
  Timer t;
  const int J = sources.num_frames(), K = sources.num_cameras();
  source_vertices_.resize(J);
  depth_.assign(J, std::vector<Depth>(K));
  ParallelFor(
      J, [&](int j) { source_vertices_[j] = mesh.Posed(sources.frames[j]); }, options.threads);
  ParallelFor(
      J * K,
      [&](int jk) {
        const int j = jk / K, k = jk % K;
        depth_[j][k] = DepthMap(sources.rig.cameras[k], source_vertices_[j], mesh.rest.faces);
      },
      options.threads);
  // The texture baseline's camera per face: the most frontal reference view that sees its centroid.
  const std::vector<Eigen::Vector3f>& v0 = source_vertices_[0];
  face_normal_.resize(mesh.rest.faces.size());
  for (size_t f = 0; f < mesh.rest.faces.size(); ++f) {
    const Eigen::Vector3i& t = mesh.rest.faces[f];
    face_normal_[f] = (v0[t[1]] - v0[t[0]]).cross(v0[t[2]] - v0[t[0]]);
  }
  texture_camera_.assign(mesh.rest.faces.size(), -1);
  for (size_t f = 0; f < mesh.rest.faces.size(); ++f) {
    const Eigen::Vector3i& t = mesh.rest.faces[f];
    const Eigen::Vector3d a = v0[t[0]].cast<double>(), b = v0[t[1]].cast<double>(), c = v0[t[2]].cast<double>();
    const Eigen::Vector3d centroid = (a + b + c) / 3, normal = (b - a).cross(c - a).normalized();
    double best = 0;
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d to_cam = (sources.rig.cameras[k].CenterInWorld() - centroid).normalized();
      const double facing = normal.dot(to_cam);
      Eigen::Vector3f unused;
      if (facing > best &&
          VisibleColor(sources.rig.cameras[k], depth_[0][k].z, sources.images[0][k], centroid, options.depth_tolerance_m, &unused) != Seen::kNo) {
        best = facing;
        texture_camera_[f] = k;
      }
    }
  }
  ms_setup_ = t.ElapsedMs();
}

bool Renderer::ReferenceColor(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double tol, Eigen::Vector3f* color) const {
  double best = 0;
  bool found = false;
  for (int k = 0; k < sources_.num_cameras(); ++k) {
    const double facing = normal.dot((sources_.rig.cameras[k].CenterInWorld() - point).normalized());
    Eigen::Vector3f c;
    if (facing > best && VisibleColor(sources_.rig.cameras[k], depth_[0][k].z, sources_.images[0][k], point, tol, &c) != Seen::kNo) {
      best = facing;
      *color = c;
      found = true;
    }
  }
  return found;
}

RenderedFrame Renderer::RenderTextured(const capture::Camera& camera, const PartTransforms& target) const {
  const int w = camera.width, h = camera.height;
  RenderedFrame f = EmptyFrame(camera);
  const std::vector<Eigen::Vector3f> tv = mesh_.Posed(target);
  const ItemBuffer ib = Step1(camera, tv, mesh_.rest.faces, /*supersample=*/false, DrawsEdgesThroughSensor(options_));
  const std::vector<Eigen::Vector3f>& v0 = source_vertices_[0];
  for (int p = 0; p < w * h; ++p) {
    const int face = ib.face[p];
    if (face < 0) continue;
    const Eigen::Vector3i& tri = mesh_.rest.faces[face];
    const Eigen::Vector3f& a = ib.bary[p];
    const Eigen::Vector3d p1 = (a[0] * v0[tri[0]] + a[1] * v0[tri[1]] + a[2] * v0[tri[2]]).cast<double>();
    PixelResult r;
    r.color = Eigen::Vector3f::Constant(255);
    const int k = texture_camera_[face];
    Eigen::Vector2d px;
    if (k >= 0 && sources_.rig.cameras[k].Project(p1, &px) && sources_.rig.cameras[k].InImage(px)) {
      r.color = SampleLanczos(sources_.images[0][k], px);  // the renderer's sampling, for a fair comparison
      r.provenance = k;
      r.hole = false;
    }
    Store(r, p, mesh_.face_part[face], &f);
  }
  StepTimes unused;
  Finish(camera, mesh_.rest.faces, tv, options_, /*fill=*/false, ib.coverage, &f, &unused);
  return f;
}

RenderedFrame RenderFlat(const capture::Camera& camera, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces,
                         const std::vector<Eigen::Matrix<uint8_t, 3, 1>>& face_colors, const RenderOptions& options) {
  if (face_colors.size() != faces.size()) throw Error("render: one colour per face is needed");
  const int w = camera.width, h = camera.height;
  RenderedFrame f = EmptyFrame(camera);
  raster::Rasterizer r;
  r.Reset(w, h);
  r.Draw(camera, vertices, faces, /*cull_back_faces=*/true);
  for (int p = 0; p < w * h; ++p) {
    const int face = r.Face(p, 0);
    if (face < 0) continue;
    f.body.data[p] = 255;
    f.part.data[p] = 1;
    for (int c = 0; c < 3; ++c) f.color.data[3 * p + c] = face_colors[face][c];
    ++f.body_pixels;
  }
  double ms_shadow = 0;
  const std::vector<uint8_t> coverage = DrawsEdgesThroughSensor(options) ? CoverageBits(r, w * h) : std::vector<uint8_t>{};
  Background(camera, faces, vertices, options, coverage, &f, &ms_shadow);
  return f;
}

RenderedFrame Renderer::Render(const capture::Camera& camera, const PartTransforms& target, StepTimes* times) const {
  StepTimes local;
  StepTimes& tm = times ? *times : local;
  Timer total;
  const int J = sources_.num_frames(), K = sources_.num_cameras(), S = J * K;
  const int w = camera.width, h = camera.height;
  RenderedFrame f = EmptyFrame(camera);
  Timer t;
  const std::vector<Eigen::Vector3f> tv = mesh_.Posed(target);
  const ItemBuffer ib = Step1(camera, tv, mesh_.rest.faces, options_.supersample, DrawsEdgesThroughSensor(options_));
  tm.ms_step1 = t.ElapsedMs();
  t.Reset();
  const ReferenceCameras rc = MoveCameras(sources_, target, camera.CenterInWorld());
  const double tol = options_.depth_tolerance_m;
  const int n = options_.n;
  // CPU seconds of steps 2, 3, 4 over the threads, to apportion the section's wall time.
  std::mutex m;
  double cpu2 = 0, cpu3 = 0, cpu4 = 0;
  ParallelFor(
      h,
      [&](int y) {
        double s2 = 0, s3 = 0, s4 = 0;
        std::vector<std::pair<float, int>> order(S);
        std::vector<float> keys(rc.padded);
        std::vector<double> cosv, wv;
        std::vector<Eigen::Vector3f> colors;
        std::vector<int> used, chosen;
        std::vector<double> chosen_w;
        std::vector<Eigen::Vector3d> pj(J);
        // Steps 2-4 for the surface point at barycentrics `a` on `face`.
        auto shade = [&](int face, const Eigen::Vector3f& a) {
          const auto c0 = Clock::now();
          // Step 2: P_1 and P_j from the barycentrics.
          const Eigen::Vector3i& tri = mesh_.rest.faces[face];
          for (int j = 0; j < J; ++j) {
            const auto& V = source_vertices_[j];
            pj[j] = (a[0] * V[tri[0]] + a[1] * V[tri[1]] + a[2] * V[tri[2]]).cast<double>();
          }
          const Eigen::Vector3d& p1 = pj[0];
          const int z = mesh_.face_part[face];
          const auto c1 = Clock::now();
          // Step 4, first half: every source's angle at P_1 (eq. 4), best first.
          const Eigen::Vector3d dv = (rc.virtual_camera[z] - p1).normalized();
          AngleKeys(rc, z, p1, dv, face_normal_[face], keys.data());
          for (int s = 0; s < S; ++s) order[s] = {keys[s], s};  // ascending = largest cos first
          // The order is made a chunk at a time, as far as step 3 reads it: order[0, sorted) ascending
          // and no greater than any later entry. Keys tie-break on the source index, so the order is
          // the reference renderer's.
          const int chunk = 4 * (n + 1);
          int sorted = 0;
          auto sort_to = [&](int i) {
            while (sorted <= i) {
              const int end = std::min(S, sorted + chunk);
              if (end < S) std::nth_element(order.begin() + sorted, order.begin() + end, order.end());
              std::sort(order.begin() + sorted, order.begin() + end);
              sorted = end;
            }
          };
          const auto c2 = Clock::now();
          // Step 3: visibility of the best sources until n (ULR: n + 1) are found.
          const int want = options_.weighting == Weighting::kUlr ? n + 1 : n;
          // With avoid_source_edges, the sources that see the point clear of their silhouette's edge
          // first; those at an edge only when no source sees it clear.
          auto pick = [&](bool clean_only) {
            cosv.clear();
            colors.clear();
            used.clear();
            for (int i = 0; i < S && static_cast<int>(used.size()) < want; ++i) {
              sort_to(i);
              if (order[i].first >= kBehind) break;  // the rest see the face's back
              const int s = order[i].second, j = s / K, k = s % K;
              Eigen::Vector3f c;
              const Seen seen = VisibleColor(sources_.rig.cameras[k], depth_[j][k].z, sources_.images[j][k], pj[j], tol, &c, clean_only);
              if (seen == Seen::kNo || (clean_only && seen != Seen::kClean)) continue;
              cosv.push_back(SourceCos(rc, z, s, p1, dv));
              colors.push_back(c);
              used.push_back(s);
            }
          };
          pick(options_.avoid_source_edges);
          if (used.empty() && options_.avoid_source_edges) pick(false);
          const auto c3 = Clock::now();
          // Step 4, second half: the weighted average of the n best.
          const PixelResult r = Average(options_.weighting, want, &cosv, &colors, &used, &wv);
          const auto c4 = Clock::now();
          s2 += Seconds(c0, c1);
          s3 += Seconds(c2, c3);
          s4 += Seconds(c1, c2) + Seconds(c3, c4);
          return r;
        };
        for (int x = 0; x < w; ++x) {
          const int p = y * w + x;
          const int face = ib.face[p];
          if (face < 0) continue;
          PixelResult r = shade(face, ib.bary[p]);
          if (options_.supersample && !r.hole) {
            // The four anti-aliasing samples averaged (the background's colour where a sample misses
            // the body), as the true images are made; the centre decides the hole and provenance. A
            // sample takes the centre's sources and weights (steps 2 and 3 at the sample's own point);
            // only one that none of them sees chooses its own.
            chosen.assign(used.begin(), used.end());
            chosen_w.assign(wv.begin(), wv.end());
            const Eigen::Vector3f bg = BackgroundColor(options_, p);
            Eigen::Vector3f sum = Eigen::Vector3f::Zero();
            int seen = 0;
            for (int k = 0; k < raster::kColorSamples; ++k) {
              const size_t i = static_cast<size_t>(p) * raster::kColorSamples + k;
              const int sub_face = ib.sub_face[i];
              if (sub_face < 0) {
                sum += bg;
                ++seen;
                continue;
              }
              const auto c0 = Clock::now();
              const Eigen::Vector3i& tri = mesh_.rest.faces[sub_face];
              const Eigen::Vector3f& a = ib.sub_bary[i];
              Eigen::Vector3d c = Eigen::Vector3d::Zero();
              double wsum = 0;
              for (size_t q = 0; q < chosen.size(); ++q) {
                const int s = chosen[q], j = s / K, kk = s % K;
                const auto& V = source_vertices_[j];
                const Eigen::Vector3d point = (a[0] * V[tri[0]] + a[1] * V[tri[1]] + a[2] * V[tri[2]]).cast<double>();
                Eigen::Vector3f sc;
                if (VisibleColor(sources_.rig.cameras[kk], depth_[j][kk].z, sources_.images[j][kk], point, tol, &sc) == Seen::kNo) continue;
                c += chosen_w[q] * sc.cast<double>();
                wsum += chosen_w[q];
              }
              s3 += Seconds(c0, Clock::now());
              if (wsum > 0) {
                sum += (c / wsum).cast<float>();
                ++seen;
                continue;
              }
              const PixelResult sub = shade(sub_face, a);
              if (sub.hole) continue;
              sum += sub.color;
              ++seen;
            }
            if (seen > 0) r.color = sum / static_cast<float>(seen);
          }
          Store(r, p, mesh_.face_part[face], &f);
        }
        std::lock_guard lock(m);
        cpu2 += s2;
        cpu3 += s3;
        cpu4 += s4;
      },
      options_.threads);
  const double wall = t.ElapsedMs(), cpu = cpu2 + cpu3 + cpu4;
  tm.ms_step2 = cpu > 0 ? wall * cpu2 / cpu : 0;
  tm.ms_step3 = cpu > 0 ? wall * cpu3 / cpu : 0;
  tm.ms_step4 = cpu > 0 ? wall * cpu4 / cpu : 0;
  Finish(camera, mesh_.rest.faces, tv, options_, options_.fill_holes, ib.coverage, &f, &tm);
  tm.ms_total = total.ElapsedMs();
  return f;
}

RenderedFrame Renderer::RenderReference(const capture::Camera& camera, const PartTransforms& target, StepTimes* times) const {
  StepTimes local;
  StepTimes& tm = times ? *times : local;
  Timer total;
  const int J = sources_.num_frames(), K = sources_.num_cameras(), S = J * K;
  const int w = camera.width, h = camera.height;
  RenderedFrame f = EmptyFrame(camera);
  // Step 1: the item buffer.
  Timer t;
  const std::vector<Eigen::Vector3f> tv = mesh_.Posed(target);
  const ItemBuffer ib = Step1(camera, tv, mesh_.rest.faces, /*supersample=*/false, DrawsEdgesThroughSensor(options_));
  tm.ms_step1 = t.ElapsedMs();
  // Step 2: P_1 and every P_j of every body pixel.
  t.Reset();
  std::vector<std::vector<Eigen::Vector3f>> vertices(J);
  for (int j = 0; j < J; ++j) vertices[j] = mesh_.Posed(sources_.frames[j]);
  std::vector<int> pixels;
  for (int p = 0; p < w * h; ++p)
    if (ib.face[p] >= 0) pixels.push_back(p);
  std::vector<Eigen::Vector3d> points(pixels.size() * J);
  for (size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector3i& tri = mesh_.rest.faces[ib.face[pixels[i]]];
    const Eigen::Vector3f& a = ib.bary[pixels[i]];
    for (int j = 0; j < J; ++j)
      points[i * J + j] = (a[0] * vertices[j][tri[0]] + a[1] * vertices[j][tri[1]] + a[2] * vertices[j][tri[2]]).cast<double>();
  }
  tm.ms_step2 = t.ElapsedMs();
  // Step 3: a depth map per source camera and frame, then every pixel's every source projected.
  t.Reset();
  std::vector<Depth> depth(S);
  for (int s = 0; s < S; ++s) depth[s] = DepthMap(sources_.rig.cameras[s % K], vertices[s / K], mesh_.rest.faces);
  struct Candidate {
    int source;
    Eigen::Vector3f color;
    bool clean;  // Seen::kClean
  };
  std::vector<std::vector<Candidate>> visible(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    for (int s = 0; s < S; ++s) {
      const int j = s / K, k = s % K;
      Eigen::Vector3f c;
      const Seen seen = VisibleColor(sources_.rig.cameras[k], depth[s].z, sources_.images[j][k], points[i * J + j], options_.depth_tolerance_m, &c);
      if (seen != Seen::kNo) visible[i].push_back({s, c, seen == Seen::kClean});
    }
  }
  tm.ms_step3 = t.ElapsedMs();
  // Step 4: viewing angles in the reference frame (eq. 4), sorted, the n best averaged; sources on
  // the back side of the face left out, and with avoid_source_edges those that see the point at their
  // silhouette's edge too, unless no source sees it clear.
  t.Reset();
  const ReferenceCameras rc = MoveCameras(sources_, target, camera.CenterInWorld());
  const int want = options_.weighting == Weighting::kUlr ? options_.n + 1 : options_.n;
  std::vector<double> wv;
  std::vector<float> keys(rc.padded);
  for (size_t i = 0; i < pixels.size(); ++i) {
    const int p = pixels[i], face = ib.face[p], z = mesh_.face_part[face];
    const Eigen::Vector3d& p1 = points[i * J];
    const Eigen::Vector3d dv = (rc.virtual_camera[z] - p1).normalized();
    AngleKeys(rc, z, p1, dv, face_normal_[face], keys.data());
    std::vector<std::pair<float, int>> ranked;  // (-cos, index into visible)
    bool any_clean = false;
    for (const Candidate& c : visible[i]) any_clean |= c.clean && keys[c.source] < kBehind;
    for (size_t c = 0; c < visible[i].size(); ++c) {
      const Candidate& cand = visible[i][c];
      if (keys[cand.source] >= kBehind || (options_.avoid_source_edges && any_clean && !cand.clean)) continue;
      ranked.emplace_back(keys[cand.source], static_cast<int>(c));
    }
    // Ties in the angle fall to the lower source index, as in the fast renderer's sort.
    std::sort(ranked.begin(), ranked.end(), [&](const auto& a, const auto& b) {
      return a.first != b.first ? a.first < b.first : visible[i][a.second].source < visible[i][b.second].source;
    });
    std::vector<double> cosv;
    std::vector<Eigen::Vector3f> colors;
    std::vector<int> used;
    for (int c = 0; c < std::min<int>(want, static_cast<int>(ranked.size())); ++c) {
      cosv.push_back(SourceCos(rc, z, visible[i][ranked[c].second].source, p1, dv));
      colors.push_back(visible[i][ranked[c].second].color);
      used.push_back(visible[i][ranked[c].second].source);
    }
    Store(Average(options_.weighting, want, &cosv, &colors, &used, &wv), p, z, &f);
  }
  tm.ms_step4 = t.ElapsedMs();
  Finish(camera, mesh_.rest.faces, tv, options_, options_.fill_holes, ib.coverage, &f, &tm);
  tm.ms_total = total.ElapsedMs();
  return f;
}

}  // namespace mmt::ibr
