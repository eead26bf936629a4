#include "mmt/motion/bvh.h"

#include <cmath>
#include <functional>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::motion {
namespace {

class BvhParser {
 public:
  BvhParser(std::string_view text, std::string file) : text_(text), tok_(text), file_(std::move(file)) {}

  MotionClip Parse() {
    clip_.format = "BVH";
    Token t;
    if (!tok_.Next(&t)) Fail(1, "", "empty file, expected HIERARCHY");
    if (!EqualsIgnoreCase(t.text, "HIERARCHY")) Fail(t.line, "", "expected HIERARCHY, found '" + S(t) + "'");
    bool seen_root = false;
    while (true) {
      if (!tok_.Next(&t)) Fail(tok_.last_token_line(), "MOTION", "unexpected end of file: no MOTION section (truncated?)");
      if (EqualsIgnoreCase(t.text, "ROOT")) {
        ParseJoint(-1, t.line, 1);
        seen_root = true;
      } else if (EqualsIgnoreCase(t.text, "MOTION")) {
        if (!seen_root) Fail(t.line, "ROOT", "no ROOT joint before MOTION");
        break;
      } else {
        Fail(t.line, "", "expected ROOT or MOTION, found '" + S(t) + "'");
      }
    }
    ParseMotion();
    return std::move(clip_);
  }

 private:
  // A token as an error quotes it (a damaged file's "token" can be megabytes long).
  static std::string S(const Token& t) { return Excerpt(t.text); }

  [[noreturn]] void Fail(int line, const std::string& field, const std::string& msg) const { ThrowInputError(file_, line, field, msg); }

  double Number(const std::string& field) {
    Token t;
    if (!tok_.Next(&t)) Fail(tok_.last_token_line(), field, "unexpected end of file, expected a number (truncated?)");
    double v = 0;
    switch (ParseNumber(t.text, &v)) {
      case NumberStatus::kOk:
        return v;
      case NumberStatus::kNotFinite:
        Fail(t.line, field, "'" + S(t) + "' is not a finite number");
      case NumberStatus::kSyntax:
        break;
    }
    Fail(t.line, field, "expected a number, found '" + S(t) + "'");
  }

  void Expect(std::string_view word, const std::string& field) {
    Token t;
    if (!tok_.Next(&t)) Fail(tok_.last_token_line(), field, "unexpected end of file, expected '" + std::string(word) + "' (truncated?)");
    if (t.text != word) Fail(t.line, field, "expected '" + std::string(word) + "', found '" + S(t) + "'");
  }

  // After ROOT or JOINT: the name is the rest of the line (names may contain spaces). `depth` is
  // the joint's nesting (a root is 1), bounded so that the recursion is.
  void ParseJoint(int parent, int line, int depth) {
    SkeletonJoint joint;
    joint.parent = parent;
    joint.name = std::string(tok_.RestOfLine());
    if (joint.name.empty()) Fail(line, "JOINT", "joint without a name");
    if (depth > kMaxJointDepth) {
      Fail(line, Excerpt(joint.name),
           "joints nested more than " + std::to_string(kMaxJointDepth) + " deep (no skeleton of a body is; a damaged file?)");
    }
    if (clip_.FindJoint(joint.name) >= 0) Fail(line, Excerpt(joint.name), "joint name used twice");
    const std::string field = Excerpt(joint.name);
    Expect("{", field);
    const int index = clip_.AddJoint(joint);
    bool seen_offset = false, seen_channels = false;
    Token t;
    while (true) {
      if (!tok_.Next(&t)) Fail(tok_.last_token_line(), field, "unexpected end of file inside joint (truncated?)");
      if (EqualsIgnoreCase(t.text, "OFFSET")) {
        if (seen_offset) Fail(t.line, field + ".OFFSET", "given twice");
        seen_offset = true;
        Eigen::Vector3d o;
        for (int k = 0; k < 3; ++k) o[k] = Number(field + ".OFFSET");
        clip_.joints[index].offset = o;
      } else if (EqualsIgnoreCase(t.text, "CHANNELS")) {
        if (seen_channels) Fail(t.line, field + ".CHANNELS", "given twice");
        if (clip_.Children(index).size() > 0) Fail(t.line, field + ".CHANNELS", "after a child joint");
        seen_channels = true;
        ParseChannels(index, field);
      } else if (EqualsIgnoreCase(t.text, "JOINT")) {
        ParseJoint(index, t.line, depth + 1);
      } else if (EqualsIgnoreCase(t.text, "End")) {
        Token site;
        if (!tok_.Next(&site) || !EqualsIgnoreCase(site.text, "Site")) Fail(t.line, field, "expected 'End Site'");
        if (clip_.joints[index].has_end_site) Fail(t.line, field + ".End Site", "given twice");
        Expect("{", field + ".End Site");
        Token o;
        if (!tok_.Next(&o) || !EqualsIgnoreCase(o.text, "OFFSET")) Fail(o.line, field + ".End Site", "expected OFFSET");
        Eigen::Vector3d e;
        for (int k = 0; k < 3; ++k) e[k] = Number(field + ".End Site.OFFSET");
        Expect("}", field + ".End Site");
        clip_.joints[index].has_end_site = true;
        clip_.joints[index].end_site = e;
      } else if (t.text == "}") {
        if (!seen_offset) Fail(t.line, field + ".OFFSET", "missing");
        return;
      } else {
        Fail(t.line, field, "unexpected '" + S(t) + "' inside joint");
      }
    }
  }

  // Channels are appended to the clip's channel count; a joint's channels must come before its
  // children, so indices stay in file order.
  void ParseChannels(int index, const std::string& field) {
    Token t;
    if (!tok_.Next(&t)) Fail(tok_.last_token_line(), field + ".CHANNELS", "unexpected end of file (truncated?)");
    long long n = 0;
    if (!ParseInteger(t.text, &n) || n < 0 || n > 6) Fail(t.line, field + ".CHANNELS", "count must be 0..6, found '" + S(t) + "'");
    SkeletonJoint& j = clip_.joints[index];
    for (long long k = 0; k < n; ++k) {
      if (!tok_.Next(&t)) Fail(tok_.last_token_line(), field + ".CHANNELS", "unexpected end of file (truncated?)");
      Channel c;
      if (!ParseChannelName(t.text, &c)) {
        Fail(t.line, field + ".CHANNELS", "unknown channel name '" + S(t) + "' (channel " + std::to_string(k + 1) + " of " + std::to_string(n) + ")");
      }
      for (Channel other : j.channels) {
        if (other == c) Fail(t.line, field + ".CHANNELS", std::string("channel ") + ChannelName(c) + " repeated");
      }
      j.channels.push_back(c);
    }
    // This joint was added with no channels; later joints have none yet either.
    clip_.num_channels += static_cast<int>(n);
  }

  void ParseMotion() {
    Token t;
    if (!tok_.Next(&t) || !EqualsIgnoreCase(t.text, "Frames:")) Fail(t.line ? t.line : tok_.line(), "Frames", "expected 'Frames:'");
    if (!tok_.Next(&t)) Fail(tok_.last_token_line(), "Frames", "unexpected end of file (truncated?)");
    long long frames = 0;
    if (!ParseInteger(t.text, &frames) || frames < 0) Fail(t.line, "Frames", "expected a frame count, found '" + S(t) + "'");
    Token a, b;
    if (!tok_.Next(&a) || !tok_.Next(&b) || !EqualsIgnoreCase(a.text, "Frame") || !EqualsIgnoreCase(b.text, "Time:")) {
      Fail(a.line ? a.line : tok_.line(), "Frame Time", "expected 'Frame Time:'");
    }
    const double dt = Number("Frame Time");
    if (!(dt > 0)) Fail(tok_.last_token_line(), "Frame Time", "must be positive");
    clip_.frame_time_s = dt;
    tok_.RestOfLine();

    // Frames: one line each, every channel's value.
    std::string_view rest = text_.substr(tok_.offset());
    int line = tok_.line();
    clip_.frames.reserve(static_cast<size_t>(std::min<long long>(frames, 1 << 20)));
    const int nc = clip_.num_channels;
    const std::vector<std::pair<int, int>> owner = ChannelOwners();
    for (std::string_view l : SplitLines(rest)) {
      const int this_line = line++;
      if (this_line == tok_.line()) continue;  // remainder of the Frame Time line
      const auto values = SplitWhitespace(l);
      if (values.empty()) continue;
      const int f = static_cast<int>(clip_.frames.size());
      if (f >= frames) {
        Fail(this_line, "Frames", "more frame lines than the " + std::to_string(frames) + " the header gives");
      }
      if (static_cast<int>(values.size()) != nc) {
        Fail(this_line, "frame " + std::to_string(f),
             "expected " + std::to_string(nc) + " values (one per channel), found " + std::to_string(values.size()));
      }
      std::vector<double> frame(nc);
      for (int c = 0; c < nc; ++c) {
        const NumberStatus st = ParseNumber(values[c], &frame[c]);
        if (st != NumberStatus::kOk) {
          const auto [jn, ci] = owner[c];
          const std::string ch = Excerpt(clip_.joints[jn].name) + "." + ChannelName(clip_.joints[jn].channels[ci]);
          Fail(this_line, "frame " + std::to_string(f) + ", channel " + ch,
               st == NumberStatus::kNotFinite ? "'" + Excerpt(values[c]) + "' is not a finite number"
                                              : "expected a number, found '" + Excerpt(values[c]) + "'");
        }
      }
      clip_.frames.push_back(std::move(frame));
    }
    if (static_cast<long long>(clip_.frames.size()) != frames) {
      Fail(line - 1, "Frames",
           "header says " + std::to_string(frames) + " frames, file has " + std::to_string(clip_.frames.size()) + " (truncated?)");
    }
  }

  // (joint, channel index within joint) for every channel of a frame.
  std::vector<std::pair<int, int>> ChannelOwners() const {
    std::vector<std::pair<int, int>> owner(clip_.num_channels);
    for (size_t j = 0; j < clip_.joints.size(); ++j) {
      for (size_t c = 0; c < clip_.joints[j].channels.size(); ++c) {
        owner[clip_.joints[j].first_channel + c] = {static_cast<int>(j), static_cast<int>(c)};
      }
    }
    return owner;
  }

  std::string_view text_;
  Tokenizer tok_;
  std::string file_;
  MotionClip clip_;
};

void AppendVector(std::string* out, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) *out += " " + FormatDouble(v[k]);
}

}  // namespace

MotionClip ParseBvh(std::string_view text, const std::string& file_name) { return BvhParser(text, file_name).Parse(); }

MotionClip ReadBvh(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path);
  return ParseBvh(text, path.string());
}

std::string FormatBvh(const MotionClip& clip) {
  clip.Check();
  std::string out = "HIERARCHY\n";
  std::vector<int> order;  // depth-first joint order, which is the channel order of the file
  std::function<void(int, int)> emit = [&](int j, int depth) {
    const SkeletonJoint& joint = clip.joints[j];
    const std::string ind(depth, '\t');
    out += ind + (joint.parent < 0 ? "ROOT " : "JOINT ") + joint.name + "\n" + ind + "{\n";
    out += ind + "\tOFFSET";
    AppendVector(&out, joint.offset);
    out += "\n" + ind + "\tCHANNELS " + std::to_string(joint.channels.size());
    for (Channel c : joint.channels) out += std::string(" ") + ChannelName(c);
    out += "\n";
    order.push_back(j);
    for (int child : clip.Children(j)) emit(child, depth + 1);
    if (joint.has_end_site) {
      out += ind + "\tEnd Site\n" + ind + "\t{\n" + ind + "\t\tOFFSET";
      AppendVector(&out, joint.end_site);
      out += "\n" + ind + "\t}\n";
    }
    out += ind + "}\n";
  };
  for (size_t j = 0; j < clip.joints.size(); ++j) {
    if (clip.joints[j].parent < 0) emit(static_cast<int>(j), 0);
  }
  out += "MOTION\nFrames: " + std::to_string(clip.frames.size()) + "\n";
  out += "Frame Time: " + FormatDouble(clip.frame_time_s) + "\n";
  for (const auto& frame : clip.frames) {
    bool first = true;
    for (int j : order) {
      const SkeletonJoint& joint = clip.joints[j];
      for (size_t c = 0; c < joint.channels.size(); ++c) {
        if (!first) out += ' ';
        out += FormatDouble(frame[joint.first_channel + c]);
        first = false;
      }
    }
    out += '\n';
  }
  return out;
}

void WriteBvh(const MotionClip& clip, const std::filesystem::path& path) { WriteFileAtomic(path, FormatBvh(clip)); }

}  // namespace mmt::motion
