#pragma once
// Silhouettes from real backgrounds: the subject's mask in each image of a capture, from a clean
// plate (the studio without the subject) or from a background learned over the sequence.
//
// Colour distance (Horprasert, Harwood and Davis 1999): an image pixel I is compared with its
// background B by its brightness distortion a = (I . B) / (B . B), the scale of B closest to I, and
// its chromaticity distortion c = |I - a B|, how far I lies from B's colour at any brightness. A
// shadow or a brighter light changes a and keeps c; the subject changes c (or a far beyond what a
// shadow does). Both are measured in units of the sensor's noise: c against sigma sqrt(2) (noise
// orthogonal to B, plus a share of |B| for gain changes), a's change against sigma / |B|. A
// pixel whose difference from B lies within the noise is background, whatever its ratios.
// Foreground is decided with two thresholds (hysteresis): pixels above the high one, and those
// above the low one connected to them. Then morphology (an opening against specks, a closing of
// small gaps) and the largest connected components, parts a few pixels apart taken as one.

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "mmt/core/image.h"

namespace mmt::ingest {

enum class SegmentMethod { kCleanPlate, kMedian, kMog2, kKnn };

struct SegmentMethodInfo {
  SegmentMethod method;
  std::string_view name;  // as --method takes it
  std::string_view description;  // one line
};
// Every method, in the order help texts list them.
const std::vector<SegmentMethodInfo>& SegmentMethods();
// Throws InputError naming `option` and listing the methods when `name` is none of them.
SegmentMethod ParseSegmentMethod(std::string_view name, const std::string& option = "--method");
std::string_view SegmentMethodName(SegmentMethod method);
// "clean_plate, median, mog2 or knn"
std::string SegmentMethodList();

struct ColorDistanceOptions {
  double noise_sigma = 2.5;  // the sensor's noise, levels of 255 per channel (sigma)
  double gain_share = 0.005;  // the chromaticity's tolerance grows by this share of |B| (gain, compression)
  double low = 2.0, high = 7.0;  // hysteresis thresholds on the distance, in noise units
  double shadow_min = 0.45;  // a pixel as dark as this share of its background, same colour: a shadow
  double highlight_max = 1.05;  // ... as bright as this share: more light, still background
};

struct SegmentOptions {
  SegmentMethod method = SegmentMethod::kCleanPlate;
  ColorDistanceOptions distance;
  // Radii of the opening and the closing, pixels at 640 px of image width (scaled with it).
  double open_px = 0.0, close_px = 1.0;
  // Holes of a kept component under this share of the image's area are filled (0: none). A
  // subject's true holes (between an arm and the torso) are larger than the ones a shirt matching
  // the wall leaves; real footage with compression noise wants about 0.002.
  double fill_holes_share = 0.0;
  // The largest connected components kept: at most this many, each at least `min_component_share`
  // of the largest's area (a person is one component; a second one beside it is kept when large).
  // Parts closer than `group_px` (at 640 px of width) are one component, once the specks (parts
  // under `speck_share` of the image's area) are gone.
  double group_px = 6.0;
  double speck_share = 2e-4;
  int max_components = 2;
  double min_component_share = 0.15;
  int median_frames = 41;  // median: frames sampled evenly over the sequence
  double learned_threshold = 16;  // mog2: squared Mahalanobis distance; knn: squared distance (OpenCV's)
};

// The distance of every pixel of `image` from `background` (RGB, same size), in noise units.
ImageF ColorDistance(const Image8& image, const Image8& background, const ColorDistanceOptions& options);
// Hysteresis on a distance image: pixels above `high`, and those above `low` 8-connected to them.
Image8 Hysteresis(const ImageF& distance, double low, double high);
// Opening, closing and the largest components, by `options`; outside `roi` (0 there, when given) is
// background.
Image8 CleanMask(const Image8& mask, const SegmentOptions& options, const Image8* roi = nullptr);
// The mask of `image` against a background image: distance, hysteresis, CleanMask.
Image8 SegmentAgainst(const Image8& image, const Image8& background, const SegmentOptions& options, const Image8* roi = nullptr);
// Per-pixel, per-channel median of the frames (RGB, one size).
Image8 MedianBackground(const std::vector<const Image8*>& frames, int threads = 0);

// The learned models of OpenCV (MOG2, KNN), over one camera's frames: learned over every frame
// first (history: all of them), then each frame classified against the model learned (shadows it
// marks are background), then CleanMask.
class LearnedBackground {
 public:
  LearnedBackground(SegmentMethod method, int history, const SegmentOptions& options);
  ~LearnedBackground();
  void Learn(const Image8& rgb);
  Image8 Classify(const Image8& rgb, const Image8* roi = nullptr);

 private:
  struct Impl;
  Impl* impl_;
};

// `count` of `frames` frame indices spread evenly, the first and the last among them (all of them
// when count >= frames).
std::vector<int> EvenlySpaced(int frames, int count);

// One camera's frames segmented by options.method: frame(i) gives frame i (RGB; the learned models
// read every frame twice, to learn and then to classify; the reference need only last until the
// next call), emit(i, mask) takes the masks of the first `classified` frames. `plate` is the clean
// plate (clean_plate only); `learned`, when given, is told of each frame a learned model has seen.
// The median and the learned models learn from all `frames`.
void SegmentCamera(int frames, int classified, const std::function<const Image8&(int)>& frame, const Image8* plate, const SegmentOptions& options,
                   const Image8* roi, const std::function<void(int, const Image8&)>& emit, const std::function<void()>& learned = {});

// A sequence of a capture folder segmented: every camera's masks (sequences/S/<cam>/mask/)
// rewritten, and sequences/S/segment.json with the method, its settings and per camera the mean
// share of the image that is foreground.
struct SegmentSequenceOptions {
  SegmentOptions segment;
  // Clean plates: <plates>/<camera>.png; default the capture's background/<sequence>/, else
  // background/turntable/ for a turntable sequence, else background/studio/.
  std::filesystem::path plates;
  // Where the subject may be, per camera: JSON {"<camera>": [[[x, y], ...], ...]} (polygons, pixels).
  std::filesystem::path roi;
  int threads = 0;
  bool progress = true;
};
struct SegmentSequenceResult {
  std::string method;
  int views = 0;
  double ms = 0;
  std::vector<std::string> cameras;
  std::vector<double> foreground_share;  // per camera, mean over frames
  std::vector<std::string> notes;
};
SegmentSequenceResult SegmentSequence(const std::filesystem::path& capture, const std::string& sequence, const SegmentSequenceOptions& options);

// The clean plates folder SegmentSequence reads for `sequence` when none is given (it may not exist).
std::filesystem::path DefaultPlatesDir(const std::filesystem::path& capture, const std::string& sequence);

// Per camera, the region of interest of a JSON file as above rasterised at the camera's size (255
// inside). Cameras it does not name get an empty image (no restriction). Throws InputError naming
// the file and the camera.
std::vector<Image8> ReadRoi(const std::filesystem::path& file, const std::vector<std::string>& cameras,
                            const std::vector<std::pair<int, int>>& sizes);

// Intersection over union of two masks (nonzero is foreground); 1 when both are empty.
double MaskIou(const Image8& a, const Image8& b);

}  // namespace mmt::ingest
