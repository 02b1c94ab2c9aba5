#include "tests/testing/test_data.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace cforb::testing {

std::string DataRoot() {
  const char* dir = std::getenv("CFORB_DATA_DIR");
  if (dir == nullptr || !std::filesystem::is_directory(std::filesystem::path(dir) / "kitti")) return "";
  return dir;
}

bool DataRequired() {
  const char* req = std::getenv("CFORB_REQUIRE_DATA");
  return req != nullptr && std::string(req) == "1";
}

std::string MakeTempDir(const std::string& tag) {
  namespace fs = std::filesystem;
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = tag;
  if (info != nullptr) name += std::string("_") + info->test_suite_name() + "_" + info->name();
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  // The process id keeps two checkouts' suites (or a rerun beside a failed run) apart on one machine.
  const fs::path dir = fs::temp_directory_path() / ("cforb_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

}  // namespace cforb::testing
