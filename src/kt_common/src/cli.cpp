#include "kt_common/cli.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <map>
#include <ostream>
#include <set>

namespace kt_common {
namespace cli {

namespace {

// CLI11 reads "--force=" as a bare "--force"; a flag's inline value, refused whatever it is, reaches it as this.
const char* const kFlagValue = "given";

std::string defaultUnknownMessage(const std::string& argument) {
  if (argument.rfind("-", 0) != 0) return "unexpected argument '" + argument + "'";
  const bool is_long = argument.size() > 2 && argument.compare(0, 2, "--") == 0;
  return "unknown option '" + (is_long ? argument.substr(0, argument.find('=')) : argument) + "'";
}

}  // namespace

struct ArgParser::Impl {
  CLI::App app;
  std::map<std::string, std::string> valued;  // name: the problem when its value is missing
  std::set<std::string> flags;
  ValueHandler positional;
  std::function<bool(const std::string&)> is_positional = [](const std::string& a) { return a.rfind("-", 0) != 0; };
  std::function<std::string(const std::string&)> unknown = defaultUnknownMessage;
  bool* help = nullptr;
  std::size_t leftovers_done = 0;

  // The arguments CLI11 left over since the last call, in order: positionals to their handler, anything else the
  // problem it is. Called before each option is handled, so that problems come in the order of the arguments.
  void takeLeftovers() {
    const std::vector<std::string> rest = app.remaining();
    while (leftovers_done < rest.size()) {
      const std::string& argument = rest[leftovers_done++];
      if (!positional || !is_positional(argument)) throw UsageError(unknown(argument));
      positional(argument);
    }
  }

  // "--name=VALUE" of an option with a value as two arguments (CLI11 would take "--name=" as "--name" and the next
  // argument); a value (the argument after such an option) is left as it is.
  std::vector<std::string> split(const std::vector<std::string>& args) const {
    std::vector<std::string> out;
    bool value_next = false;
    for (const std::string& arg : args) {
      if (value_next || arg.size() <= 2 || arg.compare(0, 2, "--") != 0) {
        // "-h" is --help; CLI11's short options would also read "-hx" as "-h -x"
        out.push_back(!value_next && arg == "-h" ? "--help" : arg);
        value_next = false;
        continue;
      }
      const std::size_t equals = arg.find('=');
      const std::string name = arg.substr(0, equals);
      if (equals == std::string::npos) {
        value_next = valued.count(name) > 0;
        out.push_back(arg);
      } else if (valued.count(name)) {
        out.push_back(name);
        out.push_back(arg.substr(equals + 1));
      } else {
        out.push_back(flags.count(name) ? name + "=" + kFlagValue : arg);
      }
    }
    return out;
  }
};

ArgParser::ArgParser() : impl_(std::make_unique<Impl>()) {
  impl_->app.set_help_flag();
  impl_->app.allow_extras();
  flag("--help", [this] { *impl_->help = true; });
}

ArgParser::~ArgParser() = default;

void ArgParser::option(const std::string& name, ValueHandler handle, const std::string& missing) {
  impl_->valued[name] = missing.empty() ? name + " needs a value" : missing;
  impl_->app
      .add_option(name,
                  [this, handle](const CLI::results_t& results) {
                    impl_->takeLeftovers();
                    handle(results.front());
                    return true;
                  })
      ->trigger_on_parse();
}

void ArgParser::flag(const std::string& name, std::function<void()> handle) {
  impl_->flags.insert(name);
  impl_->app
      .add_option(name,
                  [this, name, handle](const CLI::results_t& results) {
                    impl_->takeLeftovers();
                    if (results.back() == kFlagValue) throw UsageError(name + " takes no value");
                    handle();
                    return true;
                  })
      ->expected(0)
      ->trigger_on_parse();
}

void ArgParser::flag(const std::string& name, bool& target) {
  flag(name, [&target] { target = true; });
}

void ArgParser::positionals(ValueHandler handle, std::function<bool(const std::string&)> is_positional) {
  impl_->positional = std::move(handle);
  if (is_positional) impl_->is_positional = std::move(is_positional);
}

void ArgParser::unknownMessage(std::function<std::string(const std::string& argument)> message) {
  impl_->unknown = std::move(message);
}

std::string ArgParser::parse(const std::vector<std::string>& args, bool& help) {
  impl_->help = &help;
  std::vector<std::string> reversed = impl_->split(args);
  std::reverse(reversed.begin(), reversed.end());  // CLI11 takes the arguments last first
  const std::string last = reversed.empty() ? std::string() : reversed.front();
  try {
    impl_->app.parse(reversed);
    impl_->takeLeftovers();
  } catch (const UsageError& e) {
    return e.what();
  } catch (const CLI::ArgumentMismatch& e) {
    // Only at the end of the arguments: the last one is an option without its value.
    try {
      impl_->takeLeftovers();
    } catch (const UsageError& problem) {
      return problem.what();
    }
    const auto option = impl_->valued.find(last);
    return option != impl_->valued.end() ? option->second : e.what();
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return {};
}

ArgParser::ValueHandler nonEmpty(const std::string& name, ArgParser::ValueHandler handle) {
  return [name, handle](const std::string& value) {
    if (value.empty()) throw UsageError(name + " needs a value");
    handle(value);
  };
}

int usageError(std::ostream& err, const std::string& program, const std::string& message) {
  err << program << ": " << message << "\nTry '" << program << " --help'.\n";
  return 1;
}

}  // namespace cli
}  // namespace kt_common
