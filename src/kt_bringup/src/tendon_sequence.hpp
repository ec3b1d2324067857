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

#include "kt_common/output_file.hpp"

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

// Lines "label,T1,T2,T3,T4" (N), an optional header "label,T1,..." first, '#' comment lines and blank lines skipped
// (kt_common's CSV reader). Throws SequenceError on a malformed line or one longer than 4096 characters, a
// non-finite, negative or above-max_tension tension, or no steps.
std::vector<TendonStep> parseTendonSequence(std::istream& in, const std::string& source, double max_tension);
std::vector<TendonStep> loadTendonSequence(const std::string& path, double max_tension);

struct TipRecord {
  int step = 0;  // 1-based
  TendonStep command;
  std::array<double, 3> tip{};  // m, in limb_base
  bool converged = false;
};

void writeTipCsv(std::ostream& out, const std::vector<TipRecord>& records);
// Where a record of `sequence_file` goes, under kt_cosserat_sim's file-writing rules (tools/output_file.hpp): the
// parent folders created, a regular file at `path` replaced; never a device, a FIFO, a symbolic link or the sequence
// file itself (outputProblem() says why before the sequence is played).
kt_common::OutputTarget tipCsvTarget(const std::string& path, const std::string& sequence_file);
// Writes the record through that writer (a temporary file of a unique name renamed over the target when complete);
// throws std::runtime_error.
void writeTipCsvFile(const kt_common::OutputTarget& target, const std::vector<TipRecord>& records);
// Reads a record written by writeTipCsv; throws std::runtime_error.
std::vector<TipRecord> readTipCsvFile(const std::string& path);

// A fixed-width table for the terminal: header line and one line per record, tip in millimetres.
std::string tableHeader();
std::string tableRow(const TipRecord& record);

// "~/x" -> $HOME/x; relative -> absolute against the working directory; symbolic links and ".." of the folders
// resolved where they exist. A symbolic link that is the last component is kept, so that a writer sees it (and
// refuses to write through it). Throws std::runtime_error on an empty path.
std::string resolvePath(const std::string& path);

}  // namespace kt_bringup
