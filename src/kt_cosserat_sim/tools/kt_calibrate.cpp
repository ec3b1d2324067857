// kt_calibrate: fits the limb model to measured tips. See calibrate_cli.hpp and docs/calibration.md.
#include "calibrate_cli.hpp"

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  namespace cli = kt_cosserat_sim::cli;
  const std::string program = argc > 0 ? argv[0] : "kt_calibrate";
  const cli::CalibrateArgs args =
      cli::parseCalibrateArgs(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc));
  if (args.options.help) {
    std::cout << cli::calibrateUsage(program);
    return 0;
  }
  if (!args.error.empty()) return kt_common::cli::usageError(std::cerr, program, args.error);
  if (auto warning = args.options.model.accuracyWarning()) std::cerr << program << ": warning: " << *warning << '\n';
  try {
    return cli::runCalibrate(args.options, std::cout, std::cerr);
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return 2;
  }
}
