#include "mmt/core/version.h"

namespace mmt {

std::string VersionString() { return std::string(MMT_VERSION) + " (git " + MMT_GIT_DESCRIBE + ")"; }

}  // namespace mmt
