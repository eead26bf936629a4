#pragma once
// What the command-line tests expect of an error: one line, "mmt: error: ...", an exit status,
// and the words that name the file, the field and what is wrong.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "mmt_command.h"

namespace mmt::testing {

// One line, "mmt: error: ...", exit status `code`, holding every one of `expected`.
inline void ExpectOneErrorLine(const CommandResult& r, int code, const std::vector<std::string>& expected, const std::string& what) {
  EXPECT_EQ(r.code, code) << what << "\n" << r.out;
  EXPECT_EQ(r.out.rfind("mmt: error: ", 0), 0u) << what << "\n" << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one line: " << what << "\n" << r.out;
  for (const std::string& e : expected) EXPECT_NE(r.out.find(e), std::string::npos) << "'" << e << "' in: " << r.out << "(" << what << ")";
}

}  // namespace mmt::testing
