#include "mmt/synth/scene.h"

#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <set>

#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/synth/motions.h"
#include "source_dir.h"

namespace mmt::synth {
namespace {

class Reader {
 public:
  Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const YAML::Node& n, const std::string& field, const std::string& msg) const {
    const int line = n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
    ThrowInputError(file_, line, field, msg);
  }

  // Fails on keys other than `known`.
  void Keys(const YAML::Node& map, const std::string& field, const std::set<std::string>& known) const {
    if (!map.IsMap()) Fail(map, field, "must be a map");
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (!known.count(k)) {
        std::string list;
        for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
        Fail(kv.first, field.empty() ? k : field + "." + k, "unknown key (known: " + list + ")");
      }
    }
  }

  double Num(const YAML::Node& map, const std::string& key, const std::string& field, double def, double lo = -1e300, double hi = 1e300) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    const std::string f = field + "." + key;
    if (!n.IsScalar()) Fail(n, f, "must be a number");
    double v = 0;
    const NumberStatus st = ParseNumber(n.Scalar(), &v);
    if (st == NumberStatus::kNotFinite || n.Scalar() == ".nan" || n.Scalar() == ".inf") Fail(n, f, "not a finite number");
    if (st != NumberStatus::kOk) Fail(n, f, "must be a number, found '" + n.Scalar() + "'");
    if (v < lo || v > hi) Fail(n, f, "must be in [" + FormatDouble(lo) + ", " + FormatDouble(hi) + "], found " + n.Scalar());
    return v;
  }

  int Int(const YAML::Node& map, const std::string& key, const std::string& field, int def, int lo, int hi) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    const std::string f = field + "." + key;
    long long v = 0;
    if (!n.IsScalar() || !ParseInteger(n.Scalar(), &v)) Fail(n, f, "must be an integer");
    if (v < lo || v > hi) Fail(n, f, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(v);
  }

  bool Bool(const YAML::Node& map, const std::string& key, const std::string& field, bool def) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    if (!n.IsScalar() || (n.Scalar() != "true" && n.Scalar() != "false")) Fail(n, field + "." + key, "must be true or false");
    return n.Scalar() == "true";
  }

  std::string Str(const YAML::Node& map, const std::string& key, const std::string& field, const std::string& def) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    if (!n.IsScalar()) Fail(n, field + "." + key, "must be a string");
    return n.Scalar();
  }

  Eigen::Vector3d Vec3(const YAML::Node& map, const std::string& key, const std::string& field, const Eigen::Vector3d& def) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    const std::string f = field + "." + key;
    if (!n.IsSequence() || n.size() != 3) Fail(n, f, "must be a list of three numbers");
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) {
      double x = 0;
      if (!n[k].IsScalar() || ParseNumber(n[k].Scalar(), &x) != NumberStatus::kOk) Fail(n[k], f, "must be finite numbers");
      v[k] = x;
    }
    return v;
  }

 private:
  std::string file_;
};

const std::vector<std::string> kEffectNames = {"noise",    "silhouette", "color_imbalance", "calibration_error", "lens_distortion",
                                               "lighting", "background", "motion_blur",     "sync_jitter"};

}  // namespace

bool Effects::any() const { return !Names().empty(); }

std::vector<std::string> Effects::Names() const {
  std::vector<std::string> n;
  if (noise) n.push_back("noise");
  if (silhouette) n.push_back("silhouette");
  if (color_imbalance) n.push_back("color_imbalance");
  if (calibration_error) n.push_back("calibration_error");
  if (lens_distortion) n.push_back("lens_distortion");
  if (lighting) n.push_back("lighting");
  if (background) n.push_back("background");
  if (motion_blur) n.push_back("motion_blur");
  if (sync_jitter) n.push_back("sync_jitter");
  return n;
}

capture::Rig TrueRig(const Scene& scene) {
  capture::Rig rig;
  if (scene.rig_cameras.empty()) {
    rig = capture::GenerateRig(scene.rig);
  } else {
    rig.cameras = scene.rig_cameras;
  }
  if (scene.effects.lens_distortion) {
    const auto& k = scene.effects.lens_distortion->coefficients;
    for (auto& c : rig.cameras) c.distortion = {k[0], k[1], k[2], k[3], k[4], 0, 0, 0};
  }
  return rig;
}

bool Scene::HasSequenceForSubject(const SequenceSpec& s, const std::string& subject) const {
  if (s.type == "board") return false;  // a calibration board moving through the studio, no subject
  if (s.subjects.empty()) return true;
  return std::find(s.subjects.begin(), s.subjects.end(), subject) != s.subjects.end();
}

static Scene ParseSceneYaml(const std::string& text, const std::filesystem::path& file) {
  const std::string fname = file.string();
  Reader r(fname);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    ThrowInputError(fname, e.mark.line + 1, "", "malformed YAML: " + e.msg);
  }
  if (!root || root.IsNull()) ThrowInputError(fname, 1, "", "empty scene file");
  if (!root.IsMap()) r.Fail(root, "", "a scene is a map of name, rig, subjects, sequences, effects, ...");
  r.Keys(root, "", {"name", "seed", "fps", "rig", "sensor", "studio", "subjects", "sequences", "effects", "truth"});
  Scene s;
  s.path = file;
  s.text = text;
  s.name = r.Str(root, "name", "", file.stem().string());
  s.seed = static_cast<uint64_t>(r.Int(root, "seed", "", 1, 0, 1 << 30));
  s.fps = r.Num(root, "fps", "", 30.0, 1.0, 1000.0);

  if (const YAML::Node rig = root["rig"]) {
    r.Keys(rig, "rig", {"cameras", "radius_m", "height_m", "look_at", "focal_px", "width", "height", "first_azimuth_deg", "file", "scale"});
    if (rig["file"]) {
      for (const char* other : {"cameras", "radius_m", "height_m", "look_at", "focal_px", "width", "height", "first_azimuth_deg"}) {
        if (rig[other])
          ThrowInputError(fname, rig[other].Mark().line + 1, std::string("rig.") + other, "not with rig.file: the file gives the cameras");
      }
      const std::string name = r.Str(rig, "file", "rig", "");
      const std::filesystem::path rig_path = std::filesystem::path(name).is_absolute() ? std::filesystem::path(name) : file.parent_path() / name;
      const double scale = r.Num(rig, "scale", "rig", 1.0, 0.01, 1.0);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(rig_path, ec))
        ThrowInputError(fname, rig["file"].Mark().line + 1, "rig.file", rig_path.string() + ": no such rig file");
      const capture::Rig from = capture::ReadRig(rig_path);
      if (from.cameras.empty()) ThrowInputError(fname, rig["file"].Mark().line + 1, "rig.file", rig_path.string() + " has no cameras");
      for (capture::Camera c : from.cameras) {
        if (c.width != from.cameras[0].width || c.height != from.cameras[0].height) {
          ThrowInputError(fname, rig["file"].Mark().line + 1, "rig.file",
                          rig_path.string() + ": the synthetic world renders one image size; " + c.name + " is " + std::to_string(c.width) + "x" +
                              std::to_string(c.height));
        }
        // Pixel centres at integers: the scaled image's pixel (u + 0.5) s - 0.5.
        c.width = std::max(8, static_cast<int>(std::lround(c.width * scale)));
        c.height = std::max(8, static_cast<int>(std::lround(c.height * scale)));
        c.fx *= scale, c.fy *= scale, c.skew *= scale;
        c.cx = (c.cx + 0.5) * scale - 0.5, c.cy = (c.cy + 0.5) * scale - 0.5;
        c.distortion = {};
        s.rig_cameras.push_back(c);
      }
      s.rig.num_cameras = static_cast<int>(s.rig_cameras.size());
      s.rig.width = s.rig_cameras[0].width;
      s.rig.height = s.rig_cameras[0].height;
      s.rig.focal_px = s.rig_cameras[0].fx;
      if (!capture::WhereAxesMeet(s.rig_cameras, &s.rig.look_at)) {
        ThrowInputError(fname, rig["file"].Mark().line + 1, "rig.file", rig_path.string() + ": the cameras' axes meet nowhere (no capture area)");
      }
      s.text += "\n# rig.file " + rig_path.string() + "\n" + ReadTextFile(rig_path);  // a changed rig file is a changed scene
    }
    s.rig.num_cameras = r.Int(rig, "cameras", "rig", s.rig.num_cameras, 1, 256);
    s.rig.radius_m = r.Num(rig, "radius_m", "rig", s.rig.radius_m, 0.1, 100);
    s.rig.height_m = r.Num(rig, "height_m", "rig", s.rig.height_m, -10, 100);
    s.rig.look_at = r.Vec3(rig, "look_at", "rig", s.rig.look_at);
    s.rig.focal_px = r.Num(rig, "focal_px", "rig", s.rig.focal_px, 1, 1e5);
    s.rig.width = r.Int(rig, "width", "rig", s.rig.width, 8, 8192);
    s.rig.height = r.Int(rig, "height", "rig", s.rig.height, 8, 8192);
    s.rig.first_azimuth_deg = r.Num(rig, "first_azimuth_deg", "rig", s.rig.first_azimuth_deg, -360, 360);
  }
  if (const YAML::Node st = root["studio"]) {
    r.Keys(st, "studio", {"floor", "walls", "room_half_size_m", "wall_height_m"});
    s.studio.floor = r.Bool(st, "floor", "studio", true);
    s.studio.walls = r.Bool(st, "walls", "studio", false);
    s.studio.room_half_size_m = r.Num(st, "room_half_size_m", "studio", s.studio.room_half_size_m, 1, 100);
    s.studio.wall_height_m = r.Num(st, "wall_height_m", "studio", s.studio.wall_height_m, 1, 100);
  }

  const YAML::Node subjects = root["subjects"];
  if (!subjects) ThrowInputError(fname, 0, "subjects", "missing: list the subjects (e.g. [subject1, subject2, subject3])");
  if (!subjects.IsSequence() || subjects.size() == 0) r.Fail(subjects, "subjects", "must be a non-empty list");
  std::set<std::string> subject_names;
  for (size_t i = 0; i < subjects.size(); ++i) {
    const YAML::Node n = subjects[i];
    const std::string f = "subjects[" + std::to_string(i) + "]";
    SubjectSpec spec;
    try {
      if (n.IsScalar()) {
        spec = BuiltinSubject(n.Scalar());
      } else {
        r.Keys(n, f, {"name", "base", "height_m", "girth_scale", "cell_m", "target_edge_m"});
        spec = BuiltinSubject(r.Str(n, "base", f, "subject1"));
        spec.name = r.Str(n, "name", f, spec.name);
        spec.dims.height_m = r.Num(n, "height_m", f, spec.dims.height_m, 1.0, 2.5);
        spec.shape.girth_scale = r.Num(n, "girth_scale", f, spec.shape.girth_scale, 0.5, 2.0);
        spec.cell_m = r.Num(n, "cell_m", f, spec.cell_m, 0.002, 0.05);
        spec.target_edge_m = r.Num(n, "target_edge_m", f, spec.target_edge_m, 0.0, 0.1);
      }
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {
      r.Fail(n, f, e.what());
    }
    if (!subject_names.insert(spec.name).second) r.Fail(n, f, "subject '" + spec.name + "' listed twice");
    s.subjects.push_back(spec);
  }

  const YAML::Node seqs = root["sequences"];
  if (!seqs) ThrowInputError(fname, 0, "sequences", "missing: list at least one sequence");
  if (!seqs.IsSequence() || seqs.size() == 0) r.Fail(seqs, "sequences", "must be a non-empty list");
  std::set<std::string> seq_names;
  for (size_t i = 0; i < seqs.size(); ++i) {
    const YAML::Node n = seqs[i];
    const std::string f = "sequences[" + std::to_string(i) + "]";
    r.Keys(n, f, {"name", "type", "frames", "revolutions", "speed_wobble", "joints", "file", "start_s", "subjects", "board", "floor_board"});
    SequenceSpec q;
    q.type = r.Str(n, "type", f, "");
    if (q.type.empty()) r.Fail(n, f + ".type", "missing (turntable, exercises, throw, kungfu, walk, file, board)");
    q.name = r.Str(n, "name", f, q.type);
    q.frames = r.Int(n, "frames", f, 30, 2, 100000);
    q.revolutions = r.Num(n, "revolutions", f, 1.0, -10, 10);
    q.speed_wobble = r.Num(n, "speed_wobble", f, 0.03, 0, 0.5);
    q.start_s = r.Num(n, "start_s", f, 0.0, 0, 1e6);
    if (const YAML::Node sub = n["subjects"]) {
      if (!sub.IsSequence()) r.Fail(sub, f + ".subjects", "must be a list of subject names");
      for (const auto& x : sub) {
        if (!subject_names.count(x.as<std::string>())) r.Fail(x, f + ".subjects", "no subject named '" + x.as<std::string>() + "' in the scene");
        q.subjects.push_back(x.as<std::string>());
      }
    }
    const bool known = q.type == "turntable" || q.type == "exercises" || q.type == "file" || q.type == "board" ||
                       std::find(ProceduralMotionNames().begin(), ProceduralMotionNames().end(), q.type) != ProceduralMotionNames().end();
    if (!known) r.Fail(n["type"], f + ".type", "unknown sequence type '" + q.type + "' (turntable, exercises, throw, kungfu, walk, file, board)");
    if (q.type == "board") {
      q.board = r.Str(n, "board", f, "");
      if (q.board.empty()) r.Fail(n, f + ".board", "missing: the board, e.g. checkerboard:9x6:100mm (as mmt calibrate --board takes it)");
      q.floor_board = r.Str(n, "floor_board", f, "");
    } else if (n["board"] || n["floor_board"]) {
      const char* key = n["board"] ? "board" : "floor_board";
      r.Fail(n[key], f + "." + key, "only a sequence of type board has a " + std::string(key));
    }
    if (q.type == "file") {
      const std::string p = r.Str(n, "file", f, "");
      if (p.empty()) r.Fail(n, f + ".file", "missing: a BVH or AMC file");
      std::filesystem::path fp(p);
      if (fp.is_relative()) fp = file.parent_path() / fp;
      q.file = fp.lexically_normal().string();
    }
    std::vector<SequenceSpec> expanded;
    if (q.type == "exercises") {
      std::vector<int> joints;
      if (const YAML::Node js = n["joints"]) {
        if (!js.IsSequence()) r.Fail(js, f + ".joints", "must be a list of joint names");
        for (const auto& x : js) {
          const int j = body::JointFromName(x.as<std::string>());
          if (j < 0) r.Fail(x, f + ".joints", "unknown joint '" + x.as<std::string>() + "'");
          joints.push_back(j);
        }
      } else {
        for (int j = 0; j < body::kNumJoints; ++j) joints.push_back(j);
      }
      for (int j : joints) {
        SequenceSpec e = q;
        e.type = "exercise";
        e.joint = j;
        e.name = q.name + "_" + body::JointTable(j).name;
        expanded.push_back(e);
      }
    } else {
      expanded.push_back(q);
    }
    for (const auto& e : expanded) {
      if (!seq_names.insert(e.name).second) r.Fail(n, f + ".name", "sequence name '" + e.name + "' used twice");
      s.sequences.push_back(e);
    }
  }

  if (const YAML::Node fx = root["effects"]) {
    if (!fx.IsNull()) {
      std::set<std::string> known(kEffectNames.begin(), kEffectNames.end());
      r.Keys(fx, "effects", known);
      // An effect is named when its key is present; an empty value takes every default.
      auto block = [&](const char* name) -> std::optional<YAML::Node> {
        const YAML::Node b = fx[name];
        if (!b.IsDefined()) return std::nullopt;
        if (b.IsNull()) return YAML::Node(YAML::NodeType::Map);
        if (!b.IsMap()) r.Fail(b, std::string("effects.") + name, "must be a map of parameters (or empty)");
        return b;
      };
      const std::string e = "effects.";
      if (const auto ob = block("noise")) {
        const YAML::Node& b = *ob;
        r.Keys(b, e + "noise", {"sigma"});
        s.effects.noise = NoiseEffect{r.Num(b, "sigma", e + "noise", 2.0, 0, 100)};
      }
      if (const auto ob = block("silhouette")) {
        const YAML::Node& b = *ob;
        const std::string f = e + "silhouette";
        r.Keys(b, f, {"erode_px", "dilate_px", "holes", "hole_radius_px", "blobs", "blob_radius_px"});
        SilhouetteEffect x;
        x.erode_px = r.Int(b, "erode_px", f, 0, 0, 50);
        x.dilate_px = r.Int(b, "dilate_px", f, 0, 0, 50);
        x.holes = r.Int(b, "holes", f, 0, 0, 1000);
        x.hole_radius_px = r.Num(b, "hole_radius_px", f, 3, 0.5, 100);
        x.blobs = r.Int(b, "blobs", f, 0, 0, 1000);
        x.blob_radius_px = r.Num(b, "blob_radius_px", f, 5, 0.5, 100);
        s.effects.silhouette = x;
      }
      if (const auto ob = block("color_imbalance")) {
        const YAML::Node& b = *ob;
        const std::string f = e + "color_imbalance";
        r.Keys(b, f, {"gain_sigma", "bias_sigma"});
        s.effects.color_imbalance = ColorImbalanceEffect{r.Num(b, "gain_sigma", f, 0.05, 0, 1), r.Num(b, "bias_sigma", f, 4.0, 0, 100)};
      }
      if (const auto ob = block("calibration_error")) {
        const YAML::Node& b = *ob;
        const std::string f = e + "calibration_error";
        r.Keys(b, f, {"rotation_deg", "translation_mm", "focal_percent"});
        s.effects.calibration_error = CalibrationErrorEffect{r.Num(b, "rotation_deg", f, 0.2, 0, 10), r.Num(b, "translation_mm", f, 5, 0, 500),
                                                             r.Num(b, "focal_percent", f, 0.5, 0, 20)};
      }
      if (const auto ob = block("lens_distortion")) {
        const YAML::Node& b = *ob;
        const std::string f = e + "lens_distortion";
        r.Keys(b, f, {"k1", "k2", "p1", "p2", "k3"});
        LensDistortionEffect x;
        const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
        for (int k = 0; k < 5; ++k) x.coefficients[k] = r.Num(b, names[k], f, x.coefficients[k], -2, 2);
        s.effects.lens_distortion = x;
      }
      if (const auto ob = block("lighting")) {
        const YAML::Node& b = *ob;
        const std::string f = e + "lighting";
        r.Keys(b, f, {"lights", "height_m", "radius_m", "ambient", "shadows", "shadow_map_px"});
        LightingEffect x;
        x.lights = r.Int(b, "lights", f, 4, 1, 64);
        x.height_m = r.Num(b, "height_m", f, 3.0, 1.0, 50);
        x.radius_m = r.Num(b, "radius_m", f, 1.5, 0, 50);
        x.ambient = r.Num(b, "ambient", f, 0.35, 0, 1);
        x.shadows = r.Bool(b, "shadows", f, true);
        x.shadow_map_px = r.Int(b, "shadow_map_px", f, 1024, 64, 8192);
        s.effects.lighting = x;
      }
      if (const auto ob = block("background")) {
        const YAML::Node& b = *ob;
        const std::string f = e + "background";
        r.Keys(b, f, {"threshold", "open_px", "min_area_px"});
        s.effects.background =
            BackgroundEffect{r.Num(b, "threshold", f, 30, 1, 255), r.Int(b, "open_px", f, 1, 0, 20), r.Int(b, "min_area_px", f, 150, 0, 1000000)};
      }
      if (const auto ob = block("motion_blur")) {
        const YAML::Node& b = *ob;
        const std::string f = e + "motion_blur";
        r.Keys(b, f, {"samples", "shutter"});
        s.effects.motion_blur = MotionBlurEffect{r.Int(b, "samples", f, 5, 2, 64), r.Num(b, "shutter", f, 0.5, 0.01, 1)};
      }
      if (const auto ob = block("sync_jitter")) {
        const YAML::Node& b = *ob;
        r.Keys(b, e + "sync_jitter", {"sigma_ms"});
        s.effects.sync_jitter = SyncJitterEffect{r.Num(b, "sigma_ms", e + "sync_jitter", 4, 0, 1000)};
      }
    }
  }
  if (const YAML::Node n = root["sensor"]) {
    r.Keys(n, "sensor", {"model", "psf_sigma_px", "supersample"});
    const std::string model = r.Str(n, "model", "sensor", "area");  // naming a sensor names the new one
    if (model != "area" && model != "point4") r.Fail(n["model"], "sensor.model", "must be area or point4");
    s.sensor.model = ParseSensorModel(model);
    s.sensor.psf_sigma_px = r.Num(n, "psf_sigma_px", "sensor", s.sensor.psf_sigma_px, 0.0, 5.0);
    s.sensor.supersample = r.Int(n, "supersample", "sensor", s.sensor.supersample, 1, 32);
    if (s.sensor.model == Sensor::Model::kPoint4 && (n["psf_sigma_px"] || n["supersample"])) {
      r.Fail(n["psf_sigma_px"] ? n["psf_sigma_px"] : n["supersample"], "sensor",
             "the point4 camera takes four point samples a pixel: no psf_sigma_px or supersample");
    }
  }
  if (const YAML::Node t = root["truth"]) {
    r.Keys(t, "truth", {"depth", "labels", "surfaces"});
    s.truth.depth = r.Bool(t, "depth", "truth", true);
    s.truth.labels = r.Bool(t, "labels", "truth", true);
    s.truth.surfaces = r.Str(t, "surfaces", "truth", "first");
    if (s.truth.surfaces != "none" && s.truth.surfaces != "first" && s.truth.surfaces != "all") {
      r.Fail(t["surfaces"], "truth.surfaces", "must be none, first or all");
    }
  }
  s.rig.Check();
  return s;
}

Scene LoadScene(const std::filesystem::path& file) { return ParseScene(ReadTextFile(file), file); }

std::filesystem::path DefaultScenePath(const std::string& name) {
  const std::filesystem::path rel = std::filesystem::path("datasets_synthetic") / "scenes" / (name + ".yaml");
  std::error_code ec;
  if (std::filesystem::exists(rel, ec)) return rel;
  const std::filesystem::path src = std::filesystem::path(BuiltInSourceDir()) / rel;
  if (std::filesystem::exists(src, ec)) return src;
  return rel;
}

Scene ParseScene(const std::string& text, const std::filesystem::path& file) {
  // yaml-cpp throws its own exceptions for values of the wrong kind (a map where a string is
  // expected, ...): one line naming the file and the line, as every other bad input.
  try {
    return ParseSceneYaml(text, file);
  } catch (const YAML::Exception& e) {
    ThrowInputError(file.string(), e.mark.is_null() ? 0 : e.mark.line + 1, "", "unexpected value: " + e.msg);
  }
}

}  // namespace mmt::synth
