// The package's figure scripts (scripts/kt_plot_*, matplotlib) run from its C++ tools (kt_evaluate's Fig. 5,
// kt_train's loss history), and the package's files as an installed tool finds them.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace kt_inverse {

/// A file of the package seen from the running executable: `relative` to the executable's folder when it exists
/// there (the install space: <prefix>/lib/kt_inverse/ beside the scripts, ../../share/kt_inverse/ for the data), else
/// `source`, the file in the package's source folder (the devel space).
std::string installedOrSource(const std::string& relative, const std::string& source);

/// The path of the package's script `name`: beside the running executable when it is there (the install space,
/// whose lib/kt_inverse/ holds both), else in the package's scripts/ folder (the devel space).
std::string figureScriptPath(const std::string& name);

/// Runs `script` with `arguments` (its stdout and stderr the tool's) and waits for it. Nothing when it exited with
/// status 0, else why not: it could not be started (no such script, no /usr/bin/python3), it exited with another
/// status (its own message then is on stderr), or a signal ended it.
std::optional<std::string> runFigureScript(const std::string& script, const std::vector<std::string>& arguments);

}  // namespace kt_inverse
