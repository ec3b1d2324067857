// The demo's scripted tendon sequence and its record of the tip per step. ROS-free.
//
// Sequence file (CSV, one step per line):   label,T1,T2,T3,T4     tensions in newtons
//   '#' starts a comment line, blank lines are skipped, a first line "label,T1,T2,T3,T4" is a header.
// Record (CSV):  step,T1_N,T2_N,T3_N,T4_N,x_m,y_m,z_m,converged,label
//   the tip position p(L) in limb_base, metres with 9 decimals (nm); converged 1/0 as the simulator reported it.
#pragma once

#include <array>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_bringup {

constexpr int kTendonCount = 4;

struct TendonStep {
  std::string label;
  std::array<double, kTendonCount> tension{};  // N
  int line = 0;                                // where it was read, for messages
};

// A sequence that cannot be used; the message names the file and line.
class SequenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws SequenceError on a malformed line, a non-finite, negative or above-max_tension tension, or no steps.
std::vector<TendonStep> parseTendonSequence(std::istream& in, const std::string& source, double max_tension);
std::vector<TendonStep> loadTendonSequence(const std::string& path, double max_tension);

struct TipRecord {
  int step = 0;  // 1-based
  TendonStep command;
  std::array<double, 3> tip{};  // m, in limb_base
  bool converged = false;
};

void writeTipCsv(std::ostream& out, const std::vector<TipRecord>& records);
// Creates the parent folders and writes atomically (a temporary file renamed over `path`); throws std::runtime_error.
void writeTipCsvFile(const std::string& path, const std::vector<TipRecord>& records);
// Reads a record written by writeTipCsv; throws std::runtime_error.
std::vector<TipRecord> readTipCsvFile(const std::string& path);

// A fixed-width table for the terminal: header line and one line per record, tip in millimetres.
std::string tableHeader();
std::string tableRow(const TipRecord& record);

// "~/x" -> $HOME/x; relative -> absolute against the working directory; symbolic links and ".." resolved where the
// path exists. Throws std::runtime_error on an empty path.
std::string resolvePath(const std::string& path);

}  // namespace kt_bringup
