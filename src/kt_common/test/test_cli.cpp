// The tools' command-line parser: the shared rules of kt_common/cli.hpp, on a parser with one option of each kind.
#include "kt_common/cli.hpp"
#include "kt_common/numbers.hpp"

#include <gtest/gtest.h>

#include <sstream>

using kt_common::cli::ArgParser;
using kt_common::cli::UsageError;

namespace {

struct Parsed {
  std::string error;
  bool help = false, force = false;
  std::vector<std::string> gravity, files;
};

Parsed parse(const std::vector<std::string>& args, bool with_positionals = false) {
  Parsed parsed;
  ArgParser parser;
  parser.option("--gravity", [&](const std::string& text) {
    if (!kt_common::parseFiniteDouble(text)) throw UsageError("--gravity: '" + text + "' is not a finite number");
    parsed.gravity.push_back(text);
  });
  parser.flag("--force", parsed.force);
  if (with_positionals) parser.positionals([&](const std::string& file) { parsed.files.push_back(file); });
  parsed.error = parser.parse(args, parsed.help);
  return parsed;
}

}  // namespace

TEST(ArgParser, ReadsValuesInBothSpellingsAndFlags) {
  const Parsed parsed = parse({"--gravity", "-1", "--gravity=2", "--force"});
  EXPECT_EQ("", parsed.error);
  EXPECT_EQ((std::vector<std::string>{"-1", "2"}), parsed.gravity);
  EXPECT_TRUE(parsed.force);
  EXPECT_FALSE(parsed.help);
  // The argument after an option is its value, whatever it looks like.
  EXPECT_EQ("--gravity: '--force' is not a finite number", parse({"--gravity", "--force"}).error);
  EXPECT_EQ("--gravity: '' is not a finite number", parse({"--gravity="}).error);
  EXPECT_EQ("--gravity: '1=2' is not a finite number", parse({"--gravity=1=2"}).error);
  EXPECT_EQ("--gravity: '-h' is not a finite number", parse({"--gravity", "-h"}).error);
  EXPECT_EQ("--gravity: '--frobnicate=3' is not a finite number", parse({"--gravity", "--frobnicate=3"}).error);
}

TEST(ArgParser, ReportsTheFirstProblemInTheOrderOfTheArguments) {
  EXPECT_EQ("--gravity needs a value", parse({"--gravity"}).error);
  EXPECT_EQ("--force takes no value", parse({"--force=yes"}).error);
  EXPECT_EQ("--force takes no value", parse({"--force="}).error);
  EXPECT_EQ("unknown option '--frobnicate'", parse({"--frobnicate=3", "--gravity", "x"}).error);
  EXPECT_EQ("--gravity: 'x' is not a finite number", parse({"--gravity", "x", "--frobnicate"}).error);
  EXPECT_EQ("unknown option '-x'", parse({"-x", "--gravity"}).error);
  EXPECT_EQ("unknown option '--'", parse({"--", "--gravity", "1"}).error);
  EXPECT_EQ("unexpected argument 'stray'", parse({"stray", "--force=1"}).error);
  EXPECT_EQ("unknown option '-1'", parse({"-1"}).error);
}

TEST(ArgParser, SaysAMissingValueInTheOptionsOwnWords) {
  ArgParser parser;
  parser.option(
      "--limb", [](const std::string&) {}, "--limb needs a limb file");
  bool help = false;
  EXPECT_EQ("--limb needs a limb file", parser.parse({"--limb"}, help));
  ArgParser other;
  other.option("--csv", kt_common::cli::nonEmpty("--csv", [](const std::string&) {}));
  EXPECT_EQ("--csv needs a value", other.parse({"--csv="}, help));
}

TEST(ArgParser, HelpWinsOverLaterProblemsOnly) {
  const Parsed later = parse({"--help", "--frobnicate"});
  EXPECT_TRUE(later.help);
  EXPECT_EQ("unknown option '--frobnicate'", later.error);
  const Parsed earlier = parse({"--frobnicate", "-h"});
  EXPECT_FALSE(earlier.help);
  EXPECT_EQ("unknown option '--frobnicate'", earlier.error);
  EXPECT_TRUE(parse({"-h"}).help);
  EXPECT_EQ("unknown option '-hx'", parse({"-hx"}).error);
}

TEST(ArgParser, HandsPositionalsOverInOrder) {
  const Parsed parsed = parse({"a", "--gravity", "1", "b"}, true);
  EXPECT_EQ("", parsed.error);
  EXPECT_EQ((std::vector<std::string>{"a", "b"}), parsed.files);
  EXPECT_EQ("unknown option '--frobnicate'", parse({"a", "--frobnicate"}, true).error);
}

TEST(UsageError, SaysTheProblemAndWhereTheHelpIs) {
  std::ostringstream err;
  EXPECT_EQ(1, kt_common::cli::usageError(err, "kt_tool", "--gravity needs a value"));
  EXPECT_EQ("kt_tool: --gravity needs a value\nTry 'kt_tool --help'.\n", err.str());
}
