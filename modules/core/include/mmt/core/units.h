#pragma once

#include <string>

namespace mmt {

// A length with an optional unit, in metres: "5mm", "2.5 mm", "1cm", "0.005", "0.005m".
// Throws mmt::Error naming the text when it is not one.
double ParseLength(const std::string& text);

}  // namespace mmt
