#include "figure_script.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>

extern char** environ;

namespace kt_inverse {

std::string installedOrSource(const std::string& relative, const std::string& source) {
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n > 0) {
    const std::string exe(self, static_cast<std::size_t>(n));
    const std::string beside = exe.substr(0, exe.find_last_of('/') + 1) + relative;
    if (::access(beside.c_str(), F_OK) == 0) return beside;
  }
  return source;
}

std::string figureScriptPath(const std::string& name) {
  return installedOrSource(name, std::string(KT_INVERSE_SCRIPTS_DIR) + "/" + name);
}

std::optional<std::string> runFigureScript(const std::string& script, const std::vector<std::string>& arguments) {
  std::vector<std::string> words = {script};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t child = 0;
  const int spawned = ::posix_spawn(&child, script.c_str(), nullptr, nullptr, argv.data(), environ);
  if (spawned == ENOENT && ::access(script.c_str(), X_OK) == 0)
    return "cannot run " + script + ": its interpreter (the #! line's, /usr/bin/python3) is missing";
  if (spawned != 0) return "cannot run " + script + ": " + std::strerror(spawned);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0)
    if (errno != EINTR) return "cannot wait for " + script + ": " + std::strerror(errno);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return std::nullopt;
  if (WIFEXITED(status)) return script + " exited with status " + std::to_string(WEXITSTATUS(status));
  return script + " was ended by signal " + std::to_string(WTERMSIG(status));
}

}  // namespace kt_inverse
