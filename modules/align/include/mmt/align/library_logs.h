#pragma once
// PCL's own messages on stderr ("[pcl::...] ..."): shown when `visible` (mmt --verbose), else none
// (the registration's result says whether it converged). Off by default in the mmt executable.

namespace mmt::align {

void ShowPclLogs(bool visible);

}  // namespace mmt::align
