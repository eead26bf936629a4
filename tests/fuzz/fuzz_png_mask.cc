// libFuzzer entry point of the PNG mask harness (harnesses.h says what it does with an input).
#include <cstddef>
#include <cstdint>

#include "harnesses.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mmt::fuzz::PngMask(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
