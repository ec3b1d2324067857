// Fuzzes the limb file reader (parseLimbYaml: yaml-cpp and the rosparam number rules of limb_file.cpp). Each input
// is refused with a LimbFileError or gives a limb that validates, that the writer reproduces exactly (parse, write,
// parse again: the same text) and whose solver can be made within the driver's memory bound.
#include <string>

#include "kt_common/testing/fuzz_driver.hpp"
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_file.hpp"

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "limb_file";
  target.dictionary = {"geometry:\n",
                       "material:\n",
                       "environment:\n",
                       "solver:\n",
                       "  length: ",
                       "  tendon_angles: ",
                       "  youngs_modulus: ",
                       "  gravity_direction: ",
                       "axial_law: ",
                       "max_tension: ",
                       "  nodes: ",
                       "  method: ",
                       "shooting",
                       "extensible",
                       "[",
                       "]",
                       "{",
                       "}",
                       ", ",
                       ": ",
                       "\n",
                       "  ",
                       "- ",
                       "&a ",
                       "*a",
                       "!!float ",
                       "!degrees ",
                       "!radians ",
                       "deg(",
                       "rad(",
                       "pi",
                       ")",
                       "0x",
                       "0b",
                       "1_0",
                       ":59",
                       ".inf",
                       "-.inf",
                       ".nan",
                       "70e3",
                       "7.0e+4",
                       "1e-320",
                       "1e400",
                       "\"",
                       "'",
                       "#",
                       "---\n",
                       "~"};
  target.run = [](const std::string& input) {
    kt_cosserat_sim::LimbFile limb;
    try {
      limb = kt_cosserat_sim::parseLimbYaml(input, "fuzz");
    } catch (const kt_cosserat_sim::LimbFileError&) {
      return false;
    }
    if (auto problem = kt_cosserat_sim::validate(limb))
      throw kt_common::fuzz::Finding("accepted an invalid limb: " + *problem);
    const std::string written = kt_cosserat_sim::toLimbYaml(limb);
    const std::string again = kt_cosserat_sim::toLimbYaml(kt_cosserat_sim::parseLimbYaml(written, "written"));
    if (again != written)
      throw kt_common::fuzz::Finding("the written limb does not read back:\n" + written + "---\n" + again);
    kt_cosserat_sim::makeForwardSolver(limb.model, limb.solver, limb.solver_kind);
    return true;
  };
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
