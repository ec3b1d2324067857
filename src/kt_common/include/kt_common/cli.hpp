// The command-line parser of the tools (CLI11 underneath): each tool declares its options with what to do with
// their value; parse() reads the arguments in order and stops at the first problem, worded the same in every tool.
//
// Rules shared by every tool:
//   "--name VALUE" and "--name=VALUE" (an empty "--name=" is the value ""); the argument after an option that
//   takes a value is its value, even when it starts with '-' ("--gravity -1" is the value -1).
//   A flag given a value ("--force=yes", "--force=") is "--force takes no value".
//   "--help" / "-h" set the help request and parsing goes on: a problem after it still ends the parse (the tool
//   prints its help, the help request winning), a problem before it is reported instead.
//   Anything else starting with '-' is "unknown option '--name'" (without its "=VALUE"); a word that is no option
//   goes to the tool's positional handler, or is "unexpected argument 'word'" without one.
#pragma once

#include <functional>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_common {
namespace cli {

// A bad argument, thrown by an option's handler; its message is the whole problem ("--nodes: '1' is not ...").
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ArgParser {
 public:
  using ValueHandler = std::function<void(const std::string& value)>;

  ArgParser();
  ~ArgParser();
  ArgParser(const ArgParser&) = delete;
  ArgParser& operator=(const ArgParser&) = delete;

  // An option with one value; `handle` checks and stores it (throwing UsageError). A missing value at the end of
  // the arguments is `missing` (default: "NAME needs a value").
  void option(const std::string& name, ValueHandler handle, const std::string& missing = {});
  // An option without value.
  void flag(const std::string& name, std::function<void()> handle);
  void flag(const std::string& name, bool& target);
  // The arguments that are no option, in order; `is_positional` says which leftover arguments those are (default:
  // those not starting with '-').
  void positionals(ValueHandler handle, std::function<bool(const std::string&)> is_positional = {});
  // The message for an argument that is neither an option nor a positional (default: "unknown option '--name'"
  // or "unexpected argument 'word'").
  void unknownMessage(std::function<std::string(const std::string& argument)> message);

  // Parses argv without the program name; returns the first problem, empty when every argument is good. `help` is
  // set by --help / -h.
  std::string parse(const std::vector<std::string>& args, bool& help);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// `handle` for an option whose empty value ("--name=" or "--name ''") is refused as a missing one: "NAME needs a
// value".
ArgParser::ValueHandler nonEmpty(const std::string& name, ArgParser::ValueHandler handle);

// "PROGRAM: MESSAGE" and "Try 'PROGRAM --help'." on `err`; returns 1, the tools' exit status for a usage error.
int usageError(std::ostream& err, const std::string& program, const std::string& message);

}  // namespace cli
}  // namespace kt_common
