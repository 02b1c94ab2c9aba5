// The EuRoC ASL reader on tiny hand-made folders: pairing by timestamp, ground truth from body poses through
// T_BS and the rectification, timestamps in seconds, and one-line errors for broken files.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cforb/io/error.h"
#include "cforb/io/raw_datasets.h"
#include "cforb/io/rectification.h"
#include "cforb/io/text_file.h"
#include "tests/io/euroc_fixture.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

namespace fs = std::filesystem;
using testing::ExpectOneLine;
using testing::TinyEuroc;

// Body motion with constant angular and linear velocity: slerp and linear interpolation between any two samples
// reproduce it exactly, so the reader must give back the analytic camera poses.
Eigen::Isometry3d ScrewBodyPose(int64_t t_ns, int64_t t0_ns) {
  const double tau = static_cast<double>(t_ns - t0_ns) * 1e-9;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d r0 = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  pose.linear() = r0 * Eigen::AngleAxisd(0.9 * tau, Eigen::Vector3d(0.1, 0.3, 1.0).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(4.0, -1.0, 0.8) + tau * Eigen::Vector3d(1.2, -0.4, 0.15);
  return pose;
}

void WriteScrewGroundTruth(const std::string& root, int64_t from_ns, int64_t to_ns, int64_t t0_ns) {
  std::string text = "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n";
  char row[256];
  for (int64_t t = from_ns; t <= to_ns; t += 5000000) {
    const Eigen::Isometry3d pose = ScrewBodyPose(t, t0_ns);
    const Eigen::Quaterniond q(pose.linear());
    std::snprintf(row, sizeof(row), "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,0,0,0,0,0,0,0,0,0\n",
                  static_cast<long long>(t), pose.translation().x(), pose.translation().y(), pose.translation().z(),
                  q.w(), q.x(), q.y(), q.z());
    text += row;
  }
  const fs::path dir = fs::path(root) / "mav0" / "state_groundtruth_estimate0";
  fs::create_directories(dir);
  io_internal::WriteTextFile((dir / "data.csv").string(), text);
}

RawStereoCalibration TinyCalibration(const std::string& root) {
  RawStereoCalibration raw;
  const EurocCamera cam0 = ReadEurocSensorYaml(root + "/mav0/cam0/sensor.yaml");
  const EurocCamera cam1 = ReadEurocSensorYaml(root + "/mav0/cam1/sensor.yaml");
  raw.left = cam0.intrinsics;
  raw.right = cam1.intrinsics;
  raw.right_from_left = cam1.body_from_sensor.inverse() * cam0.body_from_sensor;
  return raw;
}

// The error message of opening `root`, "" if it opens.
std::string OpenError(const std::string& root) {
  try {
    OpenEurocSequence(root);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(EurocSequence, GroundTruthFromBodyPosesIsTheCameraTrajectory) {
  const std::string root = testing::MakeTempDir("euroc");
  const TinyEuroc tiny;
  testing::WriteTinyEuroc(root, tiny);
  const int64_t t0 = tiny.left_ns.front();
  // Samples every 5 ms from 7 ms after the first frame to 3 ms before the last: frame i sits 3 ms past a
  // sample (interpolation weight 0.6), and the first and last frames lie outside the range.
  WriteScrewGroundTruth(root, t0 + 7000000, tiny.left_ns.back() - 3000000, t0);
  ::testing::internal::CaptureStderr();
  const auto sequence = OpenEurocSequence(root);
  const std::string warnings = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(std::count(warnings.begin(), warnings.end(), '\n'), 1) << warnings;
  EXPECT_NE(warnings.find("1 frames before and 1 after it are skipped"), std::string::npos) << warnings;

  ASSERT_EQ(sequence->NumFrames(), 10);
  const StereoRectifier rectifier(TinyCalibration(root));
  Trajectory world_from_cam0;
  for (int i = 1; i <= 10; ++i) world_from_cam0.push_back(ScrewBodyPose(tiny.left_ns[i], t0) * tiny.body_from_cam0);
  const Trajectory expected = RawToRectifiedPoses(world_from_cam0, rectifier.RectFromRawLeft());
  const auto ground_truth = sequence->GroundTruth();
  ASSERT_TRUE(ground_truth.has_value());
  ASSERT_EQ(ground_truth->size(), expected.size());
  double max_error = 0.0;
  for (size_t i = 0; i < expected.size(); ++i) {
    max_error = std::max(max_error, ((*ground_truth)[i].matrix() - expected[i].matrix()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(max_error, 1e-9);
  std::printf("ground truth vs analytic camera poses: max |difference| %.3g\n", max_error);
  EXPECT_TRUE((*ground_truth)[0].isApprox(Eigen::Isometry3d::Identity(), 1e-12));
  // Back in the raw camera: the plain T_BS conversion, rebased.
  const Trajectory raw = RectifiedToRawPoses(*ground_truth, rectifier.RectFromRawLeft());
  const Eigen::Isometry3d raw_motion = world_from_cam0[0].inverse() * world_from_cam0[9];
  EXPECT_LT((raw[9].matrix() - raw_motion.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_DOUBLE_EQ(sequence->Timestamps()[0], static_cast<double>(tiny.left_ns[1]) * 1e-9);
}

TEST(EurocSequence, TimestampsAreTheDatasetsInSeconds) {
  const std::string root = testing::MakeTempDir("euroc");
  const TinyEuroc tiny;
  testing::WriteTinyEuroc(root, tiny);
  const auto sequence = OpenEurocSequence(root + "/mav0");  // the mav0 folder itself also works
  ASSERT_EQ(sequence->NumFrames(), 12);
  EXPECT_FALSE(sequence->GroundTruth().has_value());
  for (int i = 0; i < 12; ++i) EXPECT_DOUBLE_EQ(sequence->Timestamps()[i], tiny.left_ns[i] * 1e-9);
  const StereoFrame frame = sequence->LoadFrame(3);
  EXPECT_EQ(frame.left.cols, 64);
  EXPECT_EQ(frame.left.rows, 48);
  EXPECT_EQ(frame.right.type(), CV_8UC1);
}

TEST(EurocSequence, MissingPartnerIsOneWarningAndASkippedFrame) {
  const std::string root = testing::MakeTempDir("euroc");
  TinyEuroc tiny;
  tiny.right_ns.erase(tiny.right_ns.begin() + 4);
  tiny.right_ns[6] += 400000;  // 0.4 ms late: still pairs (tolerance 1 ms)
  testing::WriteTinyEuroc(root, tiny);
  ::testing::internal::CaptureStderr();
  const auto sequence = OpenEurocSequence(root);
  const std::string warnings = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(std::count(warnings.begin(), warnings.end(), '\n'), 1) << warnings;
  ExpectOneLine(warnings.substr(0, warnings.size() - 1), "cam1/data.csv", std::to_string(tiny.left_ns[4]) + "; frame skipped");
  ASSERT_EQ(sequence->NumFrames(), 11);
  EXPECT_DOUBLE_EQ(sequence->Timestamps()[4], tiny.left_ns[5] * 1e-9);
}

TEST(EurocSequence, TimestampsThatNeverPairFail) {
  const std::string root = testing::MakeTempDir("euroc");
  TinyEuroc tiny;
  for (int64_t& t : tiny.right_ns) t += 10000000;  // 10 ms off: no pair within 1 ms
  testing::WriteTinyEuroc(root, tiny);
  ::testing::internal::CaptureStderr();
  const std::string message = OpenError(root);
  ::testing::internal::GetCapturedStderr();
  ExpectOneLine(message, root + "/mav0/cam1/data.csv", "no right timestamp pairs with a left one");
}

// Rewrites the entry of cam0/sensor.yaml that starts with `key` (with its continuation lines) to `replacement`.
void ReplaceYamlLine(const std::string& root, const std::string& key, const std::string& replacement) {
  const std::string path = root + "/mav0/cam0/sensor.yaml";
  std::string out;
  bool replacing = false;
  for (const auto& line : io_internal::ReadNonBlankLines(path)) {
    if (replacing && line.text.rfind("         ", 0) == 0) continue;  // continuation of T_BS.data
    replacing = line.text.rfind(key, 0) == 0;
    out += (replacing ? replacement : line.text) + "\n";
  }
  io_internal::WriteTextFile(path, out);
}

TEST(EurocSequence, BrokenSensorYamlIsOneLineNamingTheFile) {
  const TinyEuroc tiny;
  struct Case {
    std::string key, replacement, expected;
  };
  const std::vector<Case> cases = {
      {"intrinsics", "", "missing key 'intrinsics'"},
      {"intrinsics", "intrinsics: [-60, 61, 32.5, 23.5]", "focal length must be positive, got fx -60"},
      {"intrinsics", "intrinsics: [60, 61, 32.5]", "'intrinsics' must have 4 numbers, got 3"},
      {"  data", "  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]", "'T_BS.data' must have 16 numbers, got 12"},
      {"  rows", "  rows: 3", "'T_BS' must be a 4x4 matrix"},
      {"distortion_coefficients", "distortion_coefficients: [0.1, 0.2, 0.3]",
       "radial-tangential distortion needs 4, 5 or 8 coefficients, got 3"},
      {"distortion_model", "distortion_model: kannala", "'distortion_model' is 'kannala'"},
      {"resolution", "resolution: [64, 48, 3]", "'resolution' must have 2 numbers, got 3"},
      {"intrinsics", "intrinsics: [60, 61, 32.5, abc]", "'intrinsics': not a number"},
      {"T_BS", "T_BS: [", "not valid YAML"},
  };
  for (const Case& c : cases) {
    const std::string root = testing::MakeTempDir("euroc");
    testing::WriteTinyEuroc(root, tiny);
    ReplaceYamlLine(root, c.key, c.replacement);
    ExpectOneLine(OpenError(root), root + "/mav0/cam0/sensor.yaml", c.expected);
  }
}

TEST(EurocSequence, ImageOfTheWrongSizeIsOneLineNamingTheFile) {
  const TinyEuroc tiny;
  const std::string root = testing::MakeTempDir("euroc");
  testing::WriteTinyEuroc(root, tiny);
  const std::string first = root + "/mav0/cam1/data/" + std::to_string(tiny.right_ns[0]) + ".png";
  testing::WriteTinyImage(first, 65, 48, 0);
  ExpectOneLine(OpenError(root), first, "image is 65x48, the calibration says 64x48");

  testing::WriteTinyImage(first, 64, 48, 0);
  const std::string later = root + "/mav0/cam0/data/" + std::to_string(tiny.left_ns[5]) + ".png";
  testing::WriteTinyImage(later, 64, 47, 0);
  const auto sequence = OpenEurocSequence(root);
  try {
    sequence->LoadFrame(5);
    ADD_FAILURE() << "a wrong-size frame loaded";
  } catch (const InputError& e) {
    ExpectOneLine(e.what(), later, "image is 64x47, the calibration says 64x48");
  }
}

TEST(EurocSequence, MissingFilesAreOneLineNamingThem) {
  const TinyEuroc tiny;
  const std::string root = testing::MakeTempDir("euroc");
  ExpectOneLine(OpenError(root), root, "not a EuRoC folder");
  testing::WriteTinyEuroc(root, tiny);
  fs::remove(root + "/mav0/cam1/sensor.yaml");
  ExpectOneLine(OpenError(root), root + "/mav0/cam1/sensor.yaml", "calibration file not found");
  testing::WriteTinyEuroc(root, tiny);
  io_internal::WriteTextFile(root + "/mav0/cam0/data.csv", "#timestamp [ns],filename\n12x4,a.png\n");
  ExpectOneLine(OpenError(root), root + "/mav0/cam0/data.csv:2", "not a timestamp in nanoseconds: '12x4'");
}

}  // namespace
}  // namespace cforb
