#pragma once
// Small, strict text-parsing helpers shared by the readers of outside input (BVH, ASF/AMC, ...).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mmt {

// Whitespace-separated token and the 1-based line it starts on.
struct Token {
  std::string_view text;
  int line = 0;
};

// Walks a text buffer token by token, counting lines. The buffer must outlive the tokenizer.
class Tokenizer {
 public:
  explicit Tokenizer(std::string_view text) : text_(text) {}

  // Next token, or false at the end of the text.
  bool Next(Token* token);
  // Like Next, without consuming.
  bool Peek(Token* token);
  // Line of the current position (after the last token read).
  int line() const { return line_; }
  // Line of the last token read (1 before any): where "unexpected end of file" points.
  int last_token_line() const { return last_token_line_; }
  // The rest of the current line, without consuming the newline; for "Frame Time: 0.0083".
  std::string_view RestOfLine();
  // Byte offset of the current position.
  size_t offset() const { return pos_; }

 private:
  void SkipSpace();
  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
  int last_token_line_ = 1;
};

enum class NumberStatus { kOk, kSyntax, kNotFinite };

// Parses the whole of `s` as a decimal floating-point number ("1", "-2.5e3", "+.5"); a trailing
// character, "nan" or "inf" is reported rather than accepted.
NumberStatus ParseNumber(std::string_view s, double* value);

// Parses the whole of `s` as a decimal integer.
bool ParseInteger(std::string_view s, long long* value);

// Splits a line at runs of whitespace.
std::vector<std::string_view> SplitWhitespace(std::string_view line);

// Splits a line at every `separator` (CSV cells, comma-separated options): "a,,b" gives three.
std::vector<std::string_view> SplitFields(std::string_view line, char separator = ',');

// Lines of a buffer, without their line terminators ("\n" or "\r\n").
std::vector<std::string_view> SplitLines(std::string_view text);

bool EqualsIgnoreCase(std::string_view a, std::string_view b);
std::string ToLower(std::string_view s);

// The 1-based line of the byte at `offset` (past the end: the last line), for errors of parsers
// that report a byte position (nlohmann's JSON).
int LineOfOffset(std::string_view text, size_t offset);

// Outside text as an error message quotes it: at most `max_chars` characters of it ("..." and the
// full length after a longer one), bytes that are not printable ASCII as \xNN, so that a 10 MB
// line or a binary file gives a one-line message.
std::string Excerpt(std::string_view text, size_t max_chars = 40);

// Shortest decimal text that reads back as exactly the same double.
std::string FormatDouble(double value);

// Reads a whole file; throws InputError naming the file when it cannot be opened or is a directory.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace mmt
