// kt_ik: inverse kinematics with a trained model, closed through the simulator. See ik_cli.hpp for the contract.
#include <exception>
#include <iostream>

#include "ik_cli.hpp"

int main(int argc, char** argv) {
  namespace cli = kt_inverse::cli;
  std::ios::sync_with_stdio(false);
  const std::string program = argc > 0 ? argv[0] : "kt_ik";
  const cli::IkArgs args = cli::parseIkArgs(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc));
  if (args.options.help) {
    std::cout << cli::ikUsage(program);
    return 0;
  }
  if (!args.error.empty()) return kt_common::cli::usageError(std::cerr, program, args.error);
  if (auto warning = args.options.model.accuracyWarning()) std::cerr << program << ": warning: " << *warning << '\n';
  try {
    std::string note;
    const auto [path, kind] = cli::resolveModel(args.options, &note);
    if (!note.empty()) std::cerr << program << ": " << note << "; --model chooses another\n";
    kt_inverse::IkRollout rollout = cli::makeIkRollout(kt_inverse::loadPredictor(path, kind), args.options);
    return cli::runIk(rollout, std::cin, std::cout, std::cerr, args.options.nearest, args.options.print_commands);
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return 1;
  }
}
