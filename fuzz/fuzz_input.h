#pragma once
// Shared helpers of the libFuzzer targets. The CFORB readers take paths (they name the file in their one-line
// errors), so each input is written to a per-process temporary file first; /dev/shm keeps that off the disk.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <Eigen/Geometry>

namespace cforb::fuzz {

// The path the current input is written to; one per process so parallel fuzz jobs do not collide.
inline const std::string& InputPath(const char* target) {
  static const std::string path = [target] {
    const std::filesystem::path dir =
        std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
    return (dir / (std::string("cforb_fuzz_") + target + "_" + std::to_string(::getpid()) + ".txt")).string();
  }();
  return path;
}

// Writes the fuzz input to InputPath(target) and returns that path.
inline const std::string& WriteInput(const char* target, const uint8_t* data, size_t size) {
  const std::string& path = InputPath(target);
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) std::abort();  // the harness itself is broken, not the parser
  if (size > 0 && std::fwrite(data, 1, size, file) != size) std::abort();
  std::fclose(file);
  return path;
}

// A parser that returns must return sane values; anything else is a bug worth a crash report.
#define CFORB_FUZZ_CHECK(condition)                                                         \
  do {                                                                                      \
    if (!(condition)) {                                                                     \
      std::fprintf(stderr, "%s:%d: invariant violated: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                         \
    }                                                                                       \
  } while (false)

// Finite and a proper rotation: what every trajectory reader promises for each pose it returns.
inline bool IsSanePose(const Eigen::Isometry3d& pose) {
  if (!pose.matrix().allFinite()) return false;
  const Eigen::Matrix3d r = pose.linear();
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orthogonality < 1e-2 && r.determinant() > 0.0;
}

}  // namespace cforb::fuzz
