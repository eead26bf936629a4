// Iso-surfaces of a voxel model: VTK's flying edges and classic marching cubes, and our own marching
// tetrahedra.

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkMarchingCubes.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/timer.h"
#include "mmt/mesh/surface.h"

namespace mmt::mesh {

namespace {

// Separable Gaussian blur of a float volume along one axis (x fastest), edges clamped, the planes
// split over the cores. Along y and z every tap adds a whole x row of its neighbour to the output's
// row (contiguous, vectorised) instead of gathering the strided line of each voxel; each output
// adds the same products in the same order (taps from -r to r) as a voxel-by-voxel loop, so the
// values are the same to the bit.
void BlurAxis(std::vector<float>* v, int nx, int ny, int nz, int axis, const std::vector<float>& kernel) {
  const int r = static_cast<int>(kernel.size() / 2);
  const size_t plane = static_cast<size_t>(nx) * ny;
  float* data = v->data();
  if (axis == 0) {
    ParallelFor(nz, [&](int k) {
      std::vector<float> line(nx);
      for (int j = 0; j < ny; ++j) {
        float* row = data + k * plane + static_cast<size_t>(j) * nx;
        std::copy(row, row + nx, line.begin());
        for (int x = 0; x < nx; ++x) {
          float s = 0;
          for (int t = -r; t <= r; ++t) s += kernel[t + r] * line[std::clamp(x + t, 0, nx - 1)];
          row[x] = s;
        }
      }
    });
    return;
  }
  // The input of the pass: a copy (along z the planes a plane's outputs read are others').
  const std::vector<float> src(v->begin(), v->end());
  const int n = axis == 1 ? ny : nz;
  ParallelFor(nz, [&](int k) {
    for (int j = 0; j < ny; ++j) {
      float* out = data + k * plane + static_cast<size_t>(j) * nx;
      std::fill(out, out + nx, 0.0f);
      const int at = axis == 1 ? j : k;
      for (int t = -r; t <= r; ++t) {
        const int m = std::clamp(at + t, 0, n - 1);
        const float* in = src.data() + (axis == 1 ? k * plane + static_cast<size_t>(m) * nx : m * plane + static_cast<size_t>(j) * nx);
        const float w = kernel[t + r];
        for (int x = 0; x < nx; ++x) out[x] += w * in[x];
      }
    }
  });
}

// The surface from a VTK contour filter (flying edges or marching cubes: the same settings).
template <class Filter>
raster::TriangleMesh VtkContour(ScalarVolume& v, double level) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(v.nx, v.ny, v.nz);
  image->SetSpacing(v.spacing, v.spacing, v.spacing);
  image->SetOrigin(v.origin.x(), v.origin.y(), v.origin.z());
  vtkNew<vtkFloatArray> scalars;
  scalars->SetNumberOfComponents(1);
  scalars->SetArray(v.values.data(), static_cast<vtkIdType>(v.values.size()), 1);  // not owned; v outlives the filter
  image->GetPointData()->SetScalars(scalars);
  vtkNew<Filter> filter;
  filter->SetInputData(image);
  filter->SetValue(0, level);
  filter->ComputeNormalsOff();
  filter->ComputeGradientsOff();
  filter->ComputeScalarsOff();
  filter->Update();
  vtkPolyData* poly = filter->GetOutput();
  raster::TriangleMesh out;
  out.vertices.resize(poly->GetNumberOfPoints());
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    double p[3];
    poly->GetPoint(i, p);
    out.vertices[i] = Eigen::Vector3f(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
  }
  vtkCellArray* polys = poly->GetPolys();
  vtkIdType npts;
  const vtkIdType* pts;
  for (polys->InitTraversal(); polys->GetNextCell(npts, pts);) {
    if (npts != 3) continue;
    out.faces.emplace_back(static_cast<int>(pts[0]), static_cast<int>(pts[1]), static_cast<int>(pts[2]));
  }
  return out;
}

// Marching tetrahedra: each cube split into the six tetrahedra around its main diagonal (corner 0
// to corner 7, one per order of the axes), the same split in every cube so neighbouring cubes'
// faces match; one vertex per crossed grid edge (shared by every tetrahedron on that edge), one
// triangle where a tetrahedron has one corner on its own side, two where it has two.
raster::TriangleMesh Tetrahedra(const ScalarVolume& v, double level) {
  const int nx = v.nx, ny = v.ny, nz = v.nz;
  auto index = [&](int i, int j, int k) { return (static_cast<int64_t>(k) * ny + j) * nx + i; };
  const int64_t total = static_cast<int64_t>(nx) * ny * nz;
  raster::TriangleMesh out;
  std::unordered_map<int64_t, int> edge_vertex;
  edge_vertex.reserve(1 << 16);
  // Corner b of a cube is at (b & 1, b >> 1 & 1, b >> 2 & 1).
  static constexpr int kAxisOrders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::array<std::array<int, 4>, 6> tets;
  for (int t = 0; t < 6; ++t) {
    const int a = 1 << kAxisOrders[t][0], b = 1 << kAxisOrders[t][1];
    tets[t] = {0, a, a | b, 7};
  }
  auto crossing = [&](int64_t sa, int64_t sb, const Eigen::Vector3d& pa, const Eigen::Vector3d& pb) {
    const int64_t key = std::min(sa, sb) * total + std::max(sa, sb);
    auto [it, added] = edge_vertex.try_emplace(key, static_cast<int>(out.vertices.size()));
    if (added) {
      const double fa = v.values[sa], fb = v.values[sb];
      const double t = (level - fa) / (fb - fa);
      out.vertices.push_back((pa + t * (pb - pa)).cast<float>());
    }
    return it->second;
  };
  int64_t s[8];
  bool in[8];
  Eigen::Vector3d p[8];
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        int count = 0;
        for (int b = 0; b < 8; ++b) {
          s[b] = index(i + (b & 1), j + (b >> 1 & 1), k + (b >> 2 & 1));
          in[b] = v.values[s[b]] > level;
          count += in[b];
        }
        if (count == 0 || count == 8) continue;
        for (int b = 0; b < 8; ++b) p[b] = v.origin + v.spacing * Eigen::Vector3d(i + (b & 1), j + (b >> 1 & 1), k + (b >> 2 & 1));
        for (const auto& tet : tets) {
          int inside[4], outside[4], ni = 0, no = 0;
          for (int c : tet) (in[c] ? inside[ni++] : outside[no++]) = c;
          if (ni == 0 || no == 0) continue;
          auto edge = [&](int a, int b) { return crossing(s[a], s[b], p[a], p[b]); };
          // Orient each triangle from the inside corners towards the outside ones.
          Eigen::Vector3d from_in = Eigen::Vector3d::Zero();
          for (int c = 0; c < no; ++c) from_in += p[outside[c]] / no;
          for (int c = 0; c < ni; ++c) from_in -= p[inside[c]] / ni;
          auto emit = [&](int a, int b, int c) {
            const Eigen::Vector3d n = (out.vertices[b] - out.vertices[a]).cast<double>().cross((out.vertices[c] - out.vertices[a]).cast<double>());
            if (n.dot(from_in) >= 0) {
              out.faces.emplace_back(a, b, c);
            } else {
              out.faces.emplace_back(a, c, b);
            }
          };
          if (ni == 1 || no == 1) {
            const int lone = ni == 1 ? inside[0] : outside[0];
            const int* others = ni == 1 ? outside : inside;
            emit(edge(lone, others[0]), edge(lone, others[1]), edge(lone, others[2]));
          } else {  // two and two: a quad around the tetrahedron, in cyclic order
            const int a = inside[0], b = inside[1], c = outside[0], d = outside[1];
            const int ac = edge(a, c), ad = edge(a, d), bd = edge(b, d), bc = edge(b, c);
            emit(ac, ad, bd);
            emit(ac, bd, bc);
          }
        }
      }
  return out;
}

}  // namespace

const char* IsoMethodName(IsoMethod m) {
  switch (m) {
    case IsoMethod::kFlyingEdges:
      return "flying_edges";
    case IsoMethod::kMarchingCubes:
      return "marching_cubes";
    case IsoMethod::kTetrahedra:
      return "tetrahedra";
  }
  return "?";
}

IsoMethod ParseIsoMethod(const std::string& name) {
  for (IsoMethod m : {IsoMethod::kFlyingEdges, IsoMethod::kMarchingCubes, IsoMethod::kTetrahedra})
    if (name == IsoMethodName(m)) return m;
  throw Error("iso_method '" + name + "' is not one of flying_edges, marching_cubes, tetrahedra");
}

raster::TriangleMesh IsoSurface(ScalarVolume v, double level, IsoMethod method, double guard) {
  if (v.nx < 2 || v.ny < 2 || v.nz < 2 || v.values.size() != static_cast<size_t>(v.nx) * v.ny * v.nz) {
    throw Error("iso-surface: the volume's size does not match its samples");
  }
  if (guard > 0) {
    const float above = static_cast<float>(level + guard), below = static_cast<float>(level - guard);
    for (float& x : v.values) x = x > level ? std::max(x, above) : std::min(x, below);
  }
  raster::TriangleMesh out;
  switch (method) {
    case IsoMethod::kFlyingEdges:
      out = VtkContour<vtkFlyingEdges3D>(v, level);
      break;
    case IsoMethod::kMarchingCubes:
      out = VtkContour<vtkMarchingCubes>(v, level);
      break;
    case IsoMethod::kTetrahedra:
      out = Tetrahedra(v, level);
      break;
  }
  // Faces with a repeated vertex say nothing about the surface; zero-area faces with distinct
  // vertices are kept (the guard prevents them) so that the checks can count them.
  std::erase_if(out.faces, [](const Eigen::Vector3i& f) { return f[0] == f[1] || f[1] == f[2] || f[0] == f[2]; });
  // Outward: the signed volume of a closed surface is positive with outward faces.
  if (raster::SignedVolume(out) < 0) {
    for (auto& f : out.faces) std::swap(f[1], f[2]);
  }
  return out;
}

raster::TriangleMesh MarchingCubes(const hull::OccupancyGrid& grid, double blur_voxels, IsoMethod method, bool keep_voxel_topology) {
  if (grid.nx <= 0 || grid.ny <= 0 || grid.nz <= 0 || grid.Count() == 0) throw Error("marching cubes: the voxel model is empty");
  // The occupied box only (a capture volume is mostly empty), with two empty voxels of padding
  // (more with a wide blur) so the surface closes.
  Eigen::Vector3i lo(grid.nx, grid.ny, grid.nz), hi(-1, -1, -1);
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i)
        if (grid.Get(i, j, k)) {
          lo = lo.cwiseMin(Eigen::Vector3i(i, j, k));
          hi = hi.cwiseMax(Eigen::Vector3i(i, j, k));
        }
  const int pad = 2 + static_cast<int>(std::ceil(3 * blur_voxels));
  const Eigen::Vector3i size = hi - lo + Eigen::Vector3i::Ones();
  ScalarVolume vol;
  vol.nx = size.x() + 2 * pad;
  vol.ny = size.y() + 2 * pad;
  vol.nz = size.z() + 2 * pad;
  vol.spacing = grid.voxel;
  // Samples at voxel centres.
  vol.origin = grid.origin + grid.voxel * (lo.cast<double>() + Eigen::Vector3d::Constant(0.5 - pad));
  vol.values.assign(static_cast<size_t>(vol.nx) * vol.ny * vol.nz, 0.0f);
  std::vector<uint8_t> occupied(vol.values.size(), 0);
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i)
        if (grid.Get(i, j, k)) {
          const size_t s = (static_cast<size_t>(k - lo.z() + pad) * vol.ny + j - lo.y() + pad) * vol.nx + i - lo.x() + pad;
          vol.values[s] = 1.0f;
          occupied[s] = 1;
        }
  if (blur_voxels > 0) {
    const int r = std::max(1, static_cast<int>(std::ceil(3 * blur_voxels)));
    std::vector<float> kernel(2 * r + 1);
    float sum = 0;
    for (int t = -r; t <= r; ++t) sum += kernel[t + r] = static_cast<float>(std::exp(-0.5 * t * t / (blur_voxels * blur_voxels)));
    for (float& w : kernel) w /= sum;
    for (int axis = 0; axis < 3; ++axis) BlurAxis(&vol.values, vol.nx, vol.ny, vol.nz, axis, kernel);
  }
  constexpr double kLevel = 0.5, kGuard = 0.02;
  if (keep_voxel_topology) {
    const float above = static_cast<float>(kLevel + kGuard), below = static_cast<float>(kLevel - kGuard);
    for (size_t s = 0; s < vol.values.size(); ++s) vol.values[s] = occupied[s] ? std::max(vol.values[s], above) : std::min(vol.values[s], below);
  }
  return IsoSurface(std::move(vol), kLevel, method, kGuard);
}

}  // namespace mmt::mesh
