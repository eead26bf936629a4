#include "mmt/core/error.h"

#include <string_view>

namespace mmt {
namespace {

std::string Compose(const std::string& file, int line, const std::string& field,
                    const std::string& message) {
  std::string s;
  s.reserve(file.size() + field.size() + message.size() + 24);
  s.append(file.empty() ? std::string_view("<input>") : std::string_view(file));
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  if (!field.empty()) s.append(field).append(": ");
  s.append(message);
  return s;
}

}  // namespace

InputError::InputError(std::string file, int line, std::string field, std::string message)
    : Error(Compose(file, line, field, message)),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)),
      message_(std::move(message)) {}

void ThrowInputError(const std::string& file, int line, const std::string& field,
                     const std::string& message) {
  throw InputError(file, line, field, message);
}

}  // namespace mmt
