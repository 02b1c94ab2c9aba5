// The dead-leaves disk cache (cforb/synth/texture.h): a cached texture is bit-identical to a freshly drawn one
// whether the file was just written, read back, corrupt, or could not be written at all.
#include "cforb/synth/texture.h"

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/cli_runner.h"
#include "tests/testing/test_data.h"

namespace cforb::synth {
namespace {

namespace fs = std::filesystem;

DeadLeavesParams SmallParams() {
  DeadLeavesParams params;
  params.size_log2 = 7;  // 128 x 128: a few milliseconds to draw
  params.max_radius = 30.0;
  return params;
}

void ExpectBitIdentical(const MipTexture& a, const MipTexture& b) {
  ASSERT_EQ(a.NumLevels(), b.NumLevels());
  for (int i = 0; i < a.NumLevels(); ++i) {
    ASSERT_EQ(a.Level(i).size(), b.Level(i).size());
    EXPECT_EQ(0, std::memcmp(a.Level(i).data, b.Level(i).data, a.Level(i).total() * sizeof(float))) << "level " << i;
  }
}

std::vector<fs::path> CacheFiles(const std::string& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) files.push_back(entry.path());
  return files;
}

TEST(DeadLeavesCacheTest, WrittenThenReadBackBitIdentical) {
  const std::string dir = cforb::testing::MakeTempDir("texture_cache") + "/cache";  // created by the cache
  const MipTexture fresh = MakeDeadLeavesTexture(SmallParams(), 42);
  ExpectBitIdentical(DiskCachedDeadLeavesTexture(SmallParams(), 42, dir), fresh);
  const std::vector<fs::path> files = CacheFiles(dir);
  ASSERT_EQ(files.size(), 1u);  // no temporary left behind
  const auto written = fs::last_write_time(files[0]);
  ExpectBitIdentical(DiskCachedDeadLeavesTexture(SmallParams(), 42, dir), fresh);
  EXPECT_EQ(fs::last_write_time(files[0]), written);  // read, not rewritten
  // Another seed or another shape parameter is another file; the grain is applied after the cache.
  DeadLeavesParams wider = SmallParams();
  wider.max_radius = 31.0;
  ExpectBitIdentical(DiskCachedDeadLeavesTexture(wider, 42, dir), MakeDeadLeavesTexture(wider, 42));
  ExpectBitIdentical(DiskCachedDeadLeavesTexture(SmallParams(), 43, dir), MakeDeadLeavesTexture(SmallParams(), 43));
  DeadLeavesParams grainier = SmallParams();
  grainier.grain = 0.1;
  ExpectBitIdentical(DiskCachedDeadLeavesTexture(grainier, 42, dir), MakeDeadLeavesTexture(grainier, 42));
  EXPECT_EQ(CacheFiles(dir).size(), 3u);
}

TEST(DeadLeavesCacheTest, CorruptFileIsRedrawnAndRewritten) {
  const std::string dir = cforb::testing::MakeTempDir("texture_cache_corrupt");
  const MipTexture fresh = MakeDeadLeavesTexture(SmallParams(), 7);
  DiskCachedDeadLeavesTexture(SmallParams(), 7, dir);
  const fs::path file = CacheFiles(dir).at(0);
  const std::string good = cforb::testing::ReadWholeFile(file.string());
  for (const std::string& bad : {good.substr(0, good.size() / 2), std::string("not a texture\n"),
                                 std::string(good).replace(0, 5, "xxxxx"), good + "extra"}) {
    cforb::testing::WriteFile(file.string(), bad);
    ExpectBitIdentical(DiskCachedDeadLeavesTexture(SmallParams(), 7, dir), fresh);
    EXPECT_EQ(cforb::testing::ReadWholeFile(file.string()), good);
  }
}

TEST(DeadLeavesCacheTest, UnwritableFolderStillGivesTheTexture) {
  const std::string dir = cforb::testing::MakeTempDir("texture_cache_blocked");
  cforb::testing::WriteFile(dir + "/file", "a file where the cache folder should be");
  ExpectBitIdentical(DiskCachedDeadLeavesTexture(SmallParams(), 9, dir + "/file/cache"),
                     MakeDeadLeavesTexture(SmallParams(), 9));
}

}  // namespace
}  // namespace cforb::synth
