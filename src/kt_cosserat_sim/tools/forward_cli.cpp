#include "kt_cosserat_sim/forward_cli.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <cstdio>
#include <istream>
#include <ostream>
#include <sstream>

namespace kt_cosserat_sim {
namespace cli {

ForwardArgs parseForwardArgs(const std::vector<std::string>& args) {
  ForwardArgs result;
  result.error = parseToolArgs(args, result.options.model, result.options.help, [&](kt_common::cli::ArgParser& parser) {
    parser.flag("--backbone", result.options.backbone);
    parser.flag("--print-limb", result.options.print_limb);
  });
  return result;
}

std::string forwardUsage(const std::string& program) {
  std::ostringstream out;
  out << "usage: " << program << " [options] < tensions.txt\n"
      << "\n"
      << "Forward kinematics of the four-tendon Cosserat limb. Reads one configuration per line from stdin,\n"
      << "\"T1 T2 T3 T4\" (tendon tensions in N, whitespace-separated), and prints the tip \"x y z\" in metres in\n"
      << "limb_base, one line per good configuration, 12 significant digits. Blank lines and '#' comments are\n"
      << "skipped. Successive lines warm-start the solver and, with tendon friction, carry the friction state:\n"
      << "each tendon pulled when its tension rose, released when it fell, its last direction when unchanged,\n"
      << "and the tension it sticks at where it does not slide (limb_model.md).\n"
      << "\n"
      << "options:\n"
      << modelFlagsHelp()
      << "  --backbone             print every backbone node instead of the tip: one \"x y z\" line per node,\n"
      << "                         base to tip, then an empty line, per configuration\n"
      << "  --print-limb           print the limb file of the run (--limb with the flags applied) and exit\n"
      << "  --help                 print this help and exit\n"
      << "\n"
      << "A malformed line, a non-finite, negative or above --max-tension tension, or a failed solve prints\n"
      << "\"line N: <problem>\" on stderr and skips that line.\n"
      << "exit status: 0 all lines good, 2 some lines rejected or failed, 1 usage error.\n";
  return out.str();
}

TensionLine parseTensionLine(const std::string& line, double max_tension) {
  TensionLine result;
  std::string text = line.substr(0, line.find('#'));
  if (!text.empty() && text.back() == '\r') text.pop_back();
  std::istringstream fields(text);
  std::vector<std::string> tokens;
  for (std::string token; fields >> token;) tokens.push_back(token);
  if (tokens.empty()) return result;  // blank or comment-only: skipped

  result.kind = TensionLine::Kind::kError;
  if (tokens.size() != static_cast<std::size_t>(kTendonCount)) {
    result.problem = "expected 4 tensions \"T1 T2 T3 T4\", got " + std::to_string(tokens.size()) + " field" +
                     (tokens.size() == 1 ? "" : "s");
    return result;
  }
  for (int i = 0; i < kTendonCount; ++i) {
    const std::string& token = tokens[static_cast<std::size_t>(i)];
    const std::optional<double> value = kt_common::parseDouble(token);
    if (!value) {
      result.problem = "tension of tendon " + std::to_string(i + 1) + " ('" + token + "') is not a number";
      return result;
    }
    result.tensions(i) = *value;  // may be inf or nan; rejected below with the solver's own rule
  }
  if (auto problem = validateTensions(result.tensions, max_tension)) {
    result.problem = *problem;
    return result;
  }
  result.kind = TensionLine::Kind::kTensions;
  return result;
}

std::string formatPoint(const Eigen::Vector3d& point) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "%.12g %.12g %.12g", point.x(), point.y(), point.z());
  return buffer;
}

int runForward(const ForwardOptions& options, std::istream& in, std::ostream& out, std::ostream& err) {
  const LimbFile limb = options.model.effectiveLimb();
  auto solver = makeForwardSolver(limb.model, limb.solver, limb.solver_kind);
  int status = 0;
  long line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const TensionLine parsed = parseTensionLine(line, limb.model.max_tension);
    if (parsed.kind == TensionLine::Kind::kSkip) continue;
    if (parsed.kind == TensionLine::Kind::kError) {
      err << "line " << line_number << ": " << parsed.problem << '\n' << std::flush;
      status = 2;
      continue;
    }
    const RodSolution solution = solver->solve(parsed.tensions);
    if (!solution.converged || solution.p.empty()) {
      err << "line " << line_number << ": "
          << (solution.message.empty() ? std::string(toString(solution.status)) : solution.message) << '\n'
          << std::flush;
      status = 2;
      continue;
    }
    if (options.backbone) {
      for (const Eigen::Vector3d& p : solution.p) out << formatPoint(p) << '\n';
      out << '\n';
    } else {
      out << formatPoint(solution.tipPosition()) << '\n';
    }
    out.flush();
  }
  return status;
}

}  // namespace cli
}  // namespace kt_cosserat_sim
