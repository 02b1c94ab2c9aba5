#pragma once
// The image reader every dataset shares (defined in stereo_sequence.cc): one 8-bit gray image, colour converted
// with cv::cvtColor; throws InputError naming the file when it is missing, truncated or not an image.
#include <string>

#include <opencv2/core.hpp>

namespace cforb::io_internal {

cv::Mat ReadGrayImage(const std::string& path);

// The same, and an InputError "image is WxH, <expected_by> WxH" unless it is width x height.
cv::Mat ReadGrayImageOfSize(const std::string& path, int width, int height, const std::string& expected_by);

}  // namespace cforb::io_internal
