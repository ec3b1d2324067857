// Internals shared by the plot_*.cpp files: the embedded font and the UTF-8 decoding of the text it draws.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace kt_inverse::plot::detail {

/// 8 rows top to bottom, bit 0 the leftmost pixel; '?' for a code point the font lacks.
const uint8_t* glyph(uint32_t code_point);

/// Malformed sequences decode as U+FFFD so that each still takes one character cell.
std::vector<uint32_t> decodeUtf8(const std::string& s);

}  // namespace kt_inverse::plot::detail
