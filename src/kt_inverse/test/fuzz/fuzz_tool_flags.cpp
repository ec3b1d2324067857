// Fuzzes the command-line flag parsers of kt_forward, kt_ik and kt_dataset (one argument per input line). Each
// returns a usage error or options that are valid; for accepted simulator flags the tools' solver is built, which
// must stay within the driver's memory bound (a huge --nodes once overflowed in TwoStageSolver's reserve()).
#include <string>

#include "ik_cli.hpp"
#include "kt_common/testing/fuzz_driver.hpp"
#include "kt_cosserat_sim/dataset_cli.hpp"
#include "kt_cosserat_sim/forward_cli.hpp"
#include "kt_cosserat_sim/forward_solver.hpp"

namespace {

// The solver kt_forward / kt_ik / kt_dataset build from accepted flags.
void buildSolver(const kt_cosserat_sim::cli::ModelFlags& flags) {
  if (auto problem = flags.validate()) throw kt_common::fuzz::Finding("flags accepted although invalid: " + *problem);
  kt_cosserat_sim::makeForwardSolver(flags.model(), flags.solverOptions());
}

}  // namespace

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "tool_flags";
  target.dictionary = {"--nodes",
                       "--nodes=",
                       "--gravity",
                       "--fluid-density",
                       "--max-tension",
                       "--extensible",
                       "--model",
                       "--variant",
                       "--episodes",
                       "--steps",
                       "--seed",
                       "--mode",
                       "walk",
                       "uniform",
                       "--step",
                       "--threads",
                       "--out",
                       "--quiet",
                       "--help",
                       "-h",
                       "=",
                       "nan",
                       "inf",
                       "1e308",
                       "-1",
                       "0",
                       "2147483647",
                       "2147483648",
                       "18446744073709551616",
                       "1e-320",
                       "stream",
                       "ffnn"};
  target.run = [](const std::string& input) {
    const std::vector<std::string> args = kt_common::fuzz::splitLines(input);
    bool accepted = false;
    const auto forward = kt_cosserat_sim::cli::parseForwardArgs(args);
    if (forward.error.empty() && !forward.options.help) {
      accepted = true;
      buildSolver(forward.options.model);
    }
    const auto ik = kt_inverse::cli::parseIkArgs(args);
    if (ik.error.empty() && !ik.options.help) {
      accepted = true;
      buildSolver(ik.options.model);
    }
    const auto dataset = kt_cosserat_sim::cli::parseDatasetArgs(args);
    if (dataset.error.empty() && !dataset.options.help) {
      accepted = true;
      if (auto problem = kt_cosserat_sim::cli::validate(dataset.options.config))
        throw kt_common::fuzz::Finding("kt_dataset flags accepted although invalid: " + *problem);
      buildSolver(dataset.options.config.model);
    }
    return accepted;
  };
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
