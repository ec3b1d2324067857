// Shared by the render tests: how much two pictures of the same size differ.
#pragma once

#include <cstdlib>

#include "kt_common/png_image.hpp"

namespace kt_bringup {
namespace render {

/// The share of pixels whose summed |ΔR| + |ΔG| + |ΔB| exceeds 30 (anti-aliasing noise stays below).
inline double differingShare(const kt_common::Image& a, const kt_common::Image& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.rgb().size(); i += 3) {
    n += std::abs(a.rgb()[i] - b.rgb()[i]) + std::abs(a.rgb()[i + 1] - b.rgb()[i + 1]) +
             std::abs(a.rgb()[i + 2] - b.rgb()[i + 2]) >
         30;
  }
  return static_cast<double>(n) / (a.width() * a.height());
}

}  // namespace render
}  // namespace kt_bringup
