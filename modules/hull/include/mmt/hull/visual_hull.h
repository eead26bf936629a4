#pragma once
// Visual hulls from calibrated silhouettes (any number of cameras, lens distortion included).
//
// A voxel is occupied when its centre projects inside the silhouette of every camera that sees it:
// a centre outside a camera's image, or behind it, is not constrained by that camera (so a camera
// that sees nothing of the volume changes nothing, and silhouettes cut by the image border do not
// carve what lies beyond it). "Inside" is conservative by default: a point counts as inside when
// any of the four pixel centres around it is in the silhouette. The plain test (the pixel that
// contains the point) puts each view's boundary within half a pixel either side of the true one,
// so the intersection of many views - the refined hull carves 240 - eats into the true shape;
// the conservative one keeps the hull a superset of it, as a visual hull is. The octree carver classifies whole cells per camera from the
// summed-area table of its silhouette over the cell's projected bounding box (all outside: carved;
// all inside: filled; else subdivided), so its cost follows the surface; it gives exactly the
// occupancy of the dense grid, which tests every voxel centre (tests/hull).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "mmt/capture/camera.h"
#include "mmt/core/image.h"

namespace mmt::capture {
class CaptureFolder;
}

namespace mmt::hull {

// An axis-aligned box of voxels: voxel (i, j, k) spans origin + voxel * [i, i+1) x [j, j+1) x [k, k+1).
struct OccupancyGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double voxel = 0.01;
  int nx = 0, ny = 0, nz = 0;
  std::vector<uint64_t> bits;  // one bit per voxel, x fastest

  OccupancyGrid() = default;
  OccupancyGrid(const Eigen::Vector3d& origin, double voxel, int nx, int ny, int nz);

  size_t Index(int i, int j, int k) const { return (static_cast<size_t>(k) * ny + j) * nx + i; }
  bool Inside(int i, int j, int k) const { return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz; }
  bool Get(int i, int j, int k) const {
    const size_t n = Index(i, j, k);
    return (bits[n >> 6] >> (n & 63)) & 1;
  }
  void Set(int i, int j, int k) {
    const size_t n = Index(i, j, k);
    bits[n >> 6] |= uint64_t{1} << (n & 63);
  }
  Eigen::Vector3d Center(int i, int j, int k) const { return origin + voxel * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5); }
  size_t Count() const;
  double Volume() const { return Count() * voxel * voxel * voxel; }
};

// The volume to carve: the paper's setting uses a 2 m cube standing on the floor at the centre.
struct HullVolume {
  Eigen::Vector3d min = Eigen::Vector3d(-1.0, -1.0, 0.0);
  Eigen::Vector3d max = Eigen::Vector3d(1.0, 1.0, 2.0);
};

enum class SilhouetteTest {
  kConservative,  // inside when any of the 4 pixel centres around the point is in the silhouette
  kPixel,  // inside when the pixel containing the point is
};

struct HullOptions {
  HullVolume volume;
  SilhouetteTest test = SilhouetteTest::kConservative;
  double voxel_m = 0.0078125;  // 2 m / 256
  int threads = 0;  // 0: all hardware threads
  // Cameras whose silhouette is empty though they see the volume are taken as failed (an empty
  // silhouette would carve everything) and left out; listed in HullStats::cameras_ignored.
  bool ignore_empty_silhouettes = true;
  // A voxel may lie outside this share of the cameras' silhouettes (rounded down) and stay: a
  // hull carved from many views with silhouette holes or calibration error keeps what single bad
  // views would cut away. 0: the strict intersection.
  double max_miss_fraction = 0.0;
  // A voxel fewer cameras than this see (its centre in front of them and inside their image) is
  // empty, whatever the silhouettes say: without it a hull keeps every region beside or above the
  // cameras' fields of view that the few cameras seeing it cannot carve. Lowered to the number of
  // cameras used when it exceeds it (said in HullStats::notes). 0: the plain definition, where a
  // voxel no camera sees is unconstrained and kept (the tracker's cue hull: a limb outside every
  // image keeps hull points where it may be); commands take at least 1.
  int min_views = 3;
};

struct HullStats {
  double ms = 0;
  int64_t cells_visited = 0;  // octree cells classified
  int64_t projections = 0;  // cell corner and voxel centre projections
  std::vector<int> cameras_ignored;
  std::vector<std::string> notes;  // e.g. "camera 3: empty silhouette, ignored"
};

// Whether points lie inside one camera's silhouette by `test` (true where the camera does not see
// them: behind it, or beyond its image). The conservative test is the plain one on the silhouette
// dilated by a 2x2 box, indexed by the pixel whose centre is up and left of the point.
class SilhouetteProbe {
 public:
  SilhouetteProbe(const capture::Camera& camera, const Image8& mask, SilhouetteTest test = SilhouetteTest::kConservative);
  bool Inside(const Eigen::Vector3d& point) const;
  // Whether the camera sees the point (in front of it, inside its image) and on which side of the
  // silhouette it falls.
  enum class Sight { kUnseen, kOutside, kInside };
  Sight Test(const Eigen::Vector3d& point) const;
  // Image point of a world point (with lens distortion); false when it is behind the camera.
  bool Project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const;
  // The pixel a point at image position u falls in, for this test.
  int PixelOf(double u) const { return static_cast<int>(std::floor(conservative_ ? u : u + 0.5)); }
  // The image points are looked up in (the dilated silhouette when conservative).
  const Image8& mask() const { return conservative_ ? dilated_ : *mask_; }
  const capture::Camera& camera() const { return *camera_; }
  bool distorted() const { return distorted_; }
  // K [R | t]: the homogeneous image of a world point without lens distortion.
  const Eigen::Matrix<double, 3, 4>& projection() const { return P_; }

 private:
  const capture::Camera* camera_;
  bool conservative_;
  bool distorted_;
  Eigen::Matrix<double, 3, 4> P_;  // K [R | t]
  Image8 dilated_;  // conservative: max over the 2x2 box from (x, y) to (x+1, y+1)
  const Image8* mask_;  // the silhouette given (not owned)
};

// Inline (the carve's innermost loop tests every active camera at every voxel it reaches).
inline bool SilhouetteProbe::Project(const Eigen::Vector3d& p, Eigen::Vector2d* px) const {
  if (distorted_) return camera_->Project(p, px);
  const Eigen::Vector3d h = P_.leftCols<3>() * p + P_.col(3);
  if (!(h.z() > 0)) return false;
  *px = h.head<2>() / h.z();
  return true;
}

inline SilhouetteProbe::Sight SilhouetteProbe::Test(const Eigen::Vector3d& p) const {
  Eigen::Vector2d px;
  if (!Project(p, &px)) return Sight::kUnseen;
  const int x = PixelOf(px.x()), y = PixelOf(px.y());
  const Image8& m = mask();
  if (x < 0 || y < 0 || x >= m.width || y >= m.height) return Sight::kUnseen;
  return m.at(x, y) > 0 ? Sight::kInside : Sight::kOutside;
}

// The part of the cameras' common field of view above the floor: the box around the points at z >= 0
// that at least `min_views` of the cameras see (clamped to their number), sampled on a grid over
// the cameras' surroundings (their centres' box grown by its diagonal, at least 2 m, on every side;
// up to the highest camera plus that margin), grown by one sample. Throws Error when no point is
// seen by that many cameras.
HullVolume CommonFieldOfView(const std::vector<capture::Camera>& cameras, int min_views = 3);

// The box a capture's hulls are carved in: the volume capture.json names, else the common field of
// view of its rig's cameras (`from_field_of_view`, when given, says which).
HullVolume CaptureVolume(const capture::CaptureFolder& capture, int min_views, bool* from_field_of_view = nullptr);

// Octree carving. `masks[k]` is camera k's silhouette (0 / 255).
OccupancyGrid CarveHull(const std::vector<capture::Camera>& cameras, const std::vector<const Image8*>& masks, const HullOptions& options,
                        HullStats* stats = nullptr);
// The plain dense grid: every voxel centre tested (for comparison and tests).
OccupancyGrid CarveHullDense(const std::vector<capture::Camera>& cameras, const std::vector<const Image8*>& masks, const HullOptions& options,
                             HullStats* stats = nullptr);

// Surface voxels: occupied voxels with an empty 6-neighbour (outside the grid counts as empty).
struct SurfaceCloud {
  std::vector<Eigen::Vector3f> points;  // voxel centres
  std::vector<Eigen::Vector3f> normals;  // outward, from the occupancy gradient
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors;  // mean over the cameras that see the voxel
  std::vector<uint8_t> seen_by;  // how many cameras see it (0: no colour)
  std::vector<Eigen::Vector3i> voxels;  // grid indices
};

// Extracts the surface; with images, colours each voxel from the cameras that see it (visibility by
// a z-buffer of the surface per camera). With silhouettes, only silhouette pixels give colour (the
// nearest of the 3x3 around the projection): the hull overhangs the silhouette at its rim.
// `depth`, when given, receives SurfaceDepthMaps of the surface for `cameras`.
SurfaceCloud ExtractSurface(const OccupancyGrid& grid, const std::vector<capture::Camera>& cameras = {},
                            const std::vector<const Image8*>& colors = {}, int threads = 0, const std::vector<const Image8*>& masks = {},
                            std::vector<ImageF>* depth = nullptr);

// Mean of the surface voxels' centres (zero for none).
Eigen::Vector3d SurfaceCentroid(const SurfaceCloud& surface);

// Per-camera depth of the hull surface (camera z, metres; +inf where it is not seen), for
// visibility tests: a point is seen by camera k when its depth is within `tolerance` of this map.
std::vector<ImageF> SurfaceDepthMaps(const SurfaceCloud& surface, double voxel, const std::vector<capture::Camera>& cameras);

// Intersection over union of two grids of the same geometry.
double Iou(const OccupancyGrid& a, const OccupancyGrid& b);

}  // namespace mmt::hull
