// The project's source folder, compiled into this one unit (not given to every unit of the module
// as a define, so the others do not depend on where the checkout is and ccache serves them to any
// clone).
#include "source_dir.h"

namespace mmt::synth {

const char* BuiltInSourceDir() { return MMT_SOURCE_DIR; }

}  // namespace mmt::synth
