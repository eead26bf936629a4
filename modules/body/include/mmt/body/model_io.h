#pragma once
// The body model as YAML (docs/formats.md, "model.yaml"): joints with centres, frames and limits,
// the root, and sites. Degrees in the file, radians in memory.

#include <filesystem>
#include <string>

#include "mmt/body/body_model.h"

namespace mmt::body {

std::string FormatBodyModel(const BodyModel& model);
void WriteBodyModel(const BodyModel& model, const std::filesystem::path& path);  // atomic
// Errors name the file, the line and the field (joints.elbow_l.frame).
BodyModel ParseBodyModel(const std::string& yaml_text, const std::string& file_name);
BodyModel ReadBodyModel(const std::filesystem::path& path);

// Row `frame` of a pose table (poses.csv of a synthetic capture's truth: frame, time_s, 22 DOF).
// False when the file or the row is missing; errors name the file, line and field.
bool ReadPoseRow(const std::filesystem::path& csv, int frame, Pose* pose);

}  // namespace mmt::body
