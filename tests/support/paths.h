#pragma once
// Where the tests find the project, their build folder and the mmt executable. The paths are
// compiled into one small unit (paths.cc) rather than given to every test's unit as defines, so
// the units do not depend on where the checkout is and ccache serves them to any clone.

namespace mmt::testing {

const char* SourceDir();  // the project's source folder
const char* BinaryDir();  // the build folder
const char* MmtExecutable();  // the mmt executable of this build

}  // namespace mmt::testing
