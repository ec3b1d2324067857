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
    if (auto problem = cli::saveExperienceProblem(args.options)) {
      std::cerr << program << ": " << *problem << '\n';
      return 1;
    }
    kt_inverse::IkRollout rollout = cli::makeIkRollout(kt_inverse::loadPredictor(path, kind), args.options);
    if (auto problem = cli::learnExperience(rollout, args.options, note)) {
      std::cerr << program << ": " << *problem << '\n';
      return 1;
    }
    if (!note.empty()) std::cerr << program << ": " << note << '\n';
    const int status =
        cli::runIk(rollout, std::cin, std::cout, std::cerr, args.options.nearest, args.options.print_commands);
    cli::saveExperience(rollout, args.options);
    return status;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return 1;
  }
}
