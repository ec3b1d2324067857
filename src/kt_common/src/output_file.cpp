#include "kt_common/output_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace kt_common {
namespace {

namespace fs = std::filesystem;

std::string systemError(int error) { return std::strerror(error); }

const char* fileKind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISREG(mode)) return "a regular file";
  return "not a regular file";
}

// The folder the target lives in ("." for a bare file name).
fs::path folderOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

// The same file: the same inode (links, hard links, bind mounts) or, for files that do not exist, the same path.
bool sameFile(const std::string& a, const std::string& b) {
  struct stat sa {};
  struct stat sb {};
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0) {
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  }
  std::error_code ea, eb;
  const fs::path ca = fs::weakly_canonical(a, ea), cb = fs::weakly_canonical(b, eb);
  return !ea && !eb && ca == cb;
}

// The missing folders above `path`, outermost first; the first existing ancestor must be a writable directory.
std::optional<std::string> missingFolders(const std::string& path, bool create, std::vector<fs::path>& missing) {
  fs::path folder = folderOf(path);
  for (;;) {
    struct stat s {};
    if (::stat(folder.c_str(), &s) == 0) {
      if (!S_ISDIR(s.st_mode)) return "the folder " + folder.string() + " is " + fileKind(s.st_mode);
      if (::access(folder.c_str(), W_OK | X_OK) != 0) {
        return "the folder " + folder.string() + " is not writable (" + systemError(errno) + ")";
      }
      return std::nullopt;
    }
    if (errno != ENOENT) return "cannot access the folder " + folder.string() + ": " + systemError(errno);
    if (!create) return "the folder " + folder.string() + " does not exist";
    missing.insert(missing.begin(), folder);
    const fs::path parent = folder.parent_path();
    folder = parent.empty() ? fs::path(".") : parent;
  }
}

// Restores SIGXFSZ's disposition when the write is over.
class IgnoreFileSizeSignal {
 public:
  IgnoreFileSizeSignal() {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    active_ = ::sigaction(SIGXFSZ, &ignore, &previous_) == 0;
  }
  ~IgnoreFileSizeSignal() {
    if (active_) ::sigaction(SIGXFSZ, &previous_, nullptr);
  }
  IgnoreFileSizeSignal(const IgnoreFileSizeSignal&) = delete;
  IgnoreFileSizeSignal& operator=(const IgnoreFileSizeSignal&) = delete;

 private:
  struct sigaction previous_ {};
  bool active_ = false;
};

mode_t newFileMode() {
  const mode_t mask = ::umask(0);  // umask can only be read by setting it
  ::umask(mask);
  return 0666 & ~mask;
}

void writeAll(int fd, const std::string& bytes) {
  const char* data = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(systemError(errno));
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
}

// Moves the finished temporary onto the target: without force by link() (fails if the target appeared meanwhile),
// with force by rename(); file systems without hard links fall back to rename() after a last check.
void publish(const std::string& temporary, const OutputTarget& target) {
  if (target.force) {
    if (::rename(temporary.c_str(), target.path.c_str()) != 0) throw std::runtime_error(systemError(errno));
    return;
  }
  if (::link(temporary.c_str(), target.path.c_str()) == 0) {
    ::unlink(temporary.c_str());
    return;
  }
  const int error = errno;
  if (error == EEXIST) throw std::runtime_error("it appeared while writing (use --force to replace it)");
  if (error != EPERM && error != ENOTSUP && error != EOPNOTSUPP && error != EXDEV) {
    throw std::runtime_error(systemError(error));
  }
  if (auto problem = outputProblem(target)) throw std::runtime_error(*problem);
  if (::rename(temporary.c_str(), target.path.c_str()) != 0) throw std::runtime_error(systemError(errno));
}

// The common path of every write: checks, the temporary (open as `fd`, empty), `fill`, sync, close, publish.
void writeThroughTemporary(const OutputTarget& target,
                           const std::function<void(int fd, const std::string& temporary)>& fill) {
  const std::string prefix = "cannot write " + target.path + ": ";
  if (auto problem = outputProblem(target)) throw std::runtime_error(prefix + *problem);
  std::vector<fs::path> missing;
  (void)missingFolders(target.path, target.create_folders, missing);
  std::vector<fs::path> created;
  auto removeCreatedFolders = [&] {
    for (auto folder = created.rbegin(); folder != created.rend(); ++folder) ::rmdir(folder->c_str());
  };
  for (const fs::path& folder : missing) {
    if (::mkdir(folder.c_str(), 0777) != 0 && errno != EEXIST) {
      const int error = errno;
      removeCreatedFolders();
      throw std::runtime_error(prefix + "cannot create the folder " + folder.string() + ": " + systemError(error));
    }
    created.push_back(folder);
  }

  std::string temporary =
      (folderOf(target.path) / ("." + fs::path(target.path).filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(temporary.data());
  if (fd < 0) {
    const int error = errno;
    removeCreatedFolders();
    throw std::runtime_error(prefix + "cannot create a temporary file in " + folderOf(target.path).string() + ": " +
                             systemError(error));
  }
  bool open = true;
  try {
    const IgnoreFileSizeSignal no_kill;
    if (::fchmod(fd, newFileMode()) != 0) throw std::runtime_error(systemError(errno));
    fill(fd, temporary);
    if (::fsync(fd) != 0) throw std::runtime_error(systemError(errno));
    open = false;
    if (::close(fd) != 0) throw std::runtime_error(systemError(errno));
    publish(temporary, target);
  } catch (const std::exception& e) {
    if (open) ::close(fd);
    ::unlink(temporary.c_str());
    removeCreatedFolders();
    throw std::runtime_error(prefix + e.what());
  }
}

}  // namespace

std::optional<std::string> outputProblem(const OutputTarget& target) {
  if (target.path.empty()) return std::string("no output file name given");
  for (const std::string& input : target.inputs) {
    if (!input.empty() && sameFile(target.path, input)) {
      return target.path + " is the input " + input + "; refusing to overwrite it";
    }
  }
  for (const std::string& other : target.other_outputs) {
    if (!other.empty() && sameFile(target.path, other)) {
      return "the outputs " + target.path + " and " + other + " are the same file; give each output its own file";
    }
  }
  struct stat s {};
  if (::lstat(target.path.c_str(), &s) == 0) {
    if (S_ISLNK(s.st_mode)) {
      return target.path + " is a symbolic link; refusing to write through it or replace it (name the file itself)";
    }
    if (!S_ISREG(s.st_mode)) {
      return target.path + " is " + fileKind(s.st_mode) + ", not a regular file; refusing to replace it";
    }
    if (!target.force) return target.path + " exists (use --force to replace it)";
  } else if (errno != ENOENT) {
    return "cannot access " + target.path + ": " + systemError(errno);
  }
  std::vector<fs::path> missing;
  return missingFolders(target.path, target.create_folders, missing);
}

void writeOutputFile(const OutputTarget& target, const std::function<void(const std::string& temporary)>& fill) {
  writeThroughTemporary(target, [&](int, const std::string& temporary) { fill(temporary); });
}

void writeOutputBytes(const OutputTarget& target, const std::string& bytes) {
  writeThroughTemporary(target, [&](int fd, const std::string&) { writeAll(fd, bytes); });
}

void writeOutputStream(const OutputTarget& target, const std::function<void(std::ostream& out)>& fill) {
  std::ostringstream content;
  fill(content);
  writeOutputBytes(target, content.str());
}

std::string forceFlagHelp() {
  return "  --force                replace existing output files (never devices, FIFOs or inputs)\n";
}

}  // namespace kt_common
