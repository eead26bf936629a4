#pragma once

#include <string>

namespace mmt {

// "0.1.0 (git <describe>)"
std::string VersionString();

}  // namespace mmt
