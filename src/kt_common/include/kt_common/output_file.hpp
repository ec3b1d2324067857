// The one way the command-line tools (kt_dataset, kt_evaluate, kt_bag_report, ...) write their output files, so that
// no tool destroys a file by accident:
//   - an existing output is refused unless the user said --force (OutputTarget::force);
//   - a target that is not a regular file (a device such as /dev/full, a FIFO, a directory, a socket) is refused
//     even with --force: renaming over it would replace the device node, writing into it would lose the output;
//   - a target that is a symbolic link (dangling or not) is refused, even with --force: writing through it would
//     change a file the user did not name, replacing it would silently turn their link into a file;
//   - an output that is one of the tool's inputs (same device and inode after following links, or the same path) is
//     refused, even with --force, and so is an output that is another output of the same tool (OutputTarget::
//     other_outputs: `--out f --report f`);
//   - the content goes to a temporary file of a unique name in the target's folder (mkstemp: created anew, never
//     through an existing file or link of that name), which is renamed onto the target only when every byte is
//     written and synced: a failed write (a full disk, RLIMIT_FSIZE) leaves the old file as it was, removes the
//     temporary and is reported as std::runtime_error naming the file and the system's reason. SIGXFSZ is ignored
//     while writing, so that exceeding `ulimit -f` is that error (EFBIG), not a kill that leaves the temporary
//     behind.
// Checks are made twice: by outputProblem() before the tool starts its work (so that a long computation is not
// thrown away at the end), and again at the rename (without --force the file is linked, not renamed, onto the
// target, so a file that appeared meanwhile is not replaced either).
// ROS-free, POSIX only.
#pragma once

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace kt_common {

struct OutputTarget {
  std::string path;
  bool force = false;                           // replace an existing regular file
  std::vector<std::string> inputs;              // files the tool reads; the output may be none of them
  bool create_folders = false;                  // create missing parent folders (removed again when the write fails)
  std::vector<std::string> other_outputs = {};  // the tool's other output files; the output may be none of them
};

// Why target.path must not be written, or nothing when it may be.
std::optional<std::string> outputProblem(const OutputTarget& target);

// Writes target.path: `fill` gets the name of the temporary file (it exists, empty, in the target's folder) and
// writes the whole content to it by name (for libraries that open files themselves, such as libpng); it reports a
// failure by throwing. Throws std::runtime_error("cannot write PATH: ...") on any failure, after removing the
// temporary file and any folder it created.
void writeOutputFile(const OutputTarget& target, const std::function<void(const std::string& temporary)>& fill);

// The same for content produced on a stream (held in memory until the end).
void writeOutputStream(const OutputTarget& target, const std::function<void(std::ostream& out)>& fill);

// The same for content already in memory.
void writeOutputBytes(const OutputTarget& target, const std::string& bytes);

// The --force line of a tool's --help, aligned with the other flags.
std::string forceFlagHelp();

}  // namespace kt_common
