#include "training_data.hpp"

#include <H5Cpp.h>

#include <cmath>
#include <stdexcept>

namespace kt_inverse {
namespace trainer {
namespace {

template <typename T>
std::vector<T> readArray(H5::H5File& file, const std::string& path, const std::string& name,
                         const std::vector<hsize_t>& expected, const H5::PredType& type) {
  if (!file.nameExists(name)) throw std::runtime_error(path + ": no dataset /" + name);
  H5::DataSet set = file.openDataSet(name);
  H5::DataSpace space = set.getSpace();
  const int rank = space.getSimpleExtentNdims();
  std::vector<hsize_t> dims(rank);
  space.getSimpleExtentDims(dims.data());
  if (dims != expected) throw std::runtime_error(path + ": /" + name + " has an unexpected shape");
  std::size_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<T> out(n);
  set.read(out.data(), type);
  return out;
}

}  // namespace

Episodes readEpisodes(const std::string& path) {
  try {
    H5::Exception::dontPrint();
    H5::H5File file(path, H5F_ACC_RDONLY);
    if (!file.nameExists("tensions")) throw std::runtime_error(path + ": no dataset /tensions");
    H5::DataSpace space = file.openDataSet("tensions").getSpace();
    if (space.getSimpleExtentNdims() != 3) throw std::runtime_error(path + ": /tensions is not [E, S, 4]");
    hsize_t dims[3];
    space.getSimpleExtentDims(dims);
    if (dims[2] != 4) throw std::runtime_error(path + ": /tensions is not [E, S, 4]");
    Episodes e;
    e.episodes = static_cast<int>(dims[0]);
    e.steps = static_cast<int>(dims[1]);
    const hsize_t E = dims[0], S = dims[1];
    e.tensions = readArray<double>(file, path, "tensions", {E, S, 4}, H5::PredType::NATIVE_DOUBLE);
    e.tip_position = readArray<double>(file, path, "tip_position", {E, S, 3}, H5::PredType::NATIVE_DOUBLE);
    e.converged = readArray<std::uint8_t>(file, path, "converged", {E, S}, H5::PredType::NATIVE_UINT8);
    e.split = readArray<std::uint8_t>(file, path, "split", {E}, H5::PredType::NATIVE_UINT8);
    return e;
  } catch (const H5::Exception& ex) {
    throw std::runtime_error(path + ": cannot read the HDF5 dataset: " + ex.getDetailMsg());
  }
}

namespace {
bool usable(const Episodes& d, int e, int s) {
  const std::size_t i = static_cast<std::size_t>(e) * d.steps + s;
  if (!d.converged[i]) return false;
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(d.tip_position[i * 3 + k])) return false;
  return true;
}
}  // namespace

Sequences buildSequences(const Episodes& d, int split, int length, int stride, int max_episodes, int max_count) {
  Sequences out;
  out.length = length;
  int used_episodes = 0;
  for (int e = 0; e < d.episodes; ++e) {
    if (d.split[e] != split) continue;
    if (max_episodes > 0 && used_episodes >= max_episodes) break;
    ++used_episodes;
    for (int start = 0; start + length < d.steps; start += stride) {
      bool ok = true;
      for (int s = start; s <= start + length && ok; ++s) ok = usable(d, e, s);
      if (!ok) continue;
      for (int n = 0; n < length; ++n) {
        const std::size_t a = static_cast<std::size_t>(e) * d.steps + start + n, b = a + 1;
        for (int k = 0; k < 3; ++k) out.tokens.push_back(static_cast<float>(d.tip_position[a * 3 + k]));
        for (int k = 0; k < 4; ++k) out.tokens.push_back(static_cast<float>(d.tensions[a * 4 + k]));
        for (int k = 0; k < 3; ++k) out.tokens.push_back(static_cast<float>(d.tip_position[b * 3 + k]));
        for (int k = 0; k < 4; ++k) out.tokens.push_back(0.0f);
        for (int k = 0; k < 4; ++k) out.targets.push_back(static_cast<float>(d.tensions[b * 4 + k]));
      }
      ++out.count;
      if (max_count > 0 && out.count >= max_count) return out;
    }
  }
  return out;
}

Samples buildSamples(const Episodes& d, int split, int max_episodes) {
  Samples out;
  int used_episodes = 0;
  for (int e = 0; e < d.episodes; ++e) {
    if (d.split[e] != split) continue;
    if (max_episodes > 0 && used_episodes >= max_episodes) break;
    ++used_episodes;
    for (int s = 1; s < d.steps; ++s) {
      if (!usable(d, e, s)) continue;
      const std::size_t b = static_cast<std::size_t>(e) * d.steps + s;
      for (int k = 0; k < 3; ++k) out.inputs.push_back(static_cast<float>(d.tip_position[b * 3 + k]));
      for (int k = 0; k < 4; ++k) out.targets.push_back(static_cast<float>(d.tensions[b * 4 + k]));
      ++out.count;
    }
  }
  return out;
}

void columnStats(const std::vector<float>& values, int cols, std::vector<float>& mean, std::vector<float>& stddev) {
  const std::size_t rows = values.size() / cols;
  std::vector<double> sum(cols, 0.0), sq(cols, 0.0);
  for (std::size_t r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) sum[c] += values[r * cols + c];
  mean.assign(cols, 0.0f);
  stddev.assign(cols, 1.0f);
  if (rows == 0) return;
  for (int c = 0; c < cols; ++c) sum[c] /= static_cast<double>(rows);
  for (std::size_t r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double v = values[r * cols + c] - sum[c];
      sq[c] += v * v;
    }
  for (int c = 0; c < cols; ++c) {
    mean[c] = static_cast<float>(sum[c]);
    stddev[c] = static_cast<float>(std::max(std::sqrt(sq[c] / static_cast<double>(rows)), 1e-8));
  }
}

}  // namespace trainer
}  // namespace kt_inverse
