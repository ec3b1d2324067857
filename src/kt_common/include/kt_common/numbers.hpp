// Strict parsing of numbers: the one number parser of the command-line tools (their flags and input lines) and of
// the files they read.
#pragma once

#include <optional>
#include <string>

namespace kt_common {

// Parses the whole of `text` (no trailing characters) as strtod does, "inf" and "nan" included; nullopt for anything
// else. Rule for magnitudes outside the normal range: a subnormal (1e-320) is accepted as the finite value it is, a
// number below the smallest subnormal (1e-400) is 0, a number above the largest double (1e400) is infinite (rejected by
// parseFiniteDouble and by the tensions' check).
std::optional<double> parseDouble(const std::string& text);
// parseDouble, and finite; nullopt otherwise.
std::optional<double> parseFiniteDouble(const std::string& text);
// Parses the whole of `text` as a base-10 integer that fits in an int; nullopt otherwise.
std::optional<int> parseInt(const std::string& text);
std::optional<unsigned long long> parseUnsigned(const std::string& text);

}  // namespace kt_common
