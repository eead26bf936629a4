#include "mmt/align/library_logs.h"

#include <pcl/console/print.h>

namespace mmt::align {

void ShowPclLogs(bool visible) { pcl::console::setVerbosityLevel(visible ? pcl::console::L_INFO : pcl::console::L_ALWAYS); }

}  // namespace mmt::align
