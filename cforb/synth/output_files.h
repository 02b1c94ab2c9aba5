#pragma once
// The folder and PNG writing every synthetic-sequence writer shares (defined in synthetic_world.cc); both throw
// InputError naming the path.
#include <filesystem>

#include <opencv2/core.hpp>

namespace cforb::synth_internal {

void MakeDir(const std::filesystem::path& dir);
// Fast compression (level 1): the sequences are test data, written once and read many times.
void WritePng(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace cforb::synth_internal
