#include "cforb/io/stereo_sequence.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <utility>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cforb/io/error.h"
#include "cforb/io/image_file.h"
#include "cforb/io/kitti_calib.h"
#include "cforb/io/tsukuba.h"

namespace cforb {

void StereoSequence::CheckFrameIndex(int i) const {
  if (i < 0 || i >= NumFrames()) {
    throw std::out_of_range("frame " + std::to_string(i) + " out of range [0, " + std::to_string(NumFrames()) +
                            ") of sequence " + Name());
  }
}
namespace {

namespace fs = std::filesystem;

std::string SizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

// A PNG's container is checked before decoding: libpng reports a truncated or foreign file on stderr by itself,
// which would break the one-line error rule; the signature and the closing IEND chunk catch both cases first.
void CheckPngContainer(const std::string& path, const std::vector<uchar>& bytes) {
  static const uchar kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static const uchar kIend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  if (bytes.size() < sizeof(kSignature) || !std::equal(kSignature, kSignature + 8, bytes.begin())) {
    ThrowInputError(path, 0, "not a PNG image (bad signature)");
  }
  if (bytes.size() < sizeof(kSignature) + sizeof(kIend) || !std::equal(kIend, kIend + 12, bytes.end() - 12)) {
    ThrowInputError(path, 0, "truncated PNG (no closing IEND chunk)");
  }
}

// One read() of the whole file: copying it through istreambuf_iterator went byte by byte, 5 % of a KITTI run's
// time (perf) for a 0.4 MB image.
std::vector<uchar> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) ThrowInputError(path, 0, "cannot open image");
  const std::streamoff size = in.tellg();
  if (size < 0) ThrowInputError(path, 0, "cannot read image");
  std::vector<uchar> bytes(static_cast<size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) ThrowInputError(path, 0, "cannot read image");
  return bytes;
}

// Reads one image as 8-bit grayscale. Colour goes through cv::cvtColor (gray = 0.299 R + 0.587 G + 0.114 B, rounded)
// rather than IMREAD_GRAYSCALE, whose PNG path lets libpng convert with its own fixed-point rounding.
cv::Mat ReadGray(const std::string& path) {
  const std::vector<uchar> bytes = ReadBytes(path);
  if (fs::path(path).extension() == ".png") CheckPngContainer(path, bytes);
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) ThrowInputError(path, 0, "cannot decode image (corrupt or not an image)");
  if (image.depth() != CV_8U) ThrowInputError(path, 0, "expected an 8-bit image");
  if (image.channels() == 3) {
    cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, image, cv::COLOR_BGRA2GRAY);
  } else if (image.channels() != 1) {
    ThrowInputError(path, 0, "expected a gray or colour image, found " + std::to_string(image.channels()) +
                                 " channels");
  }
  return image;
}

std::vector<std::string> ListPngNames(const std::string& folder) {
  std::error_code error;
  if (!fs::is_directory(folder, error)) ThrowInputError(folder, 0, "image folder not found");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    if (entry.path().extension() == ".png") names.push_back(entry.path().filename().string());
  }
  if (error) ThrowInputError(folder, 0, "cannot list folder: " + error.message());
  if (names.empty()) ThrowInputError(folder, 0, "no .png images");
  std::sort(names.begin(), names.end());
  return names;
}

// Frame i must be named expected(i): a gap would silently shift every later frame against times and poses.
void CheckNames(const std::string& folder, const std::vector<std::string>& names,
                const std::function<std::string(int)>& expected) {
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string want = expected(static_cast<int>(i));
    if (names[i] != want) {
      ThrowInputError((fs::path(folder) / want).string(), 0,
                      "frame " + std::to_string(i) + " missing (found " + names[i] + " in its place)");
    }
  }
}

// Shared by both datasets: a list of left/right image paths checked at open time, loaded lazily.
class FolderStereoSequence : public StereoSequence {
 public:
  FolderStereoSequence(std::string name, std::vector<std::string> left_paths, std::vector<std::string> right_paths,
                       StereoCalibration calibration, std::vector<double> timestamps,
                       std::optional<Trajectory> ground_truth)
      : name_(std::move(name)),
        left_paths_(std::move(left_paths)),
        right_paths_(std::move(right_paths)),
        calibration_(calibration),
        timestamps_(std::move(timestamps)),
        ground_truth_(std::move(ground_truth)) {}

  std::string Name() const override { return name_; }
  int NumFrames() const override { return static_cast<int>(left_paths_.size()); }
  const StereoCalibration& Calibration() const override { return calibration_; }
  const std::vector<double>& Timestamps() const override { return timestamps_; }
  std::optional<Trajectory> GroundTruth() const override { return ground_truth_; }

  StereoFrame LoadFrame(int i) const override {
    CheckFrameIndex(i);
    StereoFrame frame;
    frame.index = i;
    frame.timestamp = timestamps_[i];
    frame.left = LoadChecked(left_paths_[i]);
    frame.right = LoadChecked(right_paths_[i]);
    return frame;
  }

 private:
  cv::Mat LoadChecked(const std::string& path) const {
    return io_internal::ReadGrayImageOfSize(path, calibration_.width, calibration_.height, "expected");
  }

  std::string name_;
  std::vector<std::string> left_paths_;
  std::vector<std::string> right_paths_;
  StereoCalibration calibration_;
  std::vector<double> timestamps_;
  std::optional<Trajectory> ground_truth_;
};

std::vector<std::string> JoinPaths(const std::string& folder, const std::vector<std::string>& names) {
  std::vector<std::string> paths;
  for (const auto& name : names) paths.push_back((fs::path(folder) / name).string());
  return paths;
}

// Both first frames decide the size every frame must have; they must agree with each other.
std::pair<int, int> FirstFrameSize(const std::string& left_path, const std::string& right_path) {
  const cv::Mat left = ReadGray(left_path);
  const cv::Mat right = ReadGray(right_path);
  if (left.size() != right.size()) {
    ThrowInputError(right_path, 0,
                    "image is " + SizeText(right.cols, right.rows) + " but the left image is " +
                        SizeText(left.cols, left.rows));
  }
  return {left.cols, left.rows};
}

void CheckCount(const std::string& path, const std::string& what, size_t count, size_t frames) {
  if (count != frames) {
    ThrowInputError(path, 0,
                    "has " + std::to_string(count) + " " + what + " but the sequence has " + std::to_string(frames) +
                        " frames");
  }
}

// KITTI poses are of cam0. The colour left camera cam2 satisfies X_cam2 = X_cam0 + t with t = K^-1 * P2(:,3)
// (rectified, so no rotation); conjugating expresses the same motion as cam2 poses with cam2 of frame 0 as world.
Trajectory Cam0PosesToCamera(const Trajectory& cam0_poses, const ProjectionMatrix& left) {
  Eigen::Matrix3d k = left.leftCols<3>();
  Eigen::Isometry3d cam_from_cam0 = Eigen::Isometry3d::Identity();
  cam_from_cam0.translation() = k.inverse() * left.col(3);
  Trajectory poses;
  for (const auto& pose : cam0_poses) poses.push_back(cam_from_cam0 * pose * cam_from_cam0.inverse());
  return poses;
}

}  // namespace

std::unique_ptr<StereoSequence> OpenKittiSequence(const std::string& root, const std::string& sequence,
                                                  KittiCamera camera) {
  const bool gray = camera == KittiCamera::kGray;
  const fs::path folder = fs::path(root) / "sequences" / sequence;
  std::error_code error;
  if (!fs::is_directory(folder, error)) ThrowInputError(folder.string(), 0, "sequence folder not found");

  const std::string left_folder = (folder / (gray ? "image_0" : "image_2")).string();
  const std::string right_folder = (folder / (gray ? "image_1" : "image_3")).string();
  const std::vector<std::string> left_names = ListPngNames(left_folder);
  const std::vector<std::string> right_names = ListPngNames(right_folder);
  const auto kitti_name = [](int i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    return std::string(name);
  };
  CheckNames(left_folder, left_names, kitti_name);
  CheckNames(right_folder, right_names, kitti_name);
  CheckCount(right_folder, "images", right_names.size(), left_names.size());

  const std::string calib_path = (folder / "calib.txt").string();
  const auto calib = ReadKittiCalib(calib_path);
  StereoCalibration calibration;
  calibration.rig = RigFromKittiCalib(calib, camera, calib_path);
  std::vector<std::string> left_paths = JoinPaths(left_folder, left_names);
  std::vector<std::string> right_paths = JoinPaths(right_folder, right_names);
  std::tie(calibration.width, calibration.height) = FirstFrameSize(left_paths[0], right_paths[0]);

  const std::string times_path = (folder / "times.txt").string();
  std::vector<double> timestamps = ReadTimestamps(times_path);
  CheckCount(times_path, "timestamps", timestamps.size(), left_names.size());

  std::optional<Trajectory> ground_truth;
  const fs::path poses_path = fs::path(root) / "poses" / (sequence + ".txt");
  if (fs::exists(poses_path, error)) {
    Trajectory cam0_poses = ReadKittiTrajectory(poses_path.string());
    CheckCount(poses_path.string(), "poses", cam0_poses.size(), left_names.size());
    ground_truth = gray ? std::move(cam0_poses) : Cam0PosesToCamera(cam0_poses, calib.at("P2"));
  }
  return std::make_unique<FolderStereoSequence>(sequence, std::move(left_paths), std::move(right_paths), calibration,
                                                std::move(timestamps), std::move(ground_truth));
}

std::unique_ptr<StereoSequence> OpenTsukubaSequence(const std::string& root, const std::string& illumination,
                                                    const TsukubaOptions& options) {
  const fs::path folder = fs::path(root) / "illumination" / illumination;
  std::error_code error;
  if (!fs::is_directory(folder, error)) ThrowInputError(folder.string(), 0, "illumination folder not found");
  const std::string left_folder = (folder / "left").string();
  const std::string right_folder = (folder / "right").string();
  const std::vector<std::string> left_names = ListPngNames(left_folder);
  const std::vector<std::string> right_names = ListPngNames(right_folder);
  const auto tsukuba_name = [&illumination](const char* side) {
    return [&illumination, side](int i) {
      char number[16];
      std::snprintf(number, sizeof(number), "%05d", i + 1);
      return "tsukuba_" + illumination + "_" + side + "_" + number + ".png";
    };
  };
  CheckNames(left_folder, left_names, tsukuba_name("L"));
  CheckNames(right_folder, right_names, tsukuba_name("R"));
  CheckCount(right_folder, "images", right_names.size(), left_names.size());

  StereoCalibration calibration;
  calibration.rig = TsukubaRig();
  std::vector<std::string> left_paths = JoinPaths(left_folder, left_names);
  std::vector<std::string> right_paths = JoinPaths(right_folder, right_names);
  std::tie(calibration.width, calibration.height) = FirstFrameSize(left_paths[0], right_paths[0]);
  if (calibration.width != kTsukubaWidth || calibration.height != kTsukubaHeight) {
    ThrowInputError(left_paths[0], 0,
                    "image is " + SizeText(calibration.width, calibration.height) + ", the Tsukuba intrinsics need " +
                        SizeText(kTsukubaWidth, kTsukubaHeight));
  }

  const double fps = TsukubaFrameRate(root, options.fps);
  std::vector<double> timestamps;
  for (size_t i = 0; i < left_names.size(); ++i) timestamps.push_back(static_cast<double>(i) / fps);

  std::optional<Trajectory> ground_truth;
  const fs::path track_path = fs::path(root) / "groundtruth" / "camera_track.txt";
  if (fs::exists(track_path, error)) {
    ground_truth = ReadTsukubaCameraTrack(track_path.string());
    CheckCount(track_path.string(), "poses", ground_truth->size(), left_names.size());
  }
  return std::make_unique<FolderStereoSequence>(illumination, std::move(left_paths), std::move(right_paths),
                                                calibration, std::move(timestamps), std::move(ground_truth));
}

}  // namespace cforb

namespace cforb::io_internal {

cv::Mat ReadGrayImage(const std::string& path) { return ReadGray(path); }

cv::Mat ReadGrayImageOfSize(const std::string& path, int width, int height, const std::string& expected_by) {
  cv::Mat image = ReadGray(path);
  if (image.cols != width || image.rows != height) {
    ThrowInputError(path, 0, "image is " + SizeText(image.cols, image.rows) + ", " + expected_by + " " +
                                 SizeText(width, height));
  }
  return image;
}

}  // namespace cforb::io_internal
