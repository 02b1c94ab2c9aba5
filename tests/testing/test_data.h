#pragma once
// Locating the real KITTI clips in ../shared/data (never copied into the repo).
//
// CFORB_DATA_DIR names the data root (the folder holding kitti/, kitti_color/, kitti_gt/). When it is unset or
// missing, real-data tests skip, unless CFORB_REQUIRE_DATA=1 (set by .ci/run), where they fail instead.
#include <string>

#include <gtest/gtest.h>

namespace cforb::testing {

// The data root, or "" when absent.
std::string DataRoot();
bool DataRequired();
// A fresh, empty temporary folder for one test and process (removed by the OS's tmp cleaning, not by the test, so a
// failing test leaves its files to look at).
std::string MakeTempDir(const std::string& tag);

}  // namespace cforb::testing

// Binds `var` to the data root, or skips (fails under CFORB_REQUIRE_DATA=1) the current test.
#define CFORB_DATA_ROOT_OR_SKIP(var)                                                      \
  const std::string var = ::cforb::testing::DataRoot();                                   \
  if (var.empty()) {                                                                      \
    if (::cforb::testing::DataRequired()) {                                               \
      FAIL() << "CFORB_REQUIRE_DATA=1 but CFORB_DATA_DIR does not name the shared data"; \
    }                                                                                     \
    GTEST_SKIP() << "CFORB_DATA_DIR not set or missing: real-data test skipped";          \
  }
