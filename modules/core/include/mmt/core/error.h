#pragma once
// Errors for bad input name the file, the line and the field: "rig.yaml:12: cameras[3].K: not 3x3".

#include <stdexcept>
#include <string>

namespace mmt {

// Base of every error mmt throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input data. what() is "FILE[:LINE]: [FIELD: ]MESSAGE"; line 0 and empty field are left out.
class InputError : public Error {
 public:
  InputError(std::string file, int line, std::string field, std::string message);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_;
  std::string field_;
  std::string message_;
};

// Throws an InputError; for parsers that want one-line error sites.
[[noreturn]] void ThrowInputError(const std::string& file, int line, const std::string& field, const std::string& message);

}  // namespace mmt
