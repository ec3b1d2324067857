// Runs a command line through the shell with a given stdin and captures stdout, stderr and the exit status: how the
// tests drive the command-line tools as a user's shell would.
#pragma once

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace kt_common {

struct ProcessResult {
  std::string out;
  std::string err;
  int status = -1;       ///< exit status, -1 when the process did not exit normally
  long peak_rss_kb = 0;  ///< the largest resident set of the command's processes, KiB (getrusage's ru_maxrss)
};

inline std::string readWholeFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

/// A character device to aim a tool's output at: a copy of /dev/full's node made in `dir` when this user may
/// (root), so that a regression cannot replace the machine's own /dev/full; /dev/full itself otherwise (a user who
/// cannot make device nodes cannot replace it either).
inline std::string characterDeviceIn(const std::string& dir) {
  const std::string node = dir + "/full";
  if (::mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 7)) == 0) return node;
  return "/dev/full";
}

inline bool isCharacterDevice(const std::string& path) {
  struct stat s {};
  return ::lstat(path.c_str(), &s) == 0 && S_ISCHR(s.st_mode);
}

/// `command` is passed to /bin/sh as is (quote paths yourself); `input` becomes its stdin.
inline ProcessResult runProcess(const std::string& command, const std::string& input) {
  char directory[] = "/tmp/kt_run_process.XXXXXX";
  if (!mkdtemp(directory)) throw std::runtime_error("mkdtemp failed");
  const std::string dir = directory;
  std::ofstream(dir + "/in") << input;
  const std::string line = "( " + command + " ) < '" + dir + "/in' > '" + dir + "/out' 2> '" + dir + "/err'";
  // fork + exec of /bin/sh -c, as std::system does, with wait4 for the peak memory of the shell and its children.
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int raw = 0;
  struct rusage usage {};
  while (::wait4(pid, &raw, 0, &usage) < 0) {
    if (errno != EINTR) throw std::runtime_error("wait4 failed");
  }
  ProcessResult run;
  run.peak_rss_kb = usage.ru_maxrss;
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  run.out = readWholeFile(dir + "/out");
  run.err = readWholeFile(dir + "/err");
  for (const char* name : {"/in", "/out", "/err"}) std::remove((dir + name).c_str());
  rmdir(dir.c_str());
  return run;
}

}  // namespace kt_common
