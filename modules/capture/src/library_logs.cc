#include "mmt/capture/library_logs.h"

#include <opencv2/core/utils/logger.hpp>

namespace mmt::capture {

void ShowOpenCvLogs(bool visible) {
  cv::utils::logging::setLogLevel(visible ? cv::utils::logging::LOG_LEVEL_INFO : cv::utils::logging::LOG_LEVEL_SILENT);
}

}  // namespace mmt::capture
