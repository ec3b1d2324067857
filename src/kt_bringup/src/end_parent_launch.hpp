// Ending the roslaunch that started a node, as Ctrl-C does. roslaunch has no clean way for a node to end a launch:
// a `required` node's exit ends it with a red "REQUIRED process has died" even when the node succeeded.
#pragma once

#include <string>

namespace kt_bringup {

// SIGINT to the parent process when it is roslaunch (its command line names it); anything else is left alone and
// warned about. True when roslaunch was signalled. `node` names the caller in the log lines.
bool endParentLaunch(const std::string& node);

// After endParentLaunch: waits (at most `timeout` s) until roslaunch stops this node, so that the node is still
// alive when roslaunch's process monitor shuts down and its exit is not reported as a death.
void waitForLaunchShutdown(double timeout);

}  // namespace kt_bringup
