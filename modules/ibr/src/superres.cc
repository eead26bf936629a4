#include "mmt/ibr/superres.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/timer.h"
#include "mmt/raster/rasterizer.h"
#include "mmt/raster/subpixel.h"

namespace mmt::ibr {
namespace {

// A region of whole pixels [x0, x0 + w) x [y0, y0 + h) (possibly reaching beyond the image), drawn
// on its sub-pixels by raster::SubPixelCamera.
struct Region {
  int x0 = 0, y0 = 0, w = 0, h = 0;
};

// The pixels the posed surface can reach in `camera`, grown by `grow` pixels and kept within the
// image grown by `grow`; empty when a vertex is behind the camera or nothing projects inside.
Region ProjectedRegion(const capture::Camera& camera, const std::vector<Eigen::Vector3f>& vertices, int grow) {
  double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
  for (const Eigen::Vector3f& p : vertices) {
    Eigen::Vector2d uv;
    double z = 0;
    if (!camera.Project(p.cast<double>(), &uv, &z) || z <= 0) return {};
    u0 = std::min(u0, uv.x()), u1 = std::max(u1, uv.x()), v0 = std::min(v0, uv.y()), v1 = std::max(v1, uv.y());
  }
  Region r;
  r.x0 = static_cast<int>(std::max<double>(-grow, std::floor(u0) - grow - 1));
  r.y0 = static_cast<int>(std::max<double>(-grow, std::floor(v0) - grow - 1));
  const int x1 = static_cast<int>(std::min<double>(camera.width + grow, std::ceil(u1) + grow + 2));
  const int y1 = static_cast<int>(std::min<double>(camera.height + grow, std::ceil(v1) + grow + 2));
  r.w = std::max(0, x1 - r.x0);
  r.h = std::max(0, y1 - r.y0);
  return r;
}

// What one source view gives the solve: its region's sub-pixels (face, barycentrics b1 and b2 in
// 1/65535) and the pixels used, with their colours.
struct ViewSamples {
  Region region;
  std::vector<int32_t> face;
  std::vector<uint16_t> bary;
  std::vector<int32_t> pixel;  // y * region.w + x of each pixel used
  std::vector<float> value;  // its RGB, 0-255
};

// Objects one worker uses at a time, handed out and returned (ParallelFor has no thread index).
template <typename T>
class Pool {
 public:
  template <typename Make>
  explicit Pool(int n, Make make) {
    for (int i = 0; i < n; ++i) free_.push_back(make());
  }
  std::unique_ptr<T> Take() {
    std::lock_guard lock(m_);
    auto p = std::move(free_.back());
    free_.pop_back();
    return p;
  }
  void Give(std::unique_ptr<T> p) {
    std::lock_guard lock(m_);
    free_.push_back(std::move(p));
  }
  std::vector<std::unique_ptr<T>>& all() { return free_; }

 private:
  std::mutex m_;
  std::vector<std::unique_ptr<T>> free_;
};

}  // namespace

void SuperResOptions::Check() const {
  if (!(texel_m > 0 && texel_m <= 1)) throw Error("superres: texel_m must be in (0, 1] metres");
  if (supersample < 1 || supersample > 8) throw Error("superres: supersample must be 1 to 8");
  if (!(psf_sigma_px >= 0 && psf_sigma_px <= 5)) throw Error("superres: psf_sigma_px must be in [0, 5] pixels");
  if (!(smoothness >= 0 && smoothness <= 1e6)) throw Error("superres: smoothness must be in [0, 1e6]");
  if (iterations < 0 || iterations > 10000) throw Error("superres: iterations must be 0 to 10000");
  if (!(min_cos >= 0 && min_cos < 1)) throw Error("superres: min_cos must be in [0, 1)");
  if (!(min_support >= 0)) throw Error("superres: min_support must be at least 0");
}

void SuperResTexture::Lookup(int face, const Eigen::Vector3f& b, int texels[3], float weights[3]) const {
  const int n = n_;
  const float u0 = std::max(0.0f, b[1]) * n, u1 = std::max(0.0f, b[2]) * n;
  const int i = std::clamp(static_cast<int>(std::floor(u0)), 0, n - 1);
  const int j = std::clamp(static_cast<int>(std::floor(u1)), 0, n - 1 - i);
  const float fi = u0 - i, fj = u1 - j;
  const int32_t* L = &lattice_[static_cast<size_t>(face) * ((n + 1) * (n + 2) / 2)];
  auto id = [&](int a, int c) { return L[a * (n + 1) - a * (a - 1) / 2 + c]; };
  float w0, w1, w2;
  if (fi + fj <= 1.0f || i + j == n - 1) {  // the upright sub-triangle (i, j), (i + 1, j), (i, j + 1)
    texels[0] = id(i, j), texels[1] = id(i + 1, j), texels[2] = id(i, j + 1);
    w0 = 1.0f - fi - fj, w1 = fi, w2 = fj;
  } else {  // the inverted one (i + 1, j + 1), (i + 1, j), (i, j + 1)
    texels[0] = id(i + 1, j + 1), texels[1] = id(i + 1, j), texels[2] = id(i, j + 1);
    w0 = fi + fj - 1.0f, w1 = 1.0f - fj, w2 = 1.0f - fi;
  }
  w0 = std::max(w0, 0.0f), w1 = std::max(w1, 0.0f), w2 = std::max(w2, 0.0f);
  const float s = w0 + w1 + w2;
  weights[0] = w0 / s, weights[1] = w1 / s, weights[2] = w2 / s;
}

SuperResTexture::SuperResTexture(const raster::SkinnedMesh& mesh, const SourceSet& sources, const SuperResOptions& options)
    : mesh_(mesh), options_(options) {
  options_.Check();
  Timer setup;
  const auto& faces = mesh.rest.faces;
  const int V = mesh.rest.num_vertices(), nf = mesh.rest.num_faces();
  if (nf == 0) throw Error("superres: the mesh has no faces");
  // The lattice: n sub-triangles along each edge, from the mean edge length.
  double edge_sum = 0;
  for (const auto& f : faces)
    for (int e = 0; e < 3; ++e) edge_sum += (mesh.rest.vertices[f[e]] - mesh.rest.vertices[f[(e + 1) % 3]]).norm();
  n_ = std::max(1, static_cast<int>(std::lround(edge_sum / (3.0 * nf) / options_.texel_m)));
  const int n = n_, per_face = (n + 1) * (n + 2) / 2, interior = (n - 1) * (n - 2) / 2;
  std::unordered_map<uint64_t, int> edge_id;
  auto edge_of = [&](int a, int b) {
    const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
    return edge_id.emplace(key, static_cast<int>(edge_id.size())).first->second;
  };
  for (const auto& f : faces)
    for (int e = 0; e < 3; ++e) edge_of(f[e], f[(e + 1) % 3]);
  const int E = static_cast<int>(edge_id.size());
  const int64_t T = V + static_cast<int64_t>(E) * (n - 1) + static_cast<int64_t>(nf) * interior;
  if (T > (1 << 30)) throw Error("superres: the lattice would have " + std::to_string(T) + " texels (texel_m too small)");
  // Point t of an edge from p towards q (0 < t < n), the same texel from either face.
  auto on_edge = [&](int p, int q, int t) { return V + edge_of(p, q) * (n - 1) + (p < q ? t : n - t) - 1; };
  lattice_.resize(static_cast<size_t>(nf) * per_face);
  for (int f = 0; f < nf; ++f) {
    const int v0 = faces[f][0], v1 = faces[f][1], v2 = faces[f][2];
    int next_interior = V + E * (n - 1) + f * interior;
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= n - a; ++b) {
        const int c = n - a - b;
        int t;
        if (c == n)
          t = v0;
        else if (a == n)
          t = v1;
        else if (b == n)
          t = v2;
        else if (b == 0)
          t = on_edge(v0, v1, a);
        else if (a == 0)
          t = on_edge(v0, v2, b);
        else if (c == 0)
          t = on_edge(v1, v2, b);
        else
          t = next_interior++;
        lattice_[static_cast<size_t>(f) * per_face + a * (n + 1) - a * (a - 1) / 2 + b] = t;
      }
  }
  stats_.lattice_n = n;
  stats_.texels = static_cast<int>(T);
  kernel_ = raster::PixelFilterTaps(options_.psf_sigma_px, options_.supersample, &radius_);
  const int F = options_.supersample, R = radius_, taps = static_cast<int>(kernel_.size());

  // Every source view sampled once: the posed surface drawn on the region's sub-pixels.
  const int J = sources.num_frames(), K = sources.num_cameras();
  std::vector<ViewSamples> views(static_cast<size_t>(J) * K);
  const int threads = ThreadCount(options_.threads);
  Pool<raster::Rasterizer> rasters(threads, [] { return std::make_unique<raster::Rasterizer>(); });
  std::vector<std::vector<Eigen::Vector3f>> posed(J);
  ParallelFor(
      J, [&](int j) { posed[j] = mesh.Posed(sources.frames[j]); }, options_.threads);
  ParallelFor(
      J * K,
      [&](int jk) {
        const int j = jk / K, k = jk % K;
        const capture::Camera& cam = sources.rig.cameras[k];
        const Image8& img = sources.images[j][k];
        ViewSamples& vs = views[jk];
        vs.region = ProjectedRegion(cam, posed[j], R);
        if (vs.region.w <= 2 * R || vs.region.h <= 2 * R || img.width != cam.width || img.height != cam.height) return;
        const Region& rg = vs.region;
        const int fw = rg.w * F, fh = rg.h * F;
        auto r = rasters.Take();
        if (r->width() < fw || r->height() < fh) r->Reset(std::max(r->width(), fw), std::max(r->height(), fh));
        capture::Camera sc = raster::SubPixelCamera(cam, rg.x0, rg.y0, rg.w, rg.h, F);
        sc.width = r->width(), sc.height = r->height();  // the buffer may be larger: only the region is read
        r->Clear();
        r->Draw(sc, posed[j], faces, true);
        vs.face.resize(static_cast<size_t>(fw) * fh);
        vs.bary.resize(vs.face.size() * 2);
        // covered(x, y): sub-pixels covered in [0, x) x [0, y), for whole-window tests.
        std::vector<int32_t> covered(static_cast<size_t>(fw + 1) * (fh + 1), 0);
        for (int y = 0; y < fh; ++y)
          for (int x = 0; x < fw; ++x) {
            const int f = r->Face(y * r->width() + x, 0);
            const size_t q = static_cast<size_t>(y) * fw + x;
            vs.face[q] = f;
            if (f >= 0) {
              const Eigen::Vector3f b = r->Barycentric(f, x, y);
              vs.bary[2 * q] = static_cast<uint16_t>(std::lround(std::clamp(b[1], 0.0f, 1.0f) * 65535));
              vs.bary[2 * q + 1] = static_cast<uint16_t>(std::lround(std::clamp(b[2], 0.0f, 1.0f) * 65535));
            }
            covered[(y + 1) * static_cast<size_t>(fw + 1) + x + 1] = covered[y * static_cast<size_t>(fw + 1) + x + 1] +
                                                                     covered[(y + 1) * static_cast<size_t>(fw + 1) + x] -
                                                                     covered[y * static_cast<size_t>(fw + 1) + x] + (f >= 0);
          }
        rasters.Give(std::move(r));
        const Eigen::Vector3d centre = cam.CenterInWorld();
        for (int y = R; y < rg.h - R; ++y)
          for (int x = R; x < rg.w - R; ++x) {
            const int X = rg.x0 + x, Y = rg.y0 + y;
            if (X < 0 || Y < 0 || X >= cam.width || Y >= cam.height) continue;
            const int ax = (x - R) * F, ay = (y - R) * F, bx = ax + taps, by = ay + taps;
            const auto at = [&](int u, int v) { return covered[static_cast<size_t>(v) * (fw + 1) + u]; };
            if (at(bx, by) - at(ax, by) - at(bx, ay) + at(ax, ay) != taps * taps) continue;  // the window leaves the surface
            // Seen frontally enough at the pixel centre's sub-pixel.
            const int f = vs.face[static_cast<size_t>(y * F + F / 2) * fw + x * F + F / 2];
            const Eigen::Vector3i& t = faces[f];
            const Eigen::Vector3f &p0 = posed[j][t[0]], &p1 = posed[j][t[1]], &p2 = posed[j][t[2]];
            const Eigen::Vector3d nrm = (p1 - p0).cross(p2 - p0).cast<double>();
            const Eigen::Vector3d to_cam = centre - ((p0 + p1 + p2) / 3.0f).cast<double>();
            if (nrm.norm() == 0 || nrm.dot(to_cam) < options_.min_cos * nrm.norm() * to_cam.norm()) continue;
            vs.pixel.push_back(y * rg.w + x);
            const uint8_t* c = &img.data[(static_cast<size_t>(Y) * img.width + X) * 3];
            for (int ch = 0; ch < 3; ++ch) vs.value.push_back(c[ch]);
          }
      },
      options_.threads);
  for (const ViewSamples& vs : views) stats_.pixels_used += static_cast<int64_t>(vs.pixel.size());

  // y = A^T (A x); with x null A^T b (the pixels' own values), or A^T 1 with `ones`; a view at a time.
  Pool<std::vector<double>> accumulators(threads, [T] { return std::make_unique<std::vector<double>>(3 * T); });
  auto normal_apply = [&](const std::vector<float>* x, bool ones, std::vector<double>* y) {
    for (auto& a : accumulators.all()) std::fill(a->begin(), a->end(), 0.0);
    ParallelFor(
        static_cast<int>(views.size()),
        [&](int vi) {
          const ViewSamples& vs = views[vi];
          if (vs.pixel.empty()) return;
          const Region& rg = vs.region;
          const int fw = rg.w * F, fh = rg.h * F;
          std::vector<float> g(vs.pixel.size() * 3);
          std::vector<float> h;
          if (x) {
            // Forward: the texture at every sub-pixel, filtered across (rows of sub-pixels, pixel
            // columns), then down, at the pixels used.
            std::vector<float> v(static_cast<size_t>(fw) * fh * 3, 0.0f);
            for (size_t q = 0; q < vs.face.size(); ++q) {
              if (vs.face[q] < 0) continue;
              const Eigen::Vector3f b(0, vs.bary[2 * q] / 65535.0f, vs.bary[2 * q + 1] / 65535.0f);
              int tx[3];
              float w[3];
              Lookup(vs.face[q], b, tx, w);
              for (int c = 0; c < 3; ++c) v[3 * q + c] = w[0] * (*x)[3 * tx[0] + c] + w[1] * (*x)[3 * tx[1] + c] + w[2] * (*x)[3 * tx[2] + c];
            }
            h.assign(static_cast<size_t>(fh) * rg.w * 3, 0.0f);
            for (int r = 0; r < fh; ++r)
              for (int px = R; px < rg.w - R; ++px) {
                const float* in = &v[(static_cast<size_t>(r) * fw + (px - R) * F) * 3];
                float acc[3] = {0, 0, 0};
                for (int t = 0; t < taps; ++t)
                  for (int c = 0; c < 3; ++c) acc[c] += kernel_[t] * in[3 * t + c];
                for (int c = 0; c < 3; ++c) h[(static_cast<size_t>(r) * rg.w + px) * 3 + c] = acc[c];
              }
            for (size_t i = 0; i < vs.pixel.size(); ++i) {
              const int px = vs.pixel[i] % rg.w, py = vs.pixel[i] / rg.w;
              float acc[3] = {0, 0, 0};
              for (int t = 0; t < taps; ++t)
                for (int c = 0; c < 3; ++c) acc[c] += kernel_[t] * h[(static_cast<size_t>((py - R) * F + t) * rg.w + px) * 3 + c];
              for (int c = 0; c < 3; ++c) g[3 * i + c] = acc[c];
            }
          } else if (ones) {
            std::fill(g.begin(), g.end(), 1.0f);
          } else {
            g = vs.value;
          }
          // Adjoint: down, across, then onto the texels.
          h.assign(static_cast<size_t>(fh) * rg.w * 3, 0.0f);
          for (size_t i = 0; i < vs.pixel.size(); ++i) {
            const int px = vs.pixel[i] % rg.w, py = vs.pixel[i] / rg.w;
            for (int t = 0; t < taps; ++t)
              for (int c = 0; c < 3; ++c) h[(static_cast<size_t>((py - R) * F + t) * rg.w + px) * 3 + c] += kernel_[t] * g[3 * i + c];
          }
          std::vector<float> v(static_cast<size_t>(fw) * fh * 3, 0.0f);
          for (int r = 0; r < fh; ++r)
            for (int px = R; px < rg.w - R; ++px) {
              const float* hv = &h[(static_cast<size_t>(r) * rg.w + px) * 3];
              if (hv[0] == 0 && hv[1] == 0 && hv[2] == 0) continue;
              float* out = &v[(static_cast<size_t>(r) * fw + (px - R) * F) * 3];
              for (int t = 0; t < taps; ++t)
                for (int c = 0; c < 3; ++c) out[3 * t + c] += kernel_[t] * hv[c];
            }
          auto acc = accumulators.Take();
          for (size_t q = 0; q < vs.face.size(); ++q) {
            if (vs.face[q] < 0 || (v[3 * q] == 0 && v[3 * q + 1] == 0 && v[3 * q + 2] == 0)) continue;
            const Eigen::Vector3f b(0, vs.bary[2 * q] / 65535.0f, vs.bary[2 * q + 1] / 65535.0f);
            int tx[3];
            float w[3];
            Lookup(vs.face[q], b, tx, w);
            for (int e = 0; e < 3; ++e)
              for (int c = 0; c < 3; ++c) (*acc)[3 * tx[e] + c] += w[e] * v[3 * q + c];
          }
          accumulators.Give(std::move(acc));
        },
        options_.threads);
    y->assign(3 * T, 0.0);
    for (auto& a : accumulators.all())
      for (int64_t i = 0; i < 3 * T; ++i) (*y)[i] += (*a)[i];
  };
  std::vector<double> support, atb;
  normal_apply(nullptr, true, &support);  // A^T 1: how much of the pixels used each texel makes
  normal_apply(nullptr, false, &atb);
  observed_.assign(T, 0);
  x_.assign(3 * T, 0.0f);
  double mean_support = 0;
  for (int64_t t = 0; t < T; ++t) {
    if (support[3 * t] > options_.min_support) {
      observed_[t] = 1;
      ++stats_.observed_texels;
      mean_support += support[3 * t];
      for (int c = 0; c < 3; ++c) x_[3 * t + c] = static_cast<float>(atb[3 * t + c] / support[3 * t]);
    }
  }
  if (stats_.observed_texels) mean_support /= stats_.observed_texels;
  // The smoothness term's lattice edges between observed texels (an edge shared by two faces counted
  // from each).
  std::vector<std::pair<int, int>> links;
  for (int f = 0; f < nf; ++f) {
    const int32_t* L = &lattice_[static_cast<size_t>(f) * per_face];
    auto id = [&](int a, int b) { return L[a * (n + 1) - a * (a - 1) / 2 + b]; };
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n - a; ++b) {
        const int p = id(a, b), q = id(a + 1, b), s = id(a, b + 1);
        for (auto [u, w] : {std::pair{p, q}, std::pair{p, s}, std::pair{q, s}})
          if (observed_[u] && observed_[w]) links.emplace_back(u, w);
      }
  }
  const double lambda = options_.smoothness * mean_support;
  stats_.ms_setup = setup.ElapsedMs();

  // Conjugate gradients on (A^T A + lambda L) x = A^T b over the observed texels.
  Timer solve;
  std::vector<double> ax;
  // y += lambda L x, then zero at the unobserved texels: A^T A x in y becomes the system's product.
  auto add_smoothness = [&](const std::vector<float>& x, std::vector<double>* y) {
    for (auto [u, w] : links)
      for (int c = 0; c < 3; ++c) {
        const double d = lambda * (static_cast<double>(x[3 * u + c]) - x[3 * w + c]);
        (*y)[3 * u + c] += d;
        (*y)[3 * w + c] -= d;
      }
    for (int64_t t = 0; t < T; ++t)
      if (!observed_[t]) (*y)[3 * t] = (*y)[3 * t + 1] = (*y)[3 * t + 2] = 0.0;
  };
  auto apply = [&](const std::vector<float>& x, std::vector<double>* y) {
    normal_apply(&x, false, y);
    add_smoothness(x, y);
  };
  // The data residual's RMS (0-255) over the pixels used from y = A^T A x: |A x - b|^2 = x^T A^T A x
  // - 2 x^T A^T b + b^T b.
  double btb = 0;
  for (const ViewSamples& vs : views)
    for (float b : vs.value) btb += static_cast<double>(b) * b;
  const double count = std::max<double>(1, 3.0 * stats_.pixels_used);
  auto rms = [&](const std::vector<float>& x, const std::vector<double>& y) {
    double xtax = 0, xtb = 0;
    for (int64_t i = 0; i < 3 * T; ++i) xtax += x[i] * y[i], xtb += x[i] * atb[i];
    return std::sqrt(std::max(0.0, (xtax - 2 * xtb + btb) / count));
  };
  normal_apply(&x_, false, &ax);
  stats_.rms_start = rms(x_, ax);
  add_smoothness(x_, &ax);
  std::vector<double> r(3 * T), p(3 * T);
  double rr = 0;
  for (int64_t i = 0; i < 3 * T; ++i) {
    r[i] = observed_[i / 3] ? atb[i] - ax[i] : 0.0;
    p[i] = r[i];
    rr += r[i] * r[i];
  }
  std::vector<float> pf(3 * T);
  std::vector<double> x(x_.begin(), x_.end());
  const double rr0 = rr;
  for (int it = 0; it < options_.iterations && rr > 1e-20 * rr0 && rr > 0; ++it) {
    for (int64_t i = 0; i < 3 * T; ++i) pf[i] = static_cast<float>(p[i]);
    apply(pf, &ax);
    double pap = 0;
    for (int64_t i = 0; i < 3 * T; ++i) pap += p[i] * ax[i];
    if (!(pap > 0)) break;
    const double alpha = rr / pap;
    double rr_new = 0;
    for (int64_t i = 0; i < 3 * T; ++i) {
      x[i] += alpha * p[i];
      r[i] -= alpha * ax[i];
      rr_new += r[i] * r[i];
    }
    const double beta = rr_new / rr;
    rr = rr_new;
    for (int64_t i = 0; i < 3 * T; ++i) p[i] = r[i] + beta * p[i];
    stats_.iterations = it + 1;
  }
  for (int64_t i = 0; i < 3 * T; ++i) x_[i] = observed_[i / 3] ? static_cast<float>(x[i]) : 0.0f;
  stats_.ms_solve = solve.ElapsedMs();
  normal_apply(&x_, false, &ax);
  stats_.rms_end = rms(x_, ax);
}

SuperResFrame SuperResTexture::Render(const capture::Camera& camera, const PartTransforms& target, const RenderedFrame& blend,
                                      const RenderOptions& ro) const {
  Timer timer;
  const int W = camera.width, H = camera.height, F = options_.supersample, R = radius_, taps = static_cast<int>(kernel_.size());
  if (blend.color.width != W || blend.color.height != H) throw Error("superres: the blend's frame is not the camera's size");
  if (ro.background_image && (ro.background_image->width != W || ro.background_image->height != H))
    throw Error("superres: the background image is not the camera's size");
  SuperResFrame out;
  out.color = blend.color;
  out.fallback = Image8(W, H, 1);
  const std::vector<Eigen::Vector3f> posed = mesh_.Posed(target);
  const Region rg = ProjectedRegion(camera, posed, R);
  if (rg.w <= 2 * R || rg.h <= 2 * R) return out;
  const int fw = rg.w * F, fh = rg.h * F;
  raster::Rasterizer r;
  r.Reset(fw, fh);
  r.Draw(raster::SubPixelCamera(camera, rg.x0, rg.y0, rg.w, rg.h, F), posed, mesh_.rest.faces, true);
  // Premultiplied colour, coverage and "reaches an unobserved texel" per sub-pixel.
  std::vector<float> v(static_cast<size_t>(fw) * fh * 5, 0.0f);
  ParallelFor(
      fh,
      [&](int y) {
        for (int x = 0; x < fw; ++x) {
          const int f = r.Face(y * fw + x, 0);
          if (f < 0) continue;
          int tx[3];
          float w[3];
          Lookup(f, r.Barycentric(f, x, y), tx, w);
          float* o = &v[(static_cast<size_t>(y) * fw + x) * 5];
          for (int e = 0; e < 3; ++e) {
            if (w[e] > 0 && !observed_[tx[e]]) o[4] = 1.0f;
            for (int c = 0; c < 3; ++c) o[c] += w[e] * x_[3 * tx[e] + c];
          }
          o[3] = 1.0f;
        }
      },
      ro.threads);
  std::vector<float> across(static_cast<size_t>(fh) * rg.w * 5, 0.0f);
  ParallelFor(
      fh,
      [&](int y) {
        for (int px = R; px < rg.w - R; ++px) {
          const float* in = &v[(static_cast<size_t>(y) * fw + (px - R) * F) * 5];
          float* o = &across[(static_cast<size_t>(y) * rg.w + px) * 5];
          for (int t = 0; t < taps; ++t)
            for (int c = 0; c < 5; ++c) o[c] += kernel_[t] * in[5 * t + c];
        }
      },
      ro.threads);
  const Eigen::Vector3f bg_colour = (ro.background * 255.0).cast<float>();
  for (int py = R; py < rg.h - R; ++py) {
    const int Y = rg.y0 + py;
    if (Y < 0 || Y >= H) continue;
    for (int px = R; px < rg.w - R; ++px) {
      const int X = rg.x0 + px;
      if (X < 0 || X >= W) continue;
      float a[5] = {0, 0, 0, 0, 0};
      for (int t = 0; t < taps; ++t)
        for (int c = 0; c < 5; ++c) a[c] += kernel_[t] * across[(static_cast<size_t>((py - R) * F + t) * rg.w + px) * 5 + c];
      if (a[3] <= 1e-4f) continue;  // the body does not reach this pixel
      const size_t q = static_cast<size_t>(Y) * W + X;
      if (a[4] > 0) {
        out.fallback.data[q] = 255;
        ++out.fallback_pixels;
        continue;
      }
      const uint8_t* bg = ro.background_image ? &ro.background_image->data[3 * q] : nullptr;
      for (int c = 0; c < 3; ++c) {
        const float b = bg ? bg[c] : bg_colour[c];
        out.color.data[3 * q + c] = static_cast<uint8_t>(std::clamp(a[c] + (1.0f - a[3]) * b, 0.0f, 255.0f) + 0.5f);
      }
    }
  }
  out.ms = timer.ElapsedMs();
  return out;
}

}  // namespace mmt::ibr
