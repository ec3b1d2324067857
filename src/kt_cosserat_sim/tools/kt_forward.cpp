// kt_forward: forward kinematics of the limb as a filter. See forward_cli.hpp for the contract.
#include "kt_cosserat_sim/forward_cli.hpp"

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  namespace cli = kt_cosserat_sim::cli;
  std::ios::sync_with_stdio(false);
  const std::string program = argc > 0 ? argv[0] : "kt_forward";
  const cli::ForwardArgs args = cli::parseForwardArgs(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc));
  if (args.options.help) {
    std::cout << cli::forwardUsage(program);
    return 0;
  }
  if (!args.error.empty()) return kt_common::cli::usageError(std::cerr, program, args.error);
  if (args.options.print_limb) {
    std::cout << kt_cosserat_sim::toLimbYaml(args.options.model.effectiveLimb());
    return 0;
  }
  if (auto warning = args.options.model.accuracyWarning()) std::cerr << program << ": warning: " << *warning << '\n';
  try {
    return cli::runForward(args.options, std::cin, std::cout, std::cerr);
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return 1;
  }
}
