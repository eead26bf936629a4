#include "paths.h"

namespace mmt::testing {

const char* SourceDir() { return MMT_SOURCE_DIR; }
const char* BinaryDir() { return MMT_BINARY_DIR; }
const char* MmtExecutable() { return MMT_EXECUTABLE; }

}  // namespace mmt::testing
