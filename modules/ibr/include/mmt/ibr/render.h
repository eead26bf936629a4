#pragma once
// Image-based rendering of an articulated subject from J x K source images (the paper's section 5,
// docs/rendering.md). Per target pixel:
//   1. the item buffer: the face the virtual camera's ray meets first (a CPU z-buffer of face IDs
//      of the mesh skinned into the target pose) and the ray's point P on it, with its barycentric
//      coordinates a (perspective-correct, from the rasteriser);
//   2. P_1 = sum a^i V_1^i in the reference frame (eq. 1-3: the stretch compensation, computed with
//      the barycentrics, never the 3x3 vertex-matrix inverse, singular when a face's plane holds
//      the origin), and P_j = sum a^i V_j^i in every source frame j (the face skinned there);
//   3. P_j projected into camera k of frame j, visible when its depth is within a tolerance of
//      that source view's depth map (one per source camera and frame, made once);
//   4. weights 1 / (1 - cos theta) with theta the angle at P_1 between the virtual camera and
//      source camera k of frame j, both moved into the reference frame with part Z's motion
//      (eq. 4); the n largest weights' colours averaged (weighted).
// Pixels no source sees are holes, filled from filled neighbours of the same part only. A planar
// shadow on the floor (z = 0) and a background complete the frame.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/capture/rig.h"
#include "mmt/core/image.h"
#include "mmt/core/rigid.h"
#include "mmt/raster/mesh.h"
#include "mmt/raster/skinned_mesh.h"

namespace mmt::ibr {

// world_from_rest of every part: a pose of the model (body::WorldFromParts), or a rigid motion of
// the whole subject (the turntable).
using PartTransforms = raster::PartTransforms;

// The source images: frames j = 0..J-1 (frame 0 is the reference frame) of K cameras, with the
// subject's part transforms in each.
struct SourceSet {
  capture::Rig rig;
  std::vector<PartTransforms> frames;
  std::vector<std::vector<Image8>> images;  // [j][k], RGB
  int num_frames() const { return static_cast<int>(frames.size()); }
  int num_cameras() const { return static_cast<int>(rig.cameras.size()); }
};

enum class Weighting {
  kPaper,  // 1 / (1 - cos theta), the n largest
  kUlr,  // Unstructured Lumigraph Rendering: the n smallest angles, w = (1 - theta / theta_(n+1)) / theta
};
const char* WeightingName(Weighting w);  // "paper", "ulr"
Weighting ParseWeighting(const std::string& name);

struct RenderOptions {
  int n = 5;  // source pixels averaged per target pixel
  Weighting weighting = Weighting::kPaper;
  double depth_tolerance_m = 0.01;  // a source point is visible when within this of the depth map
  bool fill_holes = true;
  bool shadows = true;
  Eigen::Vector3d light_direction = Eigen::Vector3d(0.3, 0.2, -1.0);  // towards the floor
  double shadow_darkening = 0.55;  // background multiplied by this under the shadow
  Eigen::Vector3d background = Eigen::Vector3d(0.55, 0.55, 0.58);  // RGB in [0, 1] when no image
  const Image8* background_image = nullptr;  // RGB of the target camera's size, or null
  int threads = 0;  // 0: every core
  // Fast renderer only: the rasteriser's four anti-aliasing samples of each body pixel, averaged as
  // the true images are. Each sample blends the pixel centre's n sources with their weights (steps
  // 2 and 3 at the sample's point; steps 2-4 of its own only when none of them sees it): about
  // twice the frame's time.
  bool supersample = false;
  // The silhouette as the target camera's sensor sees it (synth::Sensor's area model): pixels at
  // the body's edge blend body and background by the body's coverage under the pixel's box
  // convolved with a Gaussian point spread of psf_sigma_px (0: the box alone), on the
  // rasteriser's five samples of each pixel around. Off: every pixel wholly body or background.
  // Not with supersample, whose samples blend the edge already.
  bool antialias_edges = true;
  // Step 3 takes the sources that see the point with the 3 x 3 pixels around it all on the same
  // surface (a pixel inside their own silhouette, where a real camera's pixels hold little of the
  // background) before any at the edge: those only when no source sees it clear.
  bool avoid_source_edges = true;
  double psf_sigma_px = 0.5;

  // Throws mmt::Error naming the first setting out of its range (n at least 1, ...): called
  // before a job writes anything.
  void Check() const;
};

struct StepTimes {
  double ms_step1 = 0, ms_step2 = 0, ms_step3 = 0, ms_step4 = 0;  // steps 2-4 interleaved per pixel: apportioned by sampling
  double ms_holes = 0, ms_shadow = 0, ms_total = 0;
};

struct RenderedFrame {
  Image8 color;  // RGB
  Image8 body;  // 255 where the mesh covers the pixel centre
  Image8 hole;  // 255 where no source image saw the point (before filling)
  Image8 part;  // part + 1 on the body, 0 off it
  std::vector<int32_t> provenance;  // per pixel: source j * K + k of the largest weight, -1 none
  int hole_pixels = 0, body_pixels = 0;
};

class Renderer {
 public:
  // Skins the mesh into every source frame and rasterises each source view's depth map once. It
  // keeps references to the mesh and the sources, which must outlive it: temporaries are refused.
  Renderer(const raster::SkinnedMesh& mesh, const SourceSet& sources, const RenderOptions& options);
  Renderer(raster::SkinnedMesh&&, const SourceSet&, const RenderOptions&) = delete;
  Renderer(const raster::SkinnedMesh&, SourceSet&&, const RenderOptions&) = delete;

  // The fast renderer: both cores over rows, sources ordered by weight per pixel and tested for
  // visibility only until n are found.
  RenderedFrame Render(const capture::Camera& camera, const PartTransforms& target, StepTimes* times = nullptr) const;

  // The straightforward per-pixel implementation of the paper's algorithm: one thread, every
  // pixel's every source projected and depth-tested, then sorted; the depth maps made again for
  // the frame as the paper does. The fast renderer is checked against it.
  RenderedFrame RenderReference(const capture::Camera& camera, const PartTransforms& target, StepTimes* times = nullptr) const;

  // Baseline (b) of the paper's figure 5: the mesh texture-mapped from the reference frame only,
  // each face from the one reference camera that sees it most frontally (its centroid visible in
  // that view's depth map); faces no reference camera sees are white (the figure's patches), holes
  // are not filled.
  RenderedFrame RenderTextured(const capture::Camera& camera, const PartTransforms& target) const;

  // The colour of a point of the reference frame (frame 0) from the most frontal reference view
  // (by `normal`) that sees it within `tol` of its depth map; false when none does.
  bool ReferenceColor(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double tol, Eigen::Vector3f* color) const;
  const std::vector<Eigen::Vector3f>& reference_vertices() const { return source_vertices_[0]; }

  const RenderOptions& options() const { return options_; }
  double ms_setup() const { return ms_setup_; }

 private:
  struct Depth {
    // Camera z at pixel centres, +inf where empty; negated where the 3 x 3 pixels around all lie
    // on the silhouette (MarkInside, render.cc).
    std::vector<float> z;
    int width = 0, height = 0;
  };
  const raster::SkinnedMesh& mesh_;
  const SourceSet& sources_;
  RenderOptions options_;
  std::vector<std::vector<Eigen::Vector3f>> source_vertices_;  // [j]
  std::vector<std::vector<Depth>> depth_;  // [j][k]
  std::vector<int> texture_camera_;  // per face: the reference camera, -1 none
  std::vector<Eigen::Vector3f> face_normal_;  // per face in the reference frame, unnormalised
  double ms_setup_ = 0;
  static Depth DepthMap(const capture::Camera& camera, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces);
};

// Baseline (a) of figure 5: a triangle mesh with one colour per face (a coloured voxel model's
// exposed faces, posed), z-buffered from the camera over the background of `options`.
RenderedFrame RenderFlat(const capture::Camera& camera, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces,
                         const std::vector<Eigen::Matrix<uint8_t, 3, 1>>& face_colors, const RenderOptions& options);

// The source images' reconstruction kernel: the six weights of Lanczos-3, sinc(t) sinc(t / 3), at
// taps t = m - f (m = -2..3, k[m + 2]) for a fraction f in [0, 1), normalised to sum to one.
void LanczosWeights(double f, double* k);

// Weight of a source seen at angle cos_theta from the virtual camera (paper): 1 / (1 - cos theta),
// finite for cos theta = 1 (1 - cos theta held at >= 1e-9).
double PaperWeight(double cos_theta);

}  // namespace mmt::ibr
