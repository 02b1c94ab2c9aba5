// One's own rig: left/ and right/ folders plus a calibration file, in the cv::stereoCalibrate FileStorage
// format or as a Kalibr camchain.yaml. Both formats of the same rig rectify exactly like the EuRoC reader does;
// broken files are one-line errors naming the file and the key.
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cforb/io/calibration_file.h"
#include "cforb/io/error.h"
#include "cforb/io/raw_datasets.h"
#include "cforb/io/text_file.h"
#include "tests/io/euroc_fixture.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

namespace fs = std::filesystem;
using testing::ExpectOneLine;

// The tiny EuRoC folder's images copied into ROOT/left, ROOT/right, and its calibration.
RawStereoCalibration MakeFolderFromEuroc(const std::string& euroc_root, const std::string& root) {
  for (const auto& [cam, side] : {std::pair<std::string, std::string>{"cam0", "left"}, {"cam1", "right"}}) {
    fs::create_directories(fs::path(root) / side);
    for (const auto& entry : fs::directory_iterator(fs::path(euroc_root) / "mav0" / cam / "data")) {
      fs::copy_file(entry.path(), fs::path(root) / side / entry.path().filename());
    }
  }
  const EurocCamera cam0 = ReadEurocSensorYaml(euroc_root + "/mav0/cam0/sensor.yaml");
  const EurocCamera cam1 = ReadEurocSensorYaml(euroc_root + "/mav0/cam1/sensor.yaml");
  RawStereoCalibration raw;
  raw.left = cam0.intrinsics;
  raw.right = cam1.intrinsics;
  raw.right_from_left = cam1.body_from_sensor.inverse() * cam0.body_from_sensor;
  return raw;
}

std::string Row(const double* v, int n) {
  std::string text = "[";
  char number[32];
  for (int i = 0; i < n; ++i) {
    std::snprintf(number, sizeof(number), "%s%.17g", i == 0 ? "" : ", ", v[i]);
    text += number;
  }
  return text + "]";
}

void WriteKalibr(const std::string& path, const RawStereoCalibration& raw) {
  std::string text;
  const CameraIntrinsics* cameras[2] = {&raw.left, &raw.right};
  for (int c = 0; c < 2; ++c) {
    const CameraIntrinsics& k = *cameras[c];
    const double intrinsics[4] = {k.fx, k.fy, k.cx, k.cy};
    text += "cam" + std::to_string(c) + ":\n";
    if (c == 1) {
      text += "  T_cn_cnm1:\n";
      const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> t = raw.right_from_left.matrix();
      for (int r = 0; r < 4; ++r) text += "  - " + Row(t.data() + 4 * r, 4) + "\n";
    }
    text += "  cam_overlaps: [" + std::to_string(1 - c) + "]\n  camera_model: pinhole\n";
    text += "  distortion_coeffs: " + Row(k.distortion.data(), static_cast<int>(k.distortion.size())) + "\n";
    text += "  distortion_model: radtan\n  intrinsics: " + Row(intrinsics, 4) + "\n";
    text += "  resolution: [" + std::to_string(k.width) + ", " + std::to_string(k.height) + "]\n";
    text += "  rostopic: /cam" + std::to_string(c) + "/image_raw\n";
  }
  io_internal::WriteTextFile(path, text);
}

void ExpectSameFrames(const StereoSequence& a, const StereoSequence& b) {
  ASSERT_EQ(a.NumFrames(), b.NumFrames());
  EXPECT_NEAR(a.Calibration().rig.f, b.Calibration().rig.f, 1e-9);
  EXPECT_NEAR(a.Calibration().rig.cu, b.Calibration().rig.cu, 1e-9);
  EXPECT_NEAR(a.Calibration().rig.cv, b.Calibration().rig.cv, 1e-9);
  EXPECT_NEAR(a.Calibration().rig.baseline, b.Calibration().rig.baseline, 1e-12);
  for (int i : {0, a.NumFrames() - 1}) {
    const StereoFrame fa = a.LoadFrame(i), fb = b.LoadFrame(i);
    EXPECT_EQ(cv::norm(fa.left, fb.left, cv::NORM_INF), 0.0) << i;
    EXPECT_EQ(cv::norm(fa.right, fb.right, cv::NORM_INF), 0.0) << i;
  }
}

TEST(StereoFolder, OpenCvAndKalibrFilesRectifyLikeEuroc) {
  const std::string euroc = testing::MakeTempDir("folder_euroc");
  testing::WriteTinyEuroc(euroc, testing::TinyEuroc());
  const auto reference = OpenEurocSequence(euroc);

  const std::string opencv_root = testing::MakeTempDir("folder_opencv");
  const RawStereoCalibration raw = MakeFolderFromEuroc(euroc, opencv_root);
  WriteOpenCvStereoCalibration(opencv_root + "/calibration.yaml", raw);
  const auto from_opencv = OpenStereoFolder(opencv_root);
  ExpectSameFrames(*reference, *from_opencv);
  EXPECT_DOUBLE_EQ(from_opencv->Timestamps()[3], 0.3);  // no times.txt: i / 10 fps

  const std::string kalibr_root = testing::MakeTempDir("folder_kalibr");
  MakeFolderFromEuroc(euroc, kalibr_root);
  WriteKalibr(kalibr_root + "/camchain.yaml", raw);
  std::vector<double> times;
  for (int i = 0; i < reference->NumFrames(); ++i) times.push_back(100.0 + 0.05 * i);
  WriteTimestamps(kalibr_root + "/times.txt", times);
  const auto from_kalibr = OpenStereoFolder(kalibr_root);
  ExpectSameFrames(*reference, *from_kalibr);
  EXPECT_NEAR(from_kalibr->Timestamps()[2], 100.1, 1e-6);  // times.txt is written with %.6e
}

std::string FolderError(const std::string& root, const std::string& calibration = "") {
  try {
    StereoFolderOptions options;
    options.calibration = calibration;
    OpenStereoFolder(root, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// An OpenCV calibration file as cv::FileStorage writes it, with `key`'s entry replaced (or dropped when empty).
std::string OpenCvFileWith(const RawStereoCalibration& raw, const std::string& path, const std::string& key,
                           const std::string& replacement) {
  WriteOpenCvStereoCalibration(path, raw);
  std::string out;
  bool skipping = false;
  for (const auto& line : io_internal::ReadNonBlankLines(path)) {
    const bool top_level = !line.text.empty() && line.text[0] != ' ';
    if (top_level) skipping = line.text.rfind(key + ":", 0) == 0;
    if (skipping) {
      if (top_level && !replacement.empty()) out += replacement + "\n";
      continue;
    }
    out += line.text + "\n";
  }
  io_internal::WriteTextFile(path, out);
  return path;
}

TEST(StereoFolder, BrokenCalibrationFilesAreOneLineErrors) {
  const std::string euroc = testing::MakeTempDir("folder_euroc");
  testing::WriteTinyEuroc(euroc, testing::TinyEuroc());
  const std::string root = testing::MakeTempDir("folder_bad");
  const RawStereoCalibration raw = MakeFolderFromEuroc(euroc, root);
  const std::string path = root + "/calibration.yaml";
  struct Case {
    std::string key, replacement, expected;
  };
  const std::string k1_2x3 = "K1: !!opencv-matrix\n   rows: 2\n   cols: 3\n   dt: d\n   data: [ 60., 0., 32.5, 0., 61., 23.5 ]";
  const std::string k2_negative =
      "K2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 0., 0., 32.5, 0., 61., 23.5, 0., 0., 1. ]";
  const std::string d1_three = "D1: !!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n   data: [ 0.1, 0.2, 0.3 ]";
  const std::string t_2x1 = "T: !!opencv-matrix\n   rows: 2\n   cols: 1\n   dt: d\n   data: [ -0.1, 0. ]";
  const std::vector<Case> cases = {
      {"K2", "", "missing key 'K2'"},
      {"image_height", "", "missing key 'image_height'"},
      {"K1", k1_2x3, "'K1' must be a 3x3 matrix, got 2x3"},
      {"K2", k2_negative, "right camera: focal length must be positive, got fx 0"},
      {"D1", d1_three, "left camera: radial-tangential distortion needs 4, 5 or 8 coefficients, got 3"},
      {"T", t_2x1, "'T' must be a 3x1 matrix, got 2x1"},
      {"image_width", "image_width: 0", "image size must be positive, got 0x48"},
      {"distortion_model", "distortion_model: kb4", "'distortion_model' is 'kb4'"},
  };
  for (const Case& c : cases) {
    OpenCvFileWith(raw, path, c.key, c.replacement);
    ExpectOneLine(FolderError(root), path, c.expected);
  }
  io_internal::WriteTextFile(path, "%YAML:1.0\nK1: [unclosed\n");
  ExpectOneLine(FolderError(root), path, "not a valid OpenCV FileStorage YAML/XML file");

  fs::remove(path);
  ExpectOneLine(FolderError(root), root, "no calibration file");
  // Kalibr: drop or break lines of a valid camchain.yaml.
  const std::string kalibr = root + "/camchain.yaml";
  const auto kalibr_with = [&](const std::string& prefix, const std::string& replacement, int drop_after = 0) {
    WriteKalibr(kalibr, raw);
    std::string out;
    int dropping = 0;
    for (const auto& line : io_internal::ReadNonBlankLines(kalibr)) {
      if (dropping > 0) {
        --dropping;
        continue;
      }
      if (line.text.rfind(prefix, 0) == 0) {
        if (!replacement.empty()) out += replacement + "\n";
        dropping = drop_after;
        continue;
      }
      out += line.text + "\n";
    }
    io_internal::WriteTextFile(kalibr, out);
  };
  kalibr_with("  T_cn_cnm1:", "", 4);
  ExpectOneLine(FolderError(root), kalibr, "missing key 'cam1.T_cn_cnm1'");
  kalibr_with("  T_cn_cnm1:", "  T_cn_cnm1:", 1);  // three rows left
  ExpectOneLine(FolderError(root), kalibr, "'cam1.T_cn_cnm1' must be a 4x4 matrix (4 rows)");
  kalibr_with("cam0:", "cam0: 5", 7);  // cam0's seven entries dropped, a number in their place
  ExpectOneLine(FolderError(root), kalibr, "'cam0' must be a map of keys");
  kalibr_with("  camera_model: pinhole", "  camera_model: omni");
  ExpectOneLine(FolderError(root), kalibr, "'cam0.camera_model' is 'omni', only pinhole is supported");

  // Images that do not fit the calibration, and unpaired folders.
  WriteKalibr(kalibr, raw);
  std::vector<std::string> lefts;
  for (const auto& e : fs::directory_iterator(root + "/left")) lefts.push_back(e.path().string());
  std::sort(lefts.begin(), lefts.end());
  testing::WriteTinyImage(lefts[0], 64, 50, 1);
  ExpectOneLine(FolderError(root), lefts[0], "image is 64x50, the calibration says 64x48");
  fs::remove(lefts[0]);
  ExpectOneLine(FolderError(root), root + "/right", "has 12 images but left/ has 11 (pairs are made by sorted name)");
}

}  // namespace
}  // namespace cforb
