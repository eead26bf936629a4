#pragma once
// A box subdivided into n x n quads a side, faces outward: the textured test subjects of the
// renderer's tests (tests/ibr, tests/pipeline).

#include <Eigen/Core>

#include "mmt/raster/mesh.h"

namespace mmt::testing {

// Appends the box [lo, hi] to `m`; returns the number of vertices added.
inline int AddBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int n, raster::TriangleMesh* m) {
  const int first = m->num_vertices();
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int base = m->num_vertices();
      for (int b = 0; b <= n; ++b)
        for (int a = 0; a <= n; ++a) {
          Eigen::Vector3f p;
          p[axis] = side ? hi[axis] : lo[axis];
          p[u] = lo[u] + (hi[u] - lo[u]) * a / n;
          p[v] = lo[v] + (hi[v] - lo[v]) * b / n;
          m->vertices.push_back(p);
        }
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a) {
          const int i00 = base + b * (n + 1) + a, i10 = i00 + 1, i01 = i00 + n + 1, i11 = i01 + 1;
          // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
          if (side) {
            m->faces.emplace_back(i00, i10, i11);
            m->faces.emplace_back(i00, i11, i01);
          } else {
            m->faces.emplace_back(i00, i11, i10);
            m->faces.emplace_back(i00, i01, i11);
          }
        }
    }
  }
  return m->num_vertices() - first;
}

}  // namespace mmt::testing
