// Marching cubes of a voxel model with VTK's flying edges.

#include <vtkCellArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <algorithm>
#include <cmath>

#include "mmt/core/error.h"
#include "mmt/core/timer.h"
#include "mmt/mesh/surface.h"

namespace mmt::mesh {

namespace {

// Separable Gaussian blur of a float volume along one axis (x fastest), edges clamped.
void BlurAxis(std::vector<float>* v, int nx, int ny, int nz, int axis, const std::vector<float>& kernel) {
  const int r = static_cast<int>(kernel.size() / 2);
  const int n[3] = {nx, ny, nz};
  const size_t stride[3] = {1, static_cast<size_t>(nx), static_cast<size_t>(nx) * ny};
  std::vector<float> line(n[axis]), out(n[axis]);
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  for (int j = 0; j < n[a2]; ++j) {
    for (int i = 0; i < n[a1]; ++i) {
      const size_t base = i * stride[a1] + j * stride[a2];
      for (int k = 0; k < n[axis]; ++k) line[k] = (*v)[base + k * stride[axis]];
      for (int k = 0; k < n[axis]; ++k) {
        float s = 0;
        for (int t = -r; t <= r; ++t) s += kernel[t + r] * line[std::clamp(k + t, 0, n[axis] - 1)];
        out[k] = s;
      }
      for (int k = 0; k < n[axis]; ++k) (*v)[base + k * stride[axis]] = out[k];
    }
  }
}

}  // namespace

raster::TriangleMesh MarchingCubes(const hull::OccupancyGrid& grid, double blur_voxels) {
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
  const int nx = size.x() + 2 * pad, ny = size.y() + 2 * pad, nz = size.z() + 2 * pad;
  std::vector<float> v(static_cast<size_t>(nx) * ny * nz, 0.0f);
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i)
        if (grid.Get(i, j, k)) v[(static_cast<size_t>(k - lo.z() + pad) * ny + j - lo.y() + pad) * nx + i - lo.x() + pad] = 1.0f;
  if (blur_voxels > 0) {
    const int r = std::max(1, static_cast<int>(std::ceil(3 * blur_voxels)));
    std::vector<float> kernel(2 * r + 1);
    float sum = 0;
    for (int t = -r; t <= r; ++t) sum += kernel[t + r] = static_cast<float>(std::exp(-0.5 * t * t / (blur_voxels * blur_voxels)));
    for (float& w : kernel) w /= sum;
    for (int axis = 0; axis < 3; ++axis) BlurAxis(&v, nx, ny, nz, axis, kernel);
  }
  vtkNew<vtkImageData> image;
  image->SetDimensions(nx, ny, nz);
  image->SetSpacing(grid.voxel, grid.voxel, grid.voxel);
  // Samples at voxel centres.
  const Eigen::Vector3d o = grid.origin + grid.voxel * (lo.cast<double>() + Eigen::Vector3d::Constant(0.5 - pad));
  image->SetOrigin(o.x(), o.y(), o.z());
  vtkNew<vtkFloatArray> scalars;
  scalars->SetNumberOfComponents(1);
  scalars->SetArray(v.data(), static_cast<vtkIdType>(v.size()), 1);  // not owned; v outlives the filter
  image->GetPointData()->SetScalars(scalars);
  vtkNew<vtkFlyingEdges3D> fe;
  fe->SetInputData(image);
  fe->SetValue(0, 0.5);
  fe->ComputeNormalsOff();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOff();
  fe->Update();
  vtkPolyData* poly = fe->GetOutput();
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
    if (pts[0] == pts[1] || pts[1] == pts[2] || pts[0] == pts[2]) continue;  // degenerate
    out.faces.emplace_back(static_cast<int>(pts[0]), static_cast<int>(pts[1]), static_cast<int>(pts[2]));
  }
  // Outward: the signed volume of a closed surface is positive with outward faces.
  if (raster::SignedVolume(out) < 0) {
    for (auto& f : out.faces) std::swap(f[1], f[2]);
  }
  return out;
}

}  // namespace mmt::mesh
