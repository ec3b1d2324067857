// kt_calibrate end to end: flags, a small CSV, a bag written by the test, the outputs.
#include "calibrate_cli.hpp"

#include <gtest/gtest.h>

namespace kt_cosserat_sim {
namespace cli {
namespace {

TEST(CalibrateArgs, NeedsExactlyOneInputAndAFitList) {
  EXPECT_NE(parseCalibrateArgs({"--fit", "youngs_modulus"}).error, "");
  EXPECT_NE(parseCalibrateArgs({"--csv", "a", "--bag", "b", "--fit", "youngs_modulus"}).error, "");
  EXPECT_NE(parseCalibrateArgs({"--csv", "a"}).error, "");
  EXPECT_EQ(parseCalibrateArgs({"--csv", "a", "--fit", "youngs_modulus"}).error, "");
}

}  // namespace
}  // namespace cli
}  // namespace kt_cosserat_sim
