// Text parsers: good files round-trip, every kind of bad file is one InputError naming the file and line.
#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "cforb/io/error.h"
#include "cforb/io/kitti_calib.h"
#include "cforb/io/trajectory_io.h"
#include "cforb/io/tsukuba.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

std::string WriteFile(const std::string& dir, const std::string& name, const std::string& contents) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << contents;
  return path;
}

// Runs `read` and returns the InputError message ("" when nothing was thrown).
template <typename Fn>
std::string ErrorOf(Fn&& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Eigen::Isometry3d RandomPose(std::mt19937& rng, double max_translation) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  pose.translation() = max_translation * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return pose;
}

Trajectory RandomTrajectory(int n, unsigned seed) {
  std::mt19937 rng(seed);
  Trajectory poses;
  for (int i = 0; i < n; ++i) poses.push_back(RandomPose(rng, 100.0));
  return poses;
}

double MaxDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

const char kGoodRow[] = "1 0 0 1.5 0 1 0 -2 0 0 1 3\n";

TEST(KittiTrajectory, WriteReadRoundTripIsExact) {
  const std::string dir = testing::MakeTempDir("io");
  const Trajectory poses = RandomTrajectory(20, 1);
  WriteKittiTrajectory(dir + "/t.txt", poses);
  const Trajectory read = ReadKittiTrajectory(dir + "/t.txt");
  ASSERT_EQ(read.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) EXPECT_EQ(MaxDifference(read[i], poses[i]), 0.0) << i;  // %.17g
}

TEST(KittiTrajectory, ReadsRealGroundTruthRow) {
  const std::string dir = testing::MakeTempDir("io");
  const std::string path = WriteFile(dir, "gt.txt",
                                     "9.999978e-01 5.272628e-04 -2.066935e-03 -4.690294e-02 -5.296506e-04 9.999992e-01 "
                                     "-1.154865e-03 -2.839928e-02 2.066324e-03 1.155958e-03 9.999971e-01 8.586941e-01\n\n");
  const Trajectory poses = ReadKittiTrajectory(path);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_DOUBLE_EQ(poses[0].translation().z(), 0.8586941);
  EXPECT_DOUBLE_EQ(poses[0].linear()(1, 0), -5.296506e-04);
}

TEST(KittiTrajectory, BadRowsNameFileAndLine) {
  const std::string dir = testing::MakeTempDir("io");
  const std::string prefix = dir + "/bad.txt:2: ";
  const auto error_for = [&](const std::string& second_row) {
    const std::string path = WriteFile(dir, "bad.txt", std::string(kGoodRow) + second_row);
    return ErrorOf([&] { ReadKittiTrajectory(path); });
  };
  EXPECT_EQ(error_for("1 0 0 1 0 1 0 2 0 0 1\n"), prefix + "expected 12 numbers, found 11");
  EXPECT_EQ(error_for("1 0 0 1 0 1 0 2 0 0 1 3 4\n"), prefix + "expected 12 numbers, found 13");
  EXPECT_EQ(error_for("1 0 0 1 0 1 0 x 0 0 1 3\n"), prefix + "not a number: 'x'");
  EXPECT_EQ(error_for("1 0 0 1 0 1 0 2e 0 0 1 3\n"), prefix + "not a number: '2e'");
  EXPECT_EQ(error_for("1 0 0 nan 0 1 0 2 0 0 1 3\n"), prefix + "not a finite number: 'nan'");
  EXPECT_EQ(error_for("1 0 0 inf 0 1 0 2 0 0 1 3\n"), prefix + "not a finite number: 'inf'");
  EXPECT_EQ(error_for("2 0 0 1 0 1 0 2 0 0 1 3\n").rfind(prefix + "not a rotation matrix", 0), 0u);
  EXPECT_EQ(error_for("-1 0 0 1 0 1 0 2 0 0 1 3\n").rfind(prefix + "not a rotation matrix", 0), 0u);  // mirror
  EXPECT_EQ(ErrorOf([&] { ReadKittiTrajectory(WriteFile(dir, "empty.txt", "\n")); }),
            dir + "/empty.txt: no poses (empty file)");
  EXPECT_EQ(ErrorOf([&] { ReadKittiTrajectory(dir + "/missing.txt"); }),
            dir + "/missing.txt: cannot open: No such file or directory");
  EXPECT_EQ(ErrorOf([&] { ReadKittiTrajectory(dir); }), dir + ": is a folder, expected a file");
}

TEST(KittiTrajectory, UnwritablePathIsInputError) {
  EXPECT_EQ(ErrorOf([] { WriteKittiTrajectory("/nonexistent_dir/t.txt", {}); }).rfind("/nonexistent_dir/t.txt: ", 0),
            0u);
}

TEST(TumTrajectory, WriteReadRoundTrip) {
  const std::string dir = testing::MakeTempDir("io");
  const Trajectory poses = RandomTrajectory(10, 2);
  std::vector<double> times;
  for (int i = 0; i < 10; ++i) times.push_back(0.1 * i);
  WriteTumTrajectory(dir + "/t.tum", poses, times);
  std::vector<double> read_times;
  const Trajectory read = ReadTumTrajectory(dir + "/t.tum", &read_times);
  ASSERT_EQ(read.size(), poses.size());
  EXPECT_EQ(read_times, times);
  // Quaternion -> matrix -> quaternion costs a few ulps.
  for (size_t i = 0; i < poses.size(); ++i) EXPECT_LT(MaxDifference(read[i], poses[i]), 1e-13) << i;
}

TEST(TumTrajectory, BadRows) {
  const std::string dir = testing::MakeTempDir("io");
  const auto error_for = [&](const std::string& contents) {
    const std::string path = WriteFile(dir, "t.tum", contents);
    return ErrorOf([&] { ReadTumTrajectory(path); });
  };
  const std::string prefix = dir + "/t.tum:";
  EXPECT_EQ(error_for("# comment\n0 1 2 3 0 0 0 1\n"), "");
  EXPECT_EQ(error_for("0 1 2 3 0 0 1\n"), prefix + "1: expected 8 numbers, found 7");
  EXPECT_EQ(error_for("0 1 2 3 0 0 0 2\n"), prefix + "1: quaternion is not unit length (norm 2)");
  EXPECT_EQ(error_for("1 1 2 3 0 0 0 1\n0.5 1 2 3 0 0 0 1\n"), prefix + "2: timestamp decreases");
  EXPECT_EQ(ErrorOf([&] { WriteTumTrajectory(dir + "/w.tum", RandomTrajectory(2, 3), {0.0}); }),
            dir + "/w.tum: cannot write TUM trajectory: 2 poses but 1 timestamps");
}

TEST(Timestamps, RoundTripAndBadLines) {
  const std::string dir = testing::MakeTempDir("io");
  WriteTimestamps(dir + "/times.txt", {0.0, 0.1, 0.2, 454.0});
  EXPECT_EQ(ReadTimestamps(dir + "/times.txt"), (std::vector<double>{0.0, 0.1, 0.2, 454.0}));
  const auto error_for = [&](const std::string& contents) {
    const std::string path = WriteFile(dir, "t.txt", contents);
    return ErrorOf([&] { ReadTimestamps(path); });
  };
  EXPECT_EQ(error_for("0\n0.1 0.2\n"), dir + "/t.txt:2: expected 1 numbers, found 2");
  EXPECT_EQ(error_for("0\nabc\n"), dir + "/t.txt:2: not a number: 'abc'");
  EXPECT_EQ(error_for("0.2\n0.1\n"), dir + "/t.txt:2: timestamp decreases");
  EXPECT_EQ(error_for(""), dir + "/t.txt: no timestamps (empty file)");
}

const char kKitti00Calib[] =
    "P0: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 0.000000000000e+00 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 0.000000000000e+00\n"
    "P1: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 -3.861448000000e+02 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 0.000000000000e+00\n"
    "P2: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 4.538225000000e+01 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 -1.130887000000e-01 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 3.779761000000e-03\n"
    "P3: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 -3.372877000000e+02 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 2.369057000000e+00 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 4.915215000000e-03\n";

TEST(KittiCalib, GrayAndColourBaselinesOfSequence00) {
  const std::string dir = testing::MakeTempDir("io");
  const std::string path = WriteFile(dir, "calib.txt", kKitti00Calib);
  const auto calib = ReadKittiCalib(path);
  EXPECT_EQ(calib.size(), 4u);
  const StereoRig gray = RigFromKittiCalib(calib, KittiCamera::kGray, path);
  EXPECT_DOUBLE_EQ(gray.f, 718.856);
  EXPECT_DOUBLE_EQ(gray.cu, 607.1928);
  EXPECT_DOUBLE_EQ(gray.cv, 185.2157);
  EXPECT_DOUBLE_EQ(gray.baseline, 386.1448 / 718.856);  // 0.53716 m
  const StereoRig colour = RigFromKittiCalib(calib, KittiCamera::kColor, path);
  EXPECT_DOUBLE_EQ(colour.baseline, (45.38225 + 337.2877) / 718.856);  // 0.53233 m
  // The naive -P3[0][3]/f = 0.4692 m would be 12 % short of the true colour baseline.
  EXPECT_GT(std::abs(colour.baseline - 337.2877 / 718.856) / colour.baseline, 0.11);
}

TEST(KittiCalib, WriteReadRoundTrip) {
  const std::string dir = testing::MakeTempDir("io");
  StereoRig rig;
  rig.f = 718.856;
  rig.cu = 607.1928;
  rig.cv = 185.2157;
  rig.baseline = 0.537150653;
  WriteKittiCalib(dir + "/calib.txt", rig);
  const auto calib = ReadKittiCalib(dir + "/calib.txt");
  for (KittiCamera camera : {KittiCamera::kGray, KittiCamera::kColor}) {
    const StereoRig read = RigFromKittiCalib(calib, camera, dir + "/calib.txt");
    EXPECT_EQ(read.f, rig.f);
    EXPECT_EQ(read.cu, rig.cu);
    EXPECT_EQ(read.cv, rig.cv);
    EXPECT_NEAR(read.baseline, rig.baseline, 1e-12);
  }
  StereoRig bad = rig;
  bad.baseline = 0.0;
  EXPECT_NE(ErrorOf([&] { WriteKittiCalib(dir + "/bad.txt", bad); }), "");
}

std::string Row(const std::string& label, double f, double tx) {
  return label + ": " + std::to_string(f) + " 0 600 " + std::to_string(tx) + " 0 " + std::to_string(f) +
         " 180 0 0 0 1 0\n";
}

TEST(KittiCalib, BadFilesNameFileAndLine) {
  const std::string dir = testing::MakeTempDir("io");
  const std::string path = dir + "/calib.txt";
  const auto read_error = [&](const std::string& contents) {
    WriteFile(dir, "calib.txt", contents);
    return ErrorOf([&] { ReadKittiCalib(path); });
  };
  const auto rig_error = [&](const std::string& contents, KittiCamera camera) {
    WriteFile(dir, "calib.txt", contents);
    return ErrorOf([&] { RigFromKittiCalib(ReadKittiCalib(path), camera, path); });
  };
  const std::string p0 = Row("P0", 700, 0);
  EXPECT_EQ(ErrorOf([&] { ReadKittiCalib(dir + "/none.txt"); }),
            dir + "/none.txt: cannot open: No such file or directory");
  EXPECT_EQ(read_error(""), path + ": no projection matrices (empty file)");
  EXPECT_EQ(read_error(p0 + "P1 700 0 600 -350 0 700 180 0 0 0 1 0\n"), path + ":2: expected 'LABEL: 12 numbers'");
  EXPECT_EQ(read_error(p0 + "P1: 700 0 600 -350 0 700 180 0 0 0 1\n"), path + ":2: expected 12 numbers, found 11");
  EXPECT_EQ(read_error(p0 + "P1: 700 0 600 -350 0 seven 180 0 0 0 1 0\n"), path + ":2: not a number: 'seven'");
  EXPECT_EQ(read_error(p0 + p0), path + ":2: duplicate matrix P0");
  EXPECT_EQ(rig_error(p0, KittiCamera::kGray), path + ": missing projection matrix P1");
  EXPECT_EQ(rig_error(p0 + Row("P1", 700, -350), KittiCamera::kColor), path + ": missing projection matrix P2");
  EXPECT_EQ(rig_error(p0 + Row("P1", 700, -350) + Row("P2", 700, 40), KittiCamera::kColor),
            path + ": missing projection matrix P3");
  EXPECT_EQ(rig_error(Row("P0", 0, 0) + Row("P1", 0, -350), KittiCamera::kGray),
            path + ": P0 focal length must be positive, got 0");
  EXPECT_EQ(rig_error(Row("P0", -700, 0) + Row("P1", -700, 350), KittiCamera::kGray),
            path + ": P0 focal length must be positive, got -700");
  EXPECT_EQ(rig_error(p0 + Row("P1", 700, 0), KittiCamera::kGray),
            path + ": stereo baseline from P0/P1 must be positive, got 0 m");
  EXPECT_EQ(rig_error(p0 + Row("P1", 700, 350), KittiCamera::kGray),
            path + ": stereo baseline from P0/P1 must be positive, got -0.5 m");
  EXPECT_EQ(rig_error(p0 + Row("P1", 710, -350), KittiCamera::kGray),
            path + ": P0 and P1 focal lengths differ (700 vs 710): not a rectified pair");
  EXPECT_EQ(rig_error(p0 + Row("P1", 700, -350), KittiCamera::kGray), "");
}

// Left-camera poses with the first at identity, as the reader returns them.
Trajectory HandHeldTrajectory(int n) {
  Trajectory poses;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = (Eigen::AngleAxisd(0.3 * std::sin(0.2 * i), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(0.1 * std::sin(0.3 * i), Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(0.05 * std::sin(0.5 * i), Eigen::Vector3d::UnitZ()))
                        .toRotationMatrix();
    pose.translation() = Eigen::Vector3d(0.3 * std::sin(0.1 * i), 0.02 * i, 0.05 * i);
    poses.push_back(i == 0 ? Eigen::Isometry3d::Identity() : poses.front() * pose);
  }
  return poses;
}

TEST(TsukubaTrack, WriteReadRoundTrip) {
  const std::string dir = testing::MakeTempDir("io");
  const Trajectory poses = HandHeldTrajectory(30);
  WriteTsukubaCameraTrack(dir + "/camera_track.txt", poses);
  const Trajectory read = ReadTsukubaCameraTrack(dir + "/camera_track.txt");
  ASSERT_EQ(read.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) EXPECT_LT(MaxDifference(read[i], poses[i]), 1e-12) << i;
}

// Hand-derived cases of the documented convention (docs/datasets.md): CG axes x right, y up, z back;
// R = Rz(C) Ry(B) Rx(A); position in cm of the baseline centre; left camera 5 cm to the -x side.
TEST(TsukubaTrack, ConventionOnHandMadeLines) {
  const std::string dir = testing::MakeTempDir("io");
  // Frame 1: at the origin. Frame 2: 100 cm along CG -z (= KITTI forward) and 20 cm up (= KITTI -y).
  // Frame 3: yawed by B = +90 deg about CG +y (up), which turns the CG view direction -z to -x (to the left):
  // in KITTI the left camera then looks along world -x, i.e. R * (0,0,1) = (-1,0,0).
  const std::string path = WriteFile(dir, "camera_track.txt", "0,0,0,0,0,0\n0,20,-100,0,0,0\n0,0,0,0,90,0\n");
  const Trajectory poses = ReadTsukubaCameraTrack(path);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_LT(MaxDifference(poses[0], Eigen::Isometry3d::Identity()), 1e-15);
  EXPECT_LT((poses[1].translation() - Eigen::Vector3d(0, -0.2, 1.0)).norm(), 1e-15);
  EXPECT_LT((poses[1].linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_LT((poses[2].linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);
  // The left camera sits 5 cm to the centre's -x side. Relative to frame 1's left camera (world x = -0.05), the
  // yawed left camera sits at the centre (+0.05 in x) plus R * (-0.05, 0, 0) = (0, 0, -0.05): facing world -x, the
  // camera's left is world -z.
  EXPECT_LT((poses[2].translation() - Eigen::Vector3d(0.05, 0.0, -0.05)).norm(), 1e-15);
  // A about the shared x axis keeps its sign; C about z (the viewing axis, reversed between conventions) flips.
  WriteFile(dir, "roll.txt", "0,0,0,0,0,0\n0,0,0,30,0,0\n0,0,0,0,0,30\n");
  const Trajectory rolled = ReadTsukubaCameraTrack(dir + "/roll.txt");
  EXPECT_LT((rolled[1].linear() - Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix())
                .norm(),
            1e-15);
  EXPECT_LT((rolled[2].linear() - Eigen::AngleAxisd(-30 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix())
                .norm(),
            1e-15);
}

TEST(TsukubaTrack, BadLines) {
  const std::string dir = testing::MakeTempDir("io");
  const auto error_for = [&](const std::string& contents) {
    const std::string path = WriteFile(dir, "camera_track.txt", contents);
    return ErrorOf([&] { ReadTsukubaCameraTrack(path); });
  };
  EXPECT_EQ(error_for("0,0,0,0,0,0\n1,2,3,4,5\n"), dir + "/camera_track.txt:2: expected 6 numbers, found 5");
  EXPECT_EQ(error_for("0,0,0,0,0,0\n1,2,3,4,5,z\n"), dir + "/camera_track.txt:2: not a number: 'z'");
  EXPECT_EQ(error_for(""), dir + "/camera_track.txt: no poses (empty file)");
}

}  // namespace
}  // namespace cforb
