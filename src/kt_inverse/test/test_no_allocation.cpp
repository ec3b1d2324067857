// step() and predict() must not allocate once the runtime is built. This executable replaces malloc (glibc: the
// definition here interposes the C library's, and operator new, Eigen's aligned_malloc and std containers all end in
// malloc) with a counting wrapper and checks the count around the calls, for both GPT variants in every regime
// (window filling, window sliding, stream cache filling and rolling, and after a refused step) at the paper
// configuration, and the FFNN.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <stdexcept>
#include <vector>

#include "kt_inverse/ffnn_runtime.hpp"
#include "kt_inverse/gpt_runtime.hpp"
#include "kt_inverse/random_weights.hpp"

extern "C" void* __libc_malloc(std::size_t);
namespace {
std::atomic<long> g_mallocs{0};
}
extern "C" void* malloc(std::size_t n) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}

using namespace kt_inverse;

TEST(NoAllocation, CounterWorks) {
  long before = g_mallocs.load();
  std::vector<float> v(static_cast<std::size_t>(1000 + before % 7), 1.0f);  // operator new -> malloc
  EXPECT_GT(g_mallocs.load(), before);
  before = g_mallocs.load();
  Eigen::VectorXf e = Eigen::VectorXf::Constant(static_cast<Eigen::Index>(v.size()), 2.0f);  // Eigen -> malloc
  EXPECT_GT(g_mallocs.load(), before);
  EXPECT_EQ(e.sum(), 2.0f * static_cast<float>(v.size()));
}

TEST(NoAllocation, GptStepBothVariants) {
  for (auto kind : {ModelKind::kGptWindow, ModelKind::kGptStream}) {
    GptRuntime rt(randomWeights(kind, GptConfig{}, FfnnConfig{}, 3), "paper");
    const Eigen::Vector3d r(0.5, 0.1, -0.1), rd(0.45, 0.12, -0.08);
    const Eigen::Vector4d T(1, 2, 3, 4);
    Eigen::Vector4d sum = Eigen::Vector4d::Zero();
    const long before = g_mallocs.load();
    for (int n = 0; n < 40; ++n) sum += rt.step(r, T, rd);  // fills the 25-token window / cache, then slides / rolls
    rt.reset();
    for (int n = 0; n < 3; ++n) sum += rt.step(r, T, rd);
    const long after = g_mallocs.load();
    EXPECT_EQ(after - before, 0) << "kind " << static_cast<int>(kind);
    // A refused step allocates its exception, and only that: the steps after it (filling, then sliding or
    // rolling) allocate nothing.
    EXPECT_THROW(rt.step(r, T, Eigen::Vector3d(1e38, 0.0, 0.0)), std::invalid_argument);
    const long refused = g_mallocs.load();
    for (int n = 0; n < 30; ++n) sum += rt.step(r, T, rd);
    EXPECT_EQ(g_mallocs.load() - refused, 0) << "kind " << static_cast<int>(kind) << " after a refused step";
    EXPECT_TRUE(sum.allFinite());
  }
}

TEST(NoAllocation, FfnnPredict) {
  FfnnRuntime rt(randomWeights(ModelKind::kFfnn, GptConfig{}, FfnnConfig{}, 3), "ffnn");
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  const long before = g_mallocs.load();
  for (int n = 0; n < 10; ++n) sum += rt.predict(Eigen::Vector3d(0.4, 0.01 * n, 0.0));
  EXPECT_EQ(g_mallocs.load() - before, 0);
  EXPECT_TRUE(sum.allFinite());
}
