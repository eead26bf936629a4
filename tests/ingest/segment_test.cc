// Silhouettes from backgrounds against the exact masks of a 2-D studio (tests/ingest/scene2d.h):
// the colour distance's shadow and noise tolerance, hysteresis, components, and each method.

#include <gtest/gtest.h>

#include "mmt/core/error.h"
#include "mmt/ingest/segment.h"
#include "scene2d.h"

namespace mmt {
namespace {

Image8 Uniform(int w, int h, uint8_t r, uint8_t g, uint8_t b) {
  Image8 im(w, h, 3);
  for (int p = 0; p < w * h; ++p) im.data[3 * p] = r, im.data[3 * p + 1] = g, im.data[3 * p + 2] = b;
  return im;
}

TEST(ColorDistance, ShadowsAndNoiseAreBackgroundAnotherColourIsNot) {
  const ingest::ColorDistanceOptions o;
  const Image8 bg = Uniform(1, 1, 120, 140, 90);
  // A shadow at 55 % keeps the chromaticity: far below the low threshold.
  EXPECT_LT(ingest::ColorDistance(Uniform(1, 1, 66, 77, 50), bg, o).data[0], o.low);
  // Noise of two sigma on each channel.
  EXPECT_LT(ingest::ColorDistance(Uniform(1, 1, 125, 135, 95), bg, o).data[0], o.low);
  // A red shirt: far above the high one.
  EXPECT_GT(ingest::ColorDistance(Uniform(1, 1, 200, 60, 90), bg, o).data[0], o.high);
  // Darker than any shadow, same colour (a dark grey coat on a grey wall): foreground by brightness.
  EXPECT_GT(ingest::ColorDistance(Uniform(1, 1, 24, 28, 18), bg, o).data[0], o.high);
  // Sizes must match.
  EXPECT_THROW(ingest::ColorDistance(Uniform(2, 1, 0, 0, 0), bg, o), Error);
}

TEST(Hysteresis, WeakPixelsStayOnlyWhenConnectedToStrongOnes) {
  ImageF d(10, 1, 1, 0.0f);
  d.data = {0, 4, 4, 9, 4, 0, 4, 4, 0, 0};  // low 3.5, high 7
  const Image8 m = ingest::Hysteresis(d, 3.5, 7.0);
  const std::vector<uint8_t> want = {0, 255, 255, 255, 255, 0, 0, 0, 0, 0};
  EXPECT_EQ(m.data, want);
}

TEST(CleanMask, KeepsTheLargestComponentsAndDropsSpecks) {
  Image8 m(64, 48, 1, 0);
  for (int y = 10; y < 30; ++y)
    for (int x = 5; x < 25; ++x) m.at(x, y) = 255;  // 400 px
  for (int y = 10; y < 22; ++y)
    for (int x = 40; x < 52; ++x) m.at(x, y) = 255;  // 144 px: 36 % of the largest, kept
  m.at(60, 40) = 255;  // a speck
  ingest::SegmentOptions o;
  o.open_px = 0;
  o.close_px = 0;
  const Image8 c = ingest::CleanMask(m, o);
  EXPECT_EQ(c.at(10, 15), 255);
  EXPECT_EQ(c.at(45, 15), 255);
  EXPECT_EQ(c.at(60, 40), 0);
  o.max_components = 1;
  EXPECT_EQ(ingest::CleanMask(m, o).at(45, 15), 0);
  // A region of interest cuts what lies outside it.
  Image8 roi(64, 48, 1, 0);
  for (int y = 0; y < 48; ++y)
    for (int x = 32; x < 64; ++x) roi.at(x, y) = 255;
  o.max_components = 2;
  const Image8 r = ingest::CleanMask(m, o, &roi);
  EXPECT_EQ(r.at(10, 15), 0);
  EXPECT_EQ(r.at(45, 15), 255);
}

// Every method against the exact masks of a moving subject with a shadow, on a textured
// background with noise of 2 levels: the clean plate within 0.97 IoU, the learned models close.
TEST(SegmentMethods, MatchTheExactMaskOfAMovingSubjectWithItsShadow) {
  const testing::Scene2d scene(40);
  const Image8 plate = scene.Background();
  std::vector<Image8> frames;
  for (int i = 0; i < 40; ++i) frames.push_back(scene.Frame(i));
  ingest::SegmentOptions o;
  double clean = 0, median = 0, mog2 = 0;
  std::vector<const Image8*> ptrs;
  for (const auto& f : frames) ptrs.push_back(&f);
  const Image8 bg = ingest::MedianBackground(ptrs);
  ingest::LearnedBackground model(ingest::SegmentMethod::kMog2, 40, o);
  for (const auto& f : frames) model.Learn(f);
  for (int i = 0; i < 40; ++i) {
    const Image8 truth = scene.TrueMask(i);
    clean += ingest::MaskIou(ingest::SegmentAgainst(frames[i], plate, o), truth) / 40;
    median += ingest::MaskIou(ingest::SegmentAgainst(frames[i], bg, o), truth) / 40;
    mog2 += ingest::MaskIou(model.Classify(frames[i]), truth) / 40;
  }
  // Measured: 0.9999, 0.9996 and 0.809 (MOG2 learns the disc's colour where it passes often).
  EXPECT_GT(clean, 0.97);
  EXPECT_GT(median, 0.95);
  EXPECT_GT(mog2, 0.75);
  // Without the shadow's tolerance (a plain threshold on the brightness too), the shadow joins the mask.
  ingest::SegmentOptions strict = o;
  strict.distance.shadow_min = 0.99;
  double with_shadow = 0;
  for (int i = 0; i < 40; ++i) with_shadow += ingest::MaskIou(ingest::SegmentAgainst(frames[i], plate, strict), scene.TrueMask(i)) / 40;
  EXPECT_LT(with_shadow, clean - 0.1);  // measured 0.545
}

TEST(SegmentMethods, ParseNamesTheMethodsThereAre) {
  EXPECT_EQ(ingest::ParseSegmentMethod("knn"), ingest::SegmentMethod::kKnn);
  try {
    ingest::ParseSegmentMethod("grabcut");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("clean_plate, median, mog2 or knn"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--method"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mmt
