#pragma once
// The mmt executable from a test (MmtExecutable()): run to completion, or spawn and kill.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "paths.h"

namespace mmt::testing {

struct CommandResult {
  int code;  // exit status; -1 when it did not exit normally
  std::string out;  // stdout and stderr
};

// A shell command line run to completion, stdout and stderr captured.
inline CommandResult Run(const std::string& command_line) {
  const std::string cmd = command_line + " 2>&1";
  CommandResult r{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// `mmt ARGS` through the shell, stdout and stderr captured; `prefix` goes before the executable
// (an environment change such as "env -u DISPLAY", a launcher such as "mpirun -np 2").
inline CommandResult Mmt(const std::string& args, const std::string& prefix = "") {
  return Run(prefix + (prefix.empty() ? "" : " ") + std::string(::mmt::testing::MmtExecutable()) + " " + args);
}

// Starts `mmt ARGS...` with its output discarded; returns its process id.
inline pid_t SpawnMmt(const std::vector<std::string>& args) {
  std::fflush(nullptr);  // the child must not repeat what the parent has buffered
  const pid_t pid = fork();
  if (pid != 0) return pid;
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(::mmt::testing::MmtExecutable()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  if (FILE* null = std::freopen("/dev/null", "w", stdout)) (void)null;
  if (FILE* null = std::freopen("/dev/null", "w", stderr)) (void)null;
  execv(::mmt::testing::MmtExecutable(), argv.data());
  _exit(127);
}

}  // namespace mmt::testing
