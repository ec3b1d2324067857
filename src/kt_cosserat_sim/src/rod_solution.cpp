#include "kt_cosserat_sim/rod_solution.hpp"

namespace kt_cosserat_sim {

const char* toString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kNotConverged: return "not converged";
    case SolveStatus::kInvalidInput: return "invalid input";
    case SolveStatus::kExtensibleLawInvalid: return "extensible law out of range";
  }
  return "unknown";
}

}  // namespace kt_cosserat_sim
