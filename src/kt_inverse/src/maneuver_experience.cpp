#include "kt_inverse/maneuver_experience.hpp"

#include <array>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "kt_common/csv_reader.hpp"
#include "kt_common/numbers.hpp"

namespace kt_inverse {
namespace {

constexpr int kColumns = 35;

// F1..F4, O1..O4, x, y, z, then the Jacobian row by row: d<axis>_d<variable>.
const std::array<std::string, kColumns>& columnNames() {
  static const std::array<std::string, kColumns> names = [] {
    std::array<std::string, kColumns> n;
    const char* const variables[8] = {"F1", "F2", "F3", "F4", "O1", "O2", "O3", "O4"};
    const char* const axes[3] = {"x", "y", "z"};
    int k = 0;
    for (const char* v : variables) n[k++] = v;
    for (const char* a : axes) n[k++] = a;
    for (const char* a : axes)
      for (const char* v : variables) n[k++] = std::string("d") + a + "_d" + v;
    return n;
  }();
  return names;
}

bool isHeader(const std::vector<std::string>& fields) {
  const auto& names = columnNames();
  if (fields.size() != names.size()) return false;
  for (std::size_t k = 0; k < names.size(); ++k)
    if (fields[k] != names[k]) return false;
  return true;
}

}  // namespace

std::string formatExperience(const std::vector<SolvedManeuver>& maneuvers) {
  std::ostringstream out;
  out << "# kt_inverse maneuver experience: solved approach maneuvers [0, F + O, F] of one limb, in the planner's\n"
      << "# coordinates (F the release, O the overshoot, N), their tips (m, limb_base) and Jacobians dg/d(F, O) "
         "(m/N);\n"
      << "# ManeuverPlanner::learn checks them on its limb (kt_inverse/docs/exact_ik.md, \"Approach maneuvers\").\n";
  const auto& names = columnNames();
  for (int k = 0; k < kColumns; ++k) out << (k ? "," : "") << names[static_cast<std::size_t>(k)];
  out << '\n';
  char number[32];
  for (const SolvedManeuver& m : maneuvers) {
    Eigen::Matrix<double, kColumns, 1> row;
    row << m.release, m.overshoot, m.tip, m.jacobian.row(0).transpose(), m.jacobian.row(1).transpose(),
        m.jacobian.row(2).transpose();
    for (int k = 0; k < kColumns; ++k) {
      std::snprintf(number, sizeof number, "%.17g", row(k));
      out << (k ? "," : "") << number;
    }
    out << '\n';
  }
  return out.str();
}

std::vector<SolvedManeuver> parseExperience(std::istream& in, const std::string& source) {
  kt_common::CsvFormat format;
  format.comments = kt_common::CsvComments::kWholeLine;
  format.is_header = isHeader;
  format.header_required = true;
  // The rows, their comments and a margin of blank lines.
  format.max_lines = 2 * kMaxExperienceManeuvers + 1024;
  std::vector<SolvedManeuver> maneuvers;
  try {
    kt_common::CsvReader reader(in, source, format);
    const auto& names = columnNames();
    while (reader.next()) {
      const std::vector<std::string>& fields = reader.fields();
      const auto fail = [&](const std::string& problem) { throw ExperienceError(reader.where() + ": " + problem); };
      if (maneuvers.size() == kMaxExperienceManeuvers)
        fail("more than " + std::to_string(kMaxExperienceManeuvers) + " maneuvers");
      if (fields.size() != static_cast<std::size_t>(kColumns))
        fail("expected " + std::to_string(kColumns) + " comma-separated numbers, got " + std::to_string(fields.size()) +
             " fields");
      Eigen::Matrix<double, kColumns, 1> row;
      for (int k = 0; k < kColumns; ++k) {
        const std::string& field = fields[static_cast<std::size_t>(k)];
        const std::optional<double> value = kt_common::parseFiniteDouble(field);
        if (!value) fail(names[static_cast<std::size_t>(k)] + " ('" + field + "') is not a finite number");
        if (k < 8 && *value < 0.0) fail(names[static_cast<std::size_t>(k)] + " (" + field + " N) is negative");
        row(k) = *value;
      }
      SolvedManeuver m;
      m.release = row.segment<4>(0);
      m.overshoot = row.segment<4>(4);
      m.tip = row.segment<3>(8);
      for (int axis = 0; axis < 3; ++axis) m.jacobian.row(axis) = row.segment<8>(11 + 8 * axis).transpose();
      maneuvers.push_back(m);
    }
  } catch (const kt_common::CsvError& e) {
    throw ExperienceError(e.what());
  }
  return maneuvers;
}

std::vector<SolvedManeuver> readExperienceFile(const std::string& path) {
  std::error_code error;
  // Not a FIFO or a device: reading one could block or never end.
  if (!std::filesystem::is_regular_file(path, error))
    throw ExperienceError(path + ": " + (std::filesystem::exists(path, error) ? "not a regular file" : "no such file"));
  std::ifstream in(path);
  if (!in) throw ExperienceError(path + ": cannot be opened");
  return parseExperience(in, path);
}

}  // namespace kt_inverse
