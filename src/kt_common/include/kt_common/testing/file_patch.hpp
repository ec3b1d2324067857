// Crafted files for the tests: a copy of a file written by the real writer (a bag, a dataset) with a few bytes
// changed, as an attacker or a damaged disk would change them.
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace kt_common {

inline std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

// A uint32 as it is serialized in a ROS message and a bag (little-endian).
inline std::string uint32Bytes(std::uint32_t value) {
  std::string bytes(4, '\0');
  for (int i = 0; i < 4; ++i) bytes[static_cast<std::size_t>(i)] = static_cast<char>((value >> (8 * i)) & 0xff);
  return bytes;
}

// `source` written to `target` with the first occurrence of `from` replaced by `to`; throws when it has none.
inline void writePatchedCopy(const std::string& source, const std::string& target, const std::string& from,
                             const std::string& to) {
  std::string bytes = readBytes(source);
  const std::size_t at = bytes.find(from);
  if (at == std::string::npos) throw std::runtime_error(source + ": the bytes to patch are not there");
  bytes.replace(at, from.size(), to);
  writeBytes(target, bytes);
}

}  // namespace kt_common
