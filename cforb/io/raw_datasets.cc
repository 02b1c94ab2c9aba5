#include "cforb/io/raw_datasets.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "cforb/io/calibration_file.h"
#include "cforb/io/error.h"
#include "cforb/io/image_file.h"
#include "cforb/io/text_file.h"

namespace cforb {
namespace {

namespace fs = std::filesystem;

// Exact decimal seconds of a nanosecond timestamp (a double would print 1.4e18 ns with noise in the last digits).
std::string Seconds(int64_t ns) {
  char text[40];
  std::snprintf(text, sizeof(text), "%lld.%09lld", static_cast<long long>(ns / 1000000000),
                static_cast<long long>(ns % 1000000000));
  return text;
}

// Raw pairs read from disk and rectified on every LoadFrame; nothing is cached.
class RectifiedSequence : public StereoSequence {
 public:
  RectifiedSequence(std::string name, std::vector<std::string> left_paths, std::vector<std::string> right_paths,
                    StereoRectifier rectifier, std::vector<double> timestamps, std::optional<Trajectory> ground_truth)
      : name_(std::move(name)),
        left_paths_(std::move(left_paths)),
        right_paths_(std::move(right_paths)),
        rectifier_(std::move(rectifier)),
        timestamps_(std::move(timestamps)),
        ground_truth_(std::move(ground_truth)) {}

  std::string Name() const override { return name_; }
  int NumFrames() const override { return static_cast<int>(left_paths_.size()); }
  const StereoCalibration& Calibration() const override { return rectifier_.Rectified(); }
  const std::vector<double>& Timestamps() const override { return timestamps_; }
  std::optional<Trajectory> GroundTruth() const override { return ground_truth_; }

  StereoFrame LoadFrame(int i) const override {
    CheckFrameIndex(i);
    StereoFrame frame;
    frame.index = i;
    frame.timestamp = timestamps_[i];
    rectifier_.Rectify(LoadRaw(left_paths_[i]), LoadRaw(right_paths_[i]), &frame.left, &frame.right);
    return frame;
  }

 private:
  cv::Mat LoadRaw(const std::string& path) const {
    const CameraIntrinsics& raw = rectifier_.Raw().left;
    return io_internal::ReadGrayImageOfSize(path, raw.width, raw.height, "the calibration says");
  }

  std::string name_;
  std::vector<std::string> left_paths_;
  std::vector<std::string> right_paths_;
  StereoRectifier rectifier_;
  std::vector<double> timestamps_;
  std::optional<Trajectory> ground_truth_;
};

int64_t ParseNanoseconds(const std::string& token, const std::string& path, int line) {
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(token.c_str(), &end, 10);
  if (token.empty() || end != token.c_str() + token.size() || errno == ERANGE || value < 0) {
    ThrowInputError(path, line, "not a timestamp in nanoseconds: '" + token + "'");
  }
  return value;
}

struct CsvImage {
  int64_t timestamp_ns = 0;
  std::string path;
};

bool IsComment(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t");
  return first != std::string::npos && text[first] == '#';
}

// camN/data.csv: "timestamp [ns],filename" rows, strictly increasing; images in camN/data/.
std::vector<CsvImage> ReadCameraCsv(const fs::path& camera_folder) {
  const std::string path = (camera_folder / "data.csv").string();
  std::vector<CsvImage> images;
  for (const auto& line : io_internal::ReadNonBlankLines(path)) {
    if (IsComment(line.text)) continue;
    const std::vector<std::string> tokens = io_internal::SplitTokens(line.text, ",");
    if (tokens.size() != 2) {
      ThrowInputError(path, line.number, "expected 'timestamp [ns],filename', found " +
                                             std::to_string(tokens.size()) + " fields");
    }
    CsvImage image{ParseNanoseconds(tokens[0], path, line.number), (camera_folder / "data" / tokens[1]).string()};
    if (!images.empty() && image.timestamp_ns <= images.back().timestamp_ns) {
      ThrowInputError(path, line.number, "timestamps must increase");
    }
    images.push_back(std::move(image));
  }
  if (images.empty()) ThrowInputError(path, 0, "no images listed");
  return images;
}

void Warn(const std::string& message) { std::fprintf(stderr, "warning: %s\n", message.c_str()); }

// Left and right frames of equal time (within the tolerance), in left order. A partner-less frame is skipped.
std::vector<std::pair<CsvImage, CsvImage>> PairByTimestamp(const std::vector<CsvImage>& left,
                                                           const std::vector<CsvImage>& right, int64_t tolerance_ns,
                                                           const std::string& right_csv) {
  std::vector<std::pair<CsvImage, CsvImage>> pairs;
  size_t j = 0;
  for (const CsvImage& l : left) {
    while (j < right.size() && right[j].timestamp_ns < l.timestamp_ns - tolerance_ns) ++j;
    if (j < right.size() && std::llabs(right[j].timestamp_ns - l.timestamp_ns) <= tolerance_ns) {
      pairs.emplace_back(l, right[j++]);
    } else {
      Warn(right_csv + ": no right image within " + std::to_string(tolerance_ns) + " ns of left timestamp " +
           std::to_string(l.timestamp_ns) + "; frame skipped");
    }
  }
  if (pairs.empty()) {
    ThrowInputError(right_csv, 0,
                    "no right timestamp pairs with a left one (left " + Seconds(left.front().timestamp_ns) + " to " +
                        Seconds(left.back().timestamp_ns) + " s, right " + Seconds(right.front().timestamp_ns) +
                        " to " + Seconds(right.back().timestamp_ns) + " s)");
  }
  return pairs;
}

fs::path EurocMav0(const std::string& root) {
  std::error_code error;
  if (fs::is_directory(fs::path(root) / "mav0", error)) return fs::path(root) / "mav0";
  if (fs::is_directory(fs::path(root) / "cam0", error)) return fs::path(root);
  ThrowInputError(root, 0, "not a EuRoC folder (no mav0/ or cam0/ inside)");
}

// First image of each side decides nothing (the calibration fixes the size) but is checked at open time, so a
// wrong-size dataset fails before any work.
void CheckFirstImage(const std::string& path, const CameraIntrinsics& camera) {
  io_internal::ReadGrayImageOfSize(path, camera.width, camera.height, "the calibration says");
}

const char* const kImageExtensions[] = {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".bmp", ".tif", ".tiff"};

std::vector<std::string> ListImages(const fs::path& folder) {
  std::error_code error;
  if (!fs::is_directory(folder, error)) ThrowInputError(folder.string(), 0, "image folder not found");
  std::vector<std::string> paths;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (std::find(std::begin(kImageExtensions), std::end(kImageExtensions), ext) != std::end(kImageExtensions)) {
      paths.push_back(entry.path().string());
    }
  }
  if (error) ThrowInputError(folder.string(), 0, "cannot list folder: " + error.message());
  if (paths.empty()) ThrowInputError(folder.string(), 0, "no images (png, jpg, pgm, bmp, tif)");
  std::sort(paths.begin(), paths.end());
  return paths;
}

std::string FindCalibration(const fs::path& root) {
  std::error_code error;
  for (const char* name : {"calibration.yaml", "calibration.yml", "calibration.xml", "camchain.yaml"}) {
    if (fs::is_regular_file(root / name, error)) return (root / name).string();
  }
  ThrowInputError(root.string(), 0,
                  "no calibration file (calibration.yaml, calibration.yml, calibration.xml or camchain.yaml; or "
                  "give one with --calibration)");
}

}  // namespace

void EurocOptions::Check() const {
  if (pair_tolerance_ns < 0) throw std::invalid_argument("EurocOptions: pair_tolerance_ns must be >= 0");
  rectification.Check();
}

void StereoFolderOptions::Check() const {
  if (!(fps > 0.0) || !std::isfinite(fps)) throw std::invalid_argument("StereoFolderOptions: fps must be > 0");
  rectification.Check();
}

std::vector<TimedPose> ReadEurocGroundTruth(const std::string& path) {
  std::vector<TimedPose> samples;
  for (const auto& line : io_internal::ReadNonBlankLines(path)) {
    if (IsComment(line.text)) continue;
    const std::vector<std::string> tokens = io_internal::SplitTokens(line.text, ",");
    if (tokens.size() < 8) {
      ThrowInputError(path, line.number,
                      "expected timestamp, p_RS_R xyz, q_RS wxyz (8 or more fields), found " +
                          std::to_string(tokens.size()));
    }
    TimedPose sample;
    sample.timestamp_ns = ParseNanoseconds(tokens[0], path, line.number);
    const std::vector<double> v =
        io_internal::ParseNumbers(std::vector<std::string>(tokens.begin() + 1, tokens.begin() + 8), 7, path,
                                  line.number);
    Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-2) ThrowInputError(path, line.number, "quaternion norm is not 1");
    sample.world_from_body.linear() = q.normalized().toRotationMatrix();
    sample.world_from_body.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    if (!samples.empty() && sample.timestamp_ns <= samples.back().timestamp_ns) {
      ThrowInputError(path, line.number, "timestamps must increase");
    }
    samples.push_back(sample);
  }
  if (samples.size() < 2) ThrowInputError(path, 0, "needs at least 2 poses to interpolate");
  return samples;
}

Eigen::Isometry3d InterpolatePose(const std::vector<TimedPose>& samples, int64_t timestamp_ns) {
  const auto after = std::lower_bound(samples.begin(), samples.end(), timestamp_ns,
                                      [](const TimedPose& s, int64_t t) { return s.timestamp_ns < t; });
  if (after == samples.end()) throw std::out_of_range("InterpolatePose: time after the last sample");
  if (after->timestamp_ns == timestamp_ns) return after->world_from_body;
  if (after == samples.begin()) throw std::out_of_range("InterpolatePose: time before the first sample");
  const TimedPose& a = *(after - 1);
  const TimedPose& b = *after;
  // Integer differences first: doubles of 1.4e18 ns would lose the sub-microsecond part.
  const double s = static_cast<double>(timestamp_ns - a.timestamp_ns) / static_cast<double>(b.timestamp_ns - a.timestamp_ns);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(a.world_from_body.linear())
                      .slerp(s, Eigen::Quaterniond(b.world_from_body.linear()))
                      .toRotationMatrix();
  pose.translation() = (1.0 - s) * a.world_from_body.translation() + s * b.world_from_body.translation();
  return pose;
}

std::unique_ptr<StereoSequence> OpenEurocSequence(const std::string& root, const EurocOptions& options) {
  options.Check();
  const fs::path mav0 = EurocMav0(root);
  const std::string left_yaml = (mav0 / "cam0" / "sensor.yaml").string();
  const std::string right_yaml = (mav0 / "cam1" / "sensor.yaml").string();
  const EurocCamera cam0 = ReadEurocSensorYaml(left_yaml);
  const EurocCamera cam1 = ReadEurocSensorYaml(right_yaml);
  RawStereoCalibration raw;
  raw.left = cam0.intrinsics;
  raw.right = cam1.intrinsics;
  raw.right_from_left = cam1.body_from_sensor.inverse() * cam0.body_from_sensor;
  StereoRectifier rectifier(raw, options.rectification, right_yaml);

  const std::vector<CsvImage> left = ReadCameraCsv(mav0 / "cam0");
  const std::vector<CsvImage> right = ReadCameraCsv(mav0 / "cam1");
  std::vector<std::pair<CsvImage, CsvImage>> pairs =
      PairByTimestamp(left, right, options.pair_tolerance_ns, (mav0 / "cam1" / "data.csv").string());

  std::optional<Trajectory> ground_truth;
  const fs::path gt_path = mav0 / "state_groundtruth_estimate0" / "data.csv";
  std::error_code error;
  if (fs::exists(gt_path, error)) {
    const std::vector<TimedPose> samples = ReadEurocGroundTruth(gt_path.string());
    const int64_t first = samples.front().timestamp_ns, last = samples.back().timestamp_ns;
    const auto before = std::count_if(pairs.begin(), pairs.end(), [&](const auto& p) { return p.first.timestamp_ns < first; });
    const auto after = std::count_if(pairs.begin(), pairs.end(), [&](const auto& p) { return p.first.timestamp_ns > last; });
    if (before + after == static_cast<long>(pairs.size())) {
      ThrowInputError(gt_path.string(), 0,
                      "ground truth covers " + Seconds(first) + " to " + Seconds(last) + " s, no frame (" +
                          Seconds(pairs.front().first.timestamp_ns) + " to " +
                          Seconds(pairs.back().first.timestamp_ns) + " s) lies inside it");
    }
    if (before + after > 0) {
      Warn(gt_path.string() + ": ground truth covers " + Seconds(first) + " to " + Seconds(last) + " s; " +
           std::to_string(before) + " frames before and " + std::to_string(after) +
           " after it are skipped (no ground truth)");
      pairs.erase(pairs.end() - after, pairs.end());
      pairs.erase(pairs.begin(), pairs.begin() + before);
    }
    Trajectory world_from_cam0;
    for (const auto& pair : pairs) {
      world_from_cam0.push_back(InterpolatePose(samples, pair.first.timestamp_ns) * cam0.body_from_sensor);
    }
    ground_truth = RawToRectifiedPoses(world_from_cam0, rectifier.RectFromRawLeft());
  }

  std::vector<std::string> left_paths, right_paths;
  std::vector<double> timestamps;
  for (const auto& [l, r] : pairs) {
    left_paths.push_back(l.path);
    right_paths.push_back(r.path);
    timestamps.push_back(static_cast<double>(l.timestamp_ns) * 1e-9);
  }
  CheckFirstImage(left_paths.front(), raw.left);
  CheckFirstImage(right_paths.front(), raw.right);
  const std::string name = fs::absolute(mav0).parent_path().filename().string();
  return std::make_unique<RectifiedSequence>(name.empty() ? "euroc" : name, std::move(left_paths),
                                             std::move(right_paths), std::move(rectifier), std::move(timestamps),
                                             std::move(ground_truth));
}

std::unique_ptr<StereoSequence> OpenStereoFolder(const std::string& root, const StereoFolderOptions& options) {
  options.Check();
  const fs::path folder(root);
  std::error_code error;
  if (!fs::is_directory(folder, error)) ThrowInputError(root, 0, "folder not found");
  const std::string calibration_path = options.calibration.empty() ? FindCalibration(folder) : options.calibration;
  StereoRectifier rectifier(ReadStereoCalibrationFile(calibration_path), options.rectification, calibration_path);

  std::vector<std::string> left_paths = ListImages(folder / "left");
  std::vector<std::string> right_paths = ListImages(folder / "right");
  if (left_paths.size() != right_paths.size()) {
    ThrowInputError((folder / "right").string(), 0,
                    "has " + std::to_string(right_paths.size()) + " images but left/ has " +
                        std::to_string(left_paths.size()) + " (pairs are made by sorted name)");
  }
  std::vector<double> timestamps;
  const fs::path times_path = folder / "times.txt";
  if (fs::exists(times_path, error)) {
    timestamps = ReadTimestamps(times_path.string());
    if (timestamps.size() != left_paths.size()) {
      ThrowInputError(times_path.string(), 0,
                      "has " + std::to_string(timestamps.size()) + " timestamps but the sequence has " +
                          std::to_string(left_paths.size()) + " frames");
    }
  } else {
    for (size_t i = 0; i < left_paths.size(); ++i) timestamps.push_back(static_cast<double>(i) / options.fps);
  }
  CheckFirstImage(left_paths.front(), rectifier.Raw().left);
  CheckFirstImage(right_paths.front(), rectifier.Raw().right);
  const std::string name = fs::absolute(folder).filename().string();
  return std::make_unique<RectifiedSequence>(name.empty() ? "folder" : name, std::move(left_paths),
                                             std::move(right_paths), std::move(rectifier), std::move(timestamps),
                                             std::nullopt);
}

}  // namespace cforb
