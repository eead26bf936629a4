#pragma once

namespace mmt::synth {

// The source folder this build was configured from (where datasets_synthetic/ is).
const char* BuiltInSourceDir();

}  // namespace mmt::synth
