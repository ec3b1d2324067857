// A deterministic mutation fuzzer for the parsers of the workspace, built with AddressSanitizer + UBSan
// (KT_SANITIZE, tools/sanitize.sh). No coverage feedback, no clang needed: each run executes the seed corpus as it
// is, then a fixed number of mutations of it (bit flips, byte sets, inserts, deletes, duplicated ranges, splices,
// truncations, interesting 8/16/32-bit integers and float32 values at 4-byte field offsets and anywhere, the target's
// dictionary tokens) drawn from a fixed seed, so the same command runs the same inputs every time.
//
// A finding ends the run with a non-zero exit status after writing the input to the findings folder and printing
// its path and bytes: a sanitizer report (ASan's death callback, UBSan's abort()), an exception that escapes the
// target (it catches only the errors its parser documents), a property the target checks that fails (thrown as
// kt_common::fuzz::Finding), an input that runs longer than --timeout-ms, or one that allocates more than
// --max-alloc-mb in total (a malloc hook of the sanitizer's allocator; ASan's max_allocation_size_mb bounds single
// blocks).
//
//   fuzz_<target> --corpus DIR --iterations N [--seed S] [--timeout-ms T] [--max-alloc-mb M] [--findings DIR]
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_common {
namespace fuzz {

// A property of an accepted input that does not hold (e.g. a parsed tension that is not finite).
class Finding : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

struct Target {
  std::string name;
  // Tokens the mutator inserts or writes over the input (number spellings, separators, flag names).
  std::vector<std::string> dictionary;
  // Runs one input; returns whether the parser accepted it (counted for the summary line). Anything it throws is
  // a finding.
  std::function<bool(const std::string& input)> run;
};

// Splits at '\n', keeping empty pieces (the line parsers see each line as the tools read them).
std::vector<std::string> splitLines(const std::string& text);

// For the readers of files: a path of this process's own in the temporary folder (kt_fuzz_<pid>_<name>), removed when
// fuzzMain returns, and the input written as the whole of such a file (std::runtime_error if it cannot be).
std::string scratchPath(const std::string& name);
void writeScratchFile(const std::string& path, const std::string& input);

// The fuzzer's main(): parses the arguments above, runs the seeds and the mutations, prints one summary line.
// Returns 0 when nothing was found, 1 on a finding or a usage error.
int fuzzMain(int argc, char** argv, const Target& target);

}  // namespace fuzz
}  // namespace kt_common
