// The image-based renderer against exact images of the small textured two-part subject of
// support/ibr_world.h. Tolerances per test.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../support/ibr_world.h"
#include "mmt/capture/camera.h"
#include "mmt/eval/image_metrics.h"
#include "mmt/ibr/render.h"
#include "mmt/raster/rasterizer.h"

namespace mmt {
namespace {

using testing::Albedo;
using testing::AreaImage;
using testing::MakeWorld;
using testing::Novel;
using testing::TrueImage;
using testing::Turn;
using testing::Uniform;
using testing::World;

// A novel viewpoint between the cameras, the subject turned as in no source frame: inside the true
// mask the render is within 24 dB PSNR of the truth (the sources are 160 x 120 point samples of a
// striped albedo, resampled bilinearly), holes below 1 %, every body pixel has a provenance.
// The kernel against its definition: sinc(t) sinc(t / 3) at t = m - f, normalised; the pixel
// itself at f = 0, mirror images at f and 1 - f.
TEST(Ibr, LanczosWeightsAreTheKernel) {
  auto sinc = [](double x) { return std::abs(x) < 1e-12 ? 1.0 : std::sin(M_PI * x) / (M_PI * x); };
  for (double f : {0.0, 1e-6, 0.1, 0.25, 0.5, 0.7, 0.999}) {
    double k[6], want[6], sum = 0;
    ibr::LanczosWeights(f, k);
    for (int i = 0; i < 6; ++i) sum += want[i] = sinc(i - 2 - f) * sinc((i - 2 - f) / 3);
    double total = 0;
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(k[i], want[i] / sum, 1e-12) << "f " << f << " tap " << i;
      total += k[i];
    }
    EXPECT_NEAR(total, 1.0, 1e-12);
    if (f > 0) {
      double mirror[6];
      ibr::LanczosWeights(1 - f, mirror);
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(k[i], mirror[5 - i], 1e-9) << "f " << f << " tap " << i;  // L(m - f) = L((1 - m) - (1 - f))
    }
  }
  double k[6];
  ibr::LanczosWeights(0.0, k);
  EXPECT_EQ(k[2], 1.0);
}

TEST(Ibr, NovelViewMatchesTheTruth) {
  const World w = MakeWorld(12, 8);
  ibr::RenderOptions o;
  o.shadows = false;
  const ibr::Renderer r(w.mesh, w.sources, o);
  const capture::Camera cam = Novel(w, -70, 1.25);  // below the torso's top, which no source sees
  const ibr::PartTransforms pose = Uniform(Turn(0.33, w.offset));
  ibr::StepTimes t;
  const ibr::RenderedFrame f = r.Render(cam, pose, &t);
  Image8 truth, mask;
  TrueImage(w, cam, pose, &truth, &mask);
  const double psnr = eval::MaskedPsnr(f.color, truth, mask);
  EXPECT_GT(psnr, 24.0);
  EXPECT_LT(static_cast<double>(f.hole_pixels) / f.body_pixels, 0.01);
  for (int p = 0; p < cam.width * cam.height; ++p)
    if (f.body.data[p] && !f.hole.data[p]) ASSERT_GE(f.provenance[p], 0);
  EXPECT_GT(t.ms_step1 + t.ms_step2 + t.ms_step3 + t.ms_step4, 0.0);
  // Supersampled: the same body and holes (the centre sample decides them), still close to the
  // truth (these true images are point samples, so no gain is expected here, and the samples'
  // averaging may cost a little), whether the four samples reuse the centre's sources or not.
  o.supersample = true;
  const ibr::Renderer rs(w.mesh, w.sources, o);
  const ibr::RenderedFrame fs = rs.Render(cam, pose);
  EXPECT_EQ(fs.body.data, f.body.data);
  EXPECT_EQ(fs.hole.data, f.hole.data);
  const double psnr_super = eval::MaskedPsnr(fs.color, truth, mask);
  EXPECT_GT(psnr_super, psnr - 1.0);
}

// Sources and truth from a camera that integrates over each pixel's area (a box sensor, 4 x 4
// sub-pixels): the silhouette's pixels hold the background's colour in part. The renderer's edge
// options (the silhouette through the same box, psf_sigma_px 0; sources clear of their own edge)
// bring the render closer to the truth than the paper's blend at the silhouette's band, change
// nothing three pixels inside it, and leave the body as it was. Measured: 37.97 dB against 34.38
// (band 34.96 against 31.34, inside 53.89 both).
TEST(Ibr, EdgeOptionsFollowAnAreaSensor) {
  const World w = MakeWorld(12, 8, Eigen::Vector3d::Zero(), 360.0, 4);
  const capture::Camera cam = Novel(w, -70, 1.25);
  const ibr::PartTransforms pose = Uniform(Turn(0.33, w.offset));
  Image8 truth, mask;
  AreaImage(w, cam, pose, 4, &truth, &mask);
  // Inside: the mask eroded by 3 pixels (beyond the edge options' reach); the band: the rest of it.
  Image8 inner = mask, band = mask;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      bool all = true;
      for (int dy = -3; dy <= 3; ++dy)
        for (int dx = -3; dx <= 3; ++dx) {
          const int xx = std::clamp(x + dx, 0, mask.width - 1), yy = std::clamp(y + dy, 0, mask.height - 1);
          all = all && mask.data[yy * mask.width + xx];
        }
      const int p = y * mask.width + x;
      inner.data[p] = all ? 255 : 0;
      band.data[p] = mask.data[p] && !all ? 255 : 0;
    }
  ibr::RenderOptions edges;
  edges.shadows = false;
  edges.psf_sigma_px = 0;
  ibr::RenderOptions paper = edges;
  paper.antialias_edges = false;
  paper.avoid_source_edges = false;
  const ibr::RenderedFrame a = ibr::Renderer(w.mesh, w.sources, edges).Render(cam, pose);
  const ibr::RenderedFrame b = ibr::Renderer(w.mesh, w.sources, paper).Render(cam, pose);
  const double all_a = eval::MaskedPsnr(a.color, truth, mask), all_b = eval::MaskedPsnr(b.color, truth, mask);
  const double band_a = eval::MaskedPsnr(a.color, truth, band), band_b = eval::MaskedPsnr(b.color, truth, band);
  const double in_a = eval::MaskedPsnr(a.color, truth, inner), in_b = eval::MaskedPsnr(b.color, truth, inner);
  std::printf("edge options %.2f dB (band %.2f, inside %.2f), paper %.2f dB (band %.2f, inside %.2f)\n", all_a, band_a, in_a, all_b, band_b, in_b);
  EXPECT_GT(all_a, all_b + 1.0);
  EXPECT_GT(band_a, band_b + 2.0);
  EXPECT_NEAR(in_a, in_b, 0.1);
  EXPECT_EQ(a.body.data, b.body.data);
  // The fast renderer and the reference agree with the options on too.
  const ibr::RenderedFrame ref = ibr::Renderer(w.mesh, w.sources, edges).RenderReference(cam, pose);
  int worst = 0;
  for (size_t i = 0; i < a.color.data.size(); ++i) worst = std::max(worst, std::abs(a.color.data[i] - ref.color.data[i]));
  EXPECT_LE(worst, 1);
}

// The fast renderer and the straightforward reference give the same image: every pixel within one
// grey level, the same holes and, but for ties, the same provenance - for the paper's weights and
// for ULR's.
TEST(Ibr, FastRendererMatchesTheReference) {
  const World w = MakeWorld(6, 6);
  for (ibr::Weighting weighting : {ibr::Weighting::kPaper, ibr::Weighting::kUlr}) {
    SCOPED_TRACE(ibr::WeightingName(weighting));
    ibr::RenderOptions o;
    o.weighting = weighting;
    o.n = 3;
    const ibr::Renderer r(w.mesh, w.sources, o);
    const capture::Camera cam = Novel(w, -40, 1.4);
    const ibr::PartTransforms pose = Uniform(Turn(-0.5, w.offset));
    const ibr::RenderedFrame a = r.Render(cam, pose), b = r.RenderReference(cam, pose);
    int worst = 0, same_provenance = 0, body = 0;
    for (size_t i = 0; i < a.color.data.size(); ++i) worst = std::max(worst, std::abs(a.color.data[i] - b.color.data[i]));
    for (size_t p = 0; p < a.provenance.size(); ++p) {
      if (!a.body.data[p]) continue;
      ++body;
      same_provenance += a.provenance[p] == b.provenance[p];
    }
    EXPECT_LE(worst, 1);
    EXPECT_EQ(a.hole.data, b.hole.data);
    EXPECT_EQ(a.body.data, b.body.data);
    EXPECT_GE(same_provenance, body * 0.999);
  }
}

// The virtual camera exactly at source camera 0 with the subject in the reference pose: cos theta
// is 1 for that source, its weight stays finite, and the paper's blend (neither of the edge options
// beyond it) reproduces that source image (PSNR > 40 dB inside the mask).
TEST(Ibr, VirtualCameraAtASourceCamera) {
  const World w = MakeWorld(4, 8);
  EXPECT_TRUE(std::isfinite(ibr::PaperWeight(1.0)));
  EXPECT_GT(ibr::PaperWeight(1.0), 1e8);
  ibr::RenderOptions o;
  o.shadows = false;
  o.antialias_edges = false;
  o.avoid_source_edges = false;
  const ibr::Renderer r(w.mesh, w.sources, o);
  const capture::Camera& cam = w.sources.rig.cameras[0];
  const ibr::RenderedFrame f = r.Render(cam, w.sources.frames[0]);
  Image8 truth, mask;
  TrueImage(w, cam, w.sources.frames[0], &truth, &mask);
  EXPECT_GT(eval::MaskedPsnr(f.color, truth, mask), 40.0);
  int from_self = 0;
  for (int p = 0; p < cam.width * cam.height; ++p) from_self += f.body.data[p] && f.provenance[p] == 0;
  EXPECT_GT(from_self, 0.95 * f.body_pixels);
}

// Faces whose planes pass through the origin (the box's corner at the origin: eq. 3's vertex
// matrix is singular for them) render like the others: within the same PSNR bound as elsewhere.
TEST(Ibr, FacePlaneThroughTheOrigin) {
  // Shift the world so the torso's corner sits at the origin.
  const World w = MakeWorld(8, 8, Eigen::Vector3d(0.15, 0.1, -0.7));
  int through_origin = 0;
  for (const auto& f : w.mesh.rest.faces) {
    const Eigen::Vector3d a = w.mesh.rest.vertices[f[0]].cast<double>(), b = w.mesh.rest.vertices[f[1]].cast<double>(),
                          c = w.mesh.rest.vertices[f[2]].cast<double>();
    through_origin += std::abs(a.dot((b - a).cross(c - a))) < 1e-12;
  }
  ASSERT_GT(through_origin, 10);
  ibr::RenderOptions o;
  o.shadows = false;
  const ibr::Renderer r(w.mesh, w.sources, o);
  const capture::Camera cam = Novel(w, -60, 1.0);
  const ibr::RenderedFrame f = r.Render(cam, w.sources.frames[0]);
  Image8 truth, mask;
  TrueImage(w, cam, w.sources.frames[0], &truth, &mask);
  EXPECT_GT(eval::MaskedPsnr(f.color, truth, mask), 24.0);
}

// Sources from a third of the ring only (the front and the +x side) and no turntable motion: the
// subject's back is seen by no source. Its pixels are holes, and filling takes their colour from
// their own part only: with the torso painted red and the arm blue in the sources, every filled
// hole of the arm is blue and every one of the torso red, where the two meet on the image too.
TEST(Ibr, HolesAreFilledFromTheirOwnPart) {
  World w = MakeWorld(1, 4, Eigen::Vector3d::Zero(), 120.0);
  // Repaint the sources: torso red, arm blue.
  for (int k = 0; k < 4; ++k) {
    const std::vector<Eigen::Vector3f> v = w.mesh.Posed(w.sources.frames[0]);
    raster::Rasterizer r;
    const capture::Camera& cam = w.sources.rig.cameras[k];
    r.Reset(cam.width, cam.height);
    r.Draw(cam, v, w.mesh.rest.faces);
    for (int p = 0; p < cam.width * cam.height; ++p) {
      const int f = r.Face(p, 0);
      if (f < 0) continue;
      const bool arm = w.mesh.face_part[f] == 2;
      w.sources.images[0][k].data[3 * p + 0] = arm ? 20 : 220;
      w.sources.images[0][k].data[3 * p + 2] = arm ? 220 : 20;
    }
  }
  ibr::RenderOptions o;
  o.shadows = false;
  o.antialias_edges = false;  // the silhouette's pixels blend with the background otherwise
  const ibr::Renderer r(w.mesh, w.sources, o);
  const capture::Camera cam = Novel(w, 40, 1.3);  // the back (unseen) beside the +x sides (seen)
  const ibr::RenderedFrame f = r.Render(cam, w.sources.frames[0]);
  ASSERT_GT(f.hole_pixels, 100);
  int arm_holes = 0, torso_holes = 0;
  for (int p = 0; p < cam.width * cam.height; ++p) {
    if (!f.hole.data[p]) continue;
    const bool arm = f.part.data[p] == 3;
    const int red = f.color.data[3 * p], blue = f.color.data[3 * p + 2];
    if (arm) {
      ++arm_holes;
      EXPECT_GT(blue, red + 100) << "arm hole at " << p;
    } else {
      ++torso_holes;
      EXPECT_GT(red, blue + 100) << "torso hole at " << p;
    }
  }
  EXPECT_GT(arm_holes, 10);
  EXPECT_GT(torso_holes, 10);
}

// The same subject, rig and view 1 km from the origin render the same image (within two grey
// levels on 99 % of the body) as at the origin.
TEST(Ibr, SubjectOneKilometreAway) {
  const Eigen::Vector3d far(1000.0, -300.0, 0.0);
  const World a = MakeWorld(6, 6), b = MakeWorld(6, 6, far);
  ibr::RenderOptions o;
  o.shadows = false;
  const ibr::Renderer ra(a.mesh, a.sources, o), rb(b.mesh, b.sources, o);
  const ibr::RenderedFrame fa = ra.Render(Novel(a, -50, 1.4), Uniform(Turn(0.2, a.offset)));
  const ibr::RenderedFrame fb = rb.Render(Novel(b, -50, 1.4), Uniform(Turn(0.2, b.offset)));
  int body = 0, close = 0;
  for (int p = 0; p < fa.color.width * fa.color.height; ++p) {
    if (!fa.body.data[p]) continue;
    ++body;
    bool ok = fb.body.data[p] != 0;
    for (int c = 0; c < 3 && ok; ++c) ok = std::abs(fa.color.data[3 * p + c] - fb.color.data[3 * p + c]) <= 2;
    close += ok;
  }
  ASSERT_GT(body, 500);
  EXPECT_GE(close, 0.99 * body);
}

// A virtual camera grazing the torso's side (its view direction within a degree of the face
// planes): finite colours, no pixel off the body marked as body, and the render still close to
// the truth where it sees the body.
TEST(Ibr, GrazingFaces) {
  const World w = MakeWorld(8, 8);
  ibr::RenderOptions o;
  o.shadows = false;
  const ibr::Renderer r(w.mesh, w.sources, o);
  capture::Camera cam = w.sources.rig.cameras[0];
  // Along the torso's front face (y = -0.1), 0.5 degrees off it.
  const double a = 0.5 * M_PI / 180.0;
  cam.cam_from_world = capture::LookAt(Eigen::Vector3d(-2.5, -0.1 - 2.5 * std::tan(a), 1.0), Eigen::Vector3d(0, -0.1, 1.0));
  const ibr::RenderedFrame f = r.Render(cam, w.sources.frames[0]);
  Image8 truth, mask;
  TrueImage(w, cam, w.sources.frames[0], &truth, &mask);
  EXPECT_EQ(f.body.data, mask.data);
  EXPECT_GT(eval::MaskedPsnr(f.color, truth, mask), 20.0);
}

// One source camera whose colour gain differs from the others' (the effects scene's
// color_imbalance: gain 1.25 on camera 2, clamped at 255): the render stays finite with the same
// body and holes, the pixels camera 2 feeds most are brighter, by less than the gain (it is one of
// n = 5 in the blend), and the whole stays within 6 dB of the render from balanced sources.
// Measured: 30.67 dB against 34.69: beside camera 2, the paper's 1 / (1 - cos theta) gives it
// most of the weight, so its gain shows nearly whole (the renderer does not balance the sources'
// colours).
TEST(Ibr, ASourceWhoseGainDiffers) {
  const World w = MakeWorld(8, 8);
  World g = w;
  for (auto& frame : g.sources.images)
    for (uint8_t& v : frame[2].data) v = static_cast<uint8_t>(std::min(255.0, std::round(1.25 * v)));
  ibr::RenderOptions o;
  o.shadows = false;
  const capture::Camera cam = Novel(w, 5, 1.25);  // camera 2 sits at azimuth 0
  const ibr::PartTransforms pose = Uniform(Turn(0.2, w.offset));
  const ibr::RenderedFrame a = ibr::Renderer(w.mesh, w.sources, o).Render(cam, pose);
  const ibr::RenderedFrame b = ibr::Renderer(g.mesh, g.sources, o).Render(cam, pose);
  EXPECT_EQ(a.body.data, b.body.data);
  EXPECT_EQ(a.hole.data, b.hole.data);
  Image8 truth, mask;
  TrueImage(w, cam, pose, &truth, &mask);
  const double balanced = eval::MaskedPsnr(a.color, truth, mask), imbalanced = eval::MaskedPsnr(b.color, truth, mask);
  std::printf("balanced %.2f dB, camera 2 at gain 1.25 %.2f dB\n", balanced, imbalanced);
  EXPECT_TRUE(std::isfinite(imbalanced));
  EXPECT_LT(imbalanced, balanced);
  EXPECT_GT(imbalanced, balanced - 6.0);
  // Where camera 2 is the best source the render is brighter by the gain's share of the blend.
  double sum_a = 0, sum_b = 0;
  int fed = 0;
  const int K = w.sources.num_cameras();
  for (size_t p = 0; p < a.provenance.size(); ++p) {
    if (!a.body.data[p] || a.provenance[p] < 0 || a.provenance[p] % K != 2) continue;
    ++fed;
    for (int c = 0; c < 3; ++c) sum_a += a.color.data[3 * p + c], sum_b += b.color.data[3 * p + c];
  }
  ASSERT_GT(fed, 100);
  EXPECT_GT(sum_b / sum_a, 1.02);
  EXPECT_LT(sum_b / sum_a, 1.25);
}

}  // namespace
}  // namespace mmt
