#include "mmt/core/error.h"

#include <algorithm>
#include <string_view>

namespace mmt {
namespace {

// An error is one line a user reads: line breaks become spaces, and a part that grew from outside
// text (a field named after a 10 MB token) is cut. The readers quote outside text with Excerpt
// (core/text.h); this is the net under them.
void AppendPart(std::string* s, std::string_view part, size_t max_chars) {
  const size_t n = std::min(part.size(), max_chars);
  for (size_t i = 0; i < n; ++i) *s += part[i] == '\n' || part[i] == '\r' ? ' ' : part[i];
  if (n < part.size()) s->append("... (cut at " + std::to_string(max_chars) + " of " + std::to_string(part.size()) + " characters)");
}

std::string Compose(const std::string& file, int line, const std::string& field, const std::string& message) {
  std::string s;
  AppendPart(&s, file.empty() ? std::string_view("<input>") : std::string_view(file), 1000);
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  if (!field.empty()) {
    AppendPart(&s, field, 200);
    s.append(": ");
  }
  AppendPart(&s, message, 1000);
  return s;
}

}  // namespace

InputError::InputError(std::string file, int line, std::string field, std::string message)
    : Error(Compose(file, line, field, message)), file_(std::move(file)), line_(line), field_(std::move(field)), message_(std::move(message)) {}

void ThrowInputError(const std::string& file, int line, const std::string& field, const std::string& message) {
  throw InputError(file, line, field, message);
}

}  // namespace mmt
