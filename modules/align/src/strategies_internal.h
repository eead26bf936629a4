#pragma once

#include <memory>

#include "mmt/align/strategy.h"

namespace mmt::align {

// PCL's Generalized-ICP (gicp.cc: PCL's registration headers stay in that file).
std::unique_ptr<Strategy> MakeGicpStrategy();

}  // namespace mmt::align
