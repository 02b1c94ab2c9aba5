// Fuzzes ReadTimestamps: any input either throws InputError or yields finite, non-decreasing times.
#include <cmath>
#include <cstdint>

#include "cforb/io/error.h"
#include "cforb/io/trajectory_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = cforb::fuzz::WriteInput("times", data, size);
  std::vector<double> times;
  try {
    times = cforb::ReadTimestamps(path);
  } catch (const cforb::InputError&) {
    return 0;
  }
  CFORB_FUZZ_CHECK(!times.empty());
  for (size_t i = 0; i < times.size(); ++i) {
    CFORB_FUZZ_CHECK(std::isfinite(times[i]));
    if (i > 0) CFORB_FUZZ_CHECK(times[i] >= times[i - 1]);
  }
  return 0;
}
