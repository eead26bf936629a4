#pragma once
// Kinematic models of several captures built over the ranks of a job (docs/scale.md): every
// turntable is a work item, then every joint's exercise of every model, so that a few subjects'
// builds fill many ranks; rank 0 assembles each model and writes it. One process runs the same
// steps in turn and makes the same models, bit for bit.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mmt/model/kinematic.h"

namespace mmt::pipeline {

struct ModelJob {
  std::string name;  // for messages: "paper subject2"
  std::function<std::filesystem::path()> capture;  // makes (once, under a lock) or finds the capture
  std::filesystem::path model_dir;  // written there by rank 0
  model::BuildOptions options;
};

struct BuiltModel {
  model::KinematicModel model;
  std::filesystem::path capture_dir;
  double ms_total = 0;  // turntable, exercises and assembly, each on the rank that ran it
  double ms_gather = 0;  // rank 0's, after the items: unpacking, assembly, writing
};

// On rank 0 every job's model, in job order, written into its folder; on the other ranks an empty
// vector. Every rank must call it (its items are collective).
std::vector<BuiltModel> BuildModels(const std::vector<ModelJob>& jobs);

}  // namespace mmt::pipeline
