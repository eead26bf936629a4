#pragma once
// What each fuzz harness does with one input, shared by the libFuzzer entry points (fuzz_*.cc)
// and the regression test that replays every input a fuzzer once crashed on (regressions_test.cc).
// Bad input must end in mmt::Error (one clear line), never a crash, a hang or undefined behaviour.
// Each returns whether the input was read (false: refused with mmt::Error).

#include <string>
#include <string_view>

#include "mmt/body/model_io.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/png.h"
#include "mmt/capture/rig.h"
#include "mmt/core/error.h"
#include "mmt/core/report.h"
#include "mmt/hull/visual_hull.h"
#include "mmt/motion/asf_amc.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/retarget.h"
#include "mmt/raster/mesh_io.h"
#include "mmt/synth/scene.h"

namespace mmt::fuzz {

// The BVH reader, then retargeting what it read onto the default subject.
inline bool Bvh(std::string_view in) {
  try {
    const motion::MotionClip clip = motion::ParseBvh(in, "fuzz.bvh");
    if (clip.num_frames() <= 2000) motion::RetargetToModel(clip, body::DefaultBodyModel());
    return true;
  } catch (const Error&) {
    return false;  // refused with one clear line
  }
}

// The ASF, a NUL byte, then the AMC (no NUL: an empty AMC); what parses is retargeted.
inline bool AsfAmc(std::string_view in) {
  const size_t nul = in.find('\0');
  const std::string_view asf = in.substr(0, nul), amc = nul == std::string_view::npos ? std::string_view() : in.substr(nul + 1);
  try {
    const motion::MotionClip clip = motion::ParseAsfAmc(asf, "fuzz.asf", amc, "fuzz.amc");
    if (clip.num_frames() <= 2000) motion::RetargetToModel(clip, body::DefaultBodyModel());
    return true;
  } catch (const Error&) {
    return false;  // refused with one clear line
  }
}

// The rig YAML reader (OpenCV FileStorage's format, yaml-cpp underneath), then each camera's projection and ray.
inline bool Rig(std::string_view in) {
  try {
    const capture::Rig rig = capture::ParseRig(in, "fuzz.yaml");
    for (const auto& c : rig.cameras) {
      Eigen::Vector2d px;
      c.Project(Eigen::Vector3d(0.1, 0.2, 1.0), &px);
      c.RayThrough(Eigen::Vector2d(c.cx, c.cy));
    }
    return true;
  } catch (const Error&) {
    return false;  // refused with one clear line
  }
}

// The synthetic world's scene YAML reader (yaml-cpp underneath).
inline bool Scene(std::string_view in) {
  try {
    synth::ParseScene(std::string(in), "fuzz.yaml");
    return true;
  } catch (const Error&) {
    return false;  // refused with one clear line
  }
}

// The PLY reader (ASCII and binary little-endian); every face it returns must index a vertex.
inline bool Ply(std::string_view in) {
  try {
    raster::MeshAttributes a;
    const raster::TriangleMesh m = raster::ParsePly(in, "fuzz.ply", &a);
    for (const auto& f : m.faces)
      for (int k = 0; k < 3; ++k)
        if (f[k] < 0 || f[k] >= static_cast<int>(m.vertices.size())) __builtin_trap();
    return true;
  } catch (const Error&) {
    return false;  // refused with one clear line
  }
}

// The body model reader (model.yaml), then forward kinematics of the rest pose.
inline bool ModelYaml(std::string_view in) {
  try {
    const body::BodyModel m = body::ParseBodyModel(std::string(in), "fuzz.yaml");
    body::SitePositions(m, body::RestPose(m));
    return true;
  } catch (const Error&) {
    return false;  // refused with one clear line
  }
}

// capture.json, what every stage reads of a capture folder besides its rig.
inline bool CaptureJson(std::string_view in) {
  try {
    capture::ParseCaptureInfo(in, "capture.json");
    return true;
  } catch (const Error&) {
    return false;  // refused with one clear line
  }
}

// A PNG silhouette as the hull reads it: decoded and thresholded, then (up to 256 pixels a side) one
// camera looking at it carves a coarse hull, which refuses masks without a silhouette.
inline bool PngMask(std::string_view in) {
  try {
    const Image8 mask = capture::DecodeMaskPng(in, "mask.png");
    if (mask.width <= 256 && mask.height <= 256) {
      capture::Camera cam;
      cam.width = mask.width;
      cam.height = mask.height;
      cam.fx = cam.fy = mask.width;
      cam.cx = 0.5 * (mask.width - 1);
      cam.cy = 0.5 * (mask.height - 1);
      cam.cam_from_world = capture::LookAt(Eigen::Vector3d(0, -3, 1), Eigen::Vector3d(0, 0, 1));
      hull::HullOptions o;
      o.voxel_m = 0.1;
      o.threads = 1;
      hull::CarveHull({cam}, {&mask}, o);
    }
    return true;
  } catch (const Error&) {
    return false;  // refused with one clear line
  }
}

// The bench record mmt view reads back (render.json, transfer.json).
inline bool Report(std::string_view in) {
  try {
    const BenchReport r = ParseReport(in, "render.json");
    r.Metric("frames");
    r.ConfigText("model");
    return true;
  } catch (const Error&) {
    return false;  // refused with one clear line
  }
}

}  // namespace mmt::fuzz
