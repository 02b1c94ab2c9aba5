// FREAK (cforb/features/freak.h) on real KITTI 06 frames: invariance to rotation and scale measured as matching
// recall next to cv::ORB and cv::BRISK descriptors on the same keypoints, determinism, the spread of unrelated
// descriptors, cv::Feature2D drop-in use and border handling.
#include "cforb/features/freak.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cforb/features/hamming.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

cv::Mat LoadGray(const std::string& root, const std::string& relative) {
  const cv::Mat image = cv::imread(root + "/" + relative, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(image.empty()) << root + "/" + relative;
  return image;
}

cv::Mat Frame06(const std::string& root, int index = 0) {
  char name[64];
  std::snprintf(name, sizeof(name), "kitti/sequences/06/image_0/%06d.png", index);
  return LoadGray(root, name);
}

std::vector<cv::KeyPoint> DetectOrb(const cv::Mat& image, int n) {
  std::vector<cv::KeyPoint> keypoints;
  cv::ORB::create(n)->detect(image, keypoints);
  return keypoints;
}

// Rotation by `degrees` about the image centre and scaling by `scale`, shifted so the whole warped image fits the
// returned canvas size.
struct Warp {
  cv::Mat affine;  // 2x3 CV_64F, original -> warped pixel coordinates
  cv::Size size;
};

Warp MakeWarp(const cv::Size& size, double degrees, double scale) {
  const cv::Point2f centre(0.5f * (size.width - 1), 0.5f * (size.height - 1));
  cv::Mat affine = cv::getRotationMatrix2D(centre, degrees, scale);
  std::vector<cv::Point2f> corners = {{0, 0}, {size.width - 1.0f, 0}, {0, size.height - 1.0f},
                                      {size.width - 1.0f, size.height - 1.0f}};
  cv::transform(corners, corners, affine);
  float min_x = corners[0].x, max_x = corners[0].x, min_y = corners[0].y, max_y = corners[0].y;
  for (const cv::Point2f& c : corners) {
    min_x = std::min(min_x, c.x);
    max_x = std::max(max_x, c.x);
    min_y = std::min(min_y, c.y);
    max_y = std::max(max_y, c.y);
  }
  affine.at<double>(0, 2) -= min_x;
  affine.at<double>(1, 2) -= min_y;
  return {affine, cv::Size(static_cast<int>(std::ceil(max_x - min_x)) + 1, static_cast<int>(std::ceil(max_y - min_y)) + 1)};
}

cv::Point2f Apply(const cv::Mat& affine, const cv::Point2f& p) {
  const auto* a = affine.ptr<double>();
  return {static_cast<float>(a[0] * p.x + a[1] * p.y + a[2]), static_cast<float>(a[3] * p.x + a[4] * p.y + a[5])};
}

// Descriptors of three extractors restricted to the keypoints all three keep (tracked through class_id).
struct Described {
  std::vector<cv::Point2f> points;
  std::map<std::string, cv::Mat> descriptors;
};

const std::vector<std::string> kExtractors = {"FREAK", "ORB", "BRISK"};

// Created once: building BRISK's pattern is not free.
cv::Ptr<cv::Feature2D> Extractor(const std::string& name) {
  static const std::map<std::string, cv::Ptr<cv::Feature2D>> extractors = {
      {"FREAK", Freak::create()}, {"ORB", cv::ORB::create()}, {"BRISK", cv::BRISK::create()}};
  return extractors.at(name);
}

Described DescribeAll(const cv::Mat& image, std::vector<cv::KeyPoint> keypoints) {
  for (size_t i = 0; i < keypoints.size(); ++i) keypoints[i].class_id = static_cast<int>(i);
  std::map<std::string, std::map<int, cv::Mat>> rows;
  std::set<int> common;
  for (size_t i = 0; i < keypoints.size(); ++i) common.insert(static_cast<int>(i));
  for (const std::string& name : kExtractors) {
    std::vector<cv::KeyPoint> kept = keypoints;
    cv::Mat descriptors;
    Extractor(name)->compute(image, kept, descriptors);
    std::set<int> ids;
    for (size_t k = 0; k < kept.size(); ++k) {
      rows[name][kept[k].class_id] = descriptors.row(static_cast<int>(k));
      ids.insert(kept[k].class_id);
    }
    std::set<int> both;
    std::set_intersection(common.begin(), common.end(), ids.begin(), ids.end(), std::inserter(both, both.begin()));
    common = both;
  }
  Described out;
  for (int id : common) out.points.push_back(keypoints[id].pt);
  for (const std::string& name : kExtractors) {
    for (int id : common) out.descriptors[name].push_back(rows[name][id]);
  }
  return out;
}

using Distance = std::function<int(const uint8_t*, const uint8_t*, int)>;

// Recall of nearest-neighbour matching: among original keypoints that have a warped keypoint within 3 px of their
// mapped position, the fraction whose descriptor nearest neighbour in the warped image is within 3 px.
double Recall(const Described& original, const Described& warped, const cv::Mat& affine, const std::string& name,
              const Distance& distance) {
  constexpr float kTolerance = 3.0f;
  const cv::Mat& a = original.descriptors.at(name);
  const cv::Mat& b = warped.descriptors.at(name);
  int with_truth = 0;
  int correct = 0;
  for (size_t i = 0; i < original.points.size(); ++i) {
    const cv::Point2f mapped = Apply(affine, original.points[i]);
    bool has_truth = false;
    int best = kNoMatch;
    int best_j = -1;
    for (size_t j = 0; j < warped.points.size(); ++j) {
      has_truth = has_truth || cv::norm(warped.points[j] - mapped) < kTolerance;
      const int d = distance(a.ptr<uint8_t>(static_cast<int>(i)), b.ptr<uint8_t>(static_cast<int>(j)), a.cols);
      if (d < best) {
        best = d;
        best_j = static_cast<int>(j);
      }
    }
    if (!has_truth) continue;
    ++with_truth;
    if (best_j >= 0 && cv::norm(warped.points[best_j] - mapped) < kTolerance) ++correct;
  }
  return with_truth > 0 ? static_cast<double>(correct) / with_truth : 0.0;
}

struct TransformCase {
  const char* name;
  double degrees;
  double scale;
  double min_freak_recall;  // measured value minus a margin (docs/freak.md)
};

// Measured FREAK recall (docs/freak.md): 0.897 0.878 0.867 0.983 0.795 0.846; bounds are 0.03 below.
const TransformCase kCases[] = {
    {"rot15", 15, 1.0, 0.867}, {"rot30", 30, 1.0, 0.848},     {"rot60", 60, 1.0, 0.837},
    {"rot90", 90, 1.0, 0.953}, {"scale0.75", 0, 0.75, 0.765}, {"scale1.33", 0, 1.33, 0.816},
};

// Measured bounds (docs/freak.md).
// Coarse threshold 30 of 128 bits: rot30 recall 0.878 as without the cascade, 0.881 of candidates rejected.
constexpr int kDocumentedCoarseThreshold = 30;
constexpr double kMinRejectedAtDocumentedThreshold = 0.85;
// Measured 190.4 of 512: trained bits are not balanced (sum 2p(1-p) = 186.7 on the training set, see docs).
constexpr double kUnrelatedMeanLow = 180.0;
constexpr double kUnrelatedMeanHigh = 200.0;

const Distance kFullHamming = [](const uint8_t* x, const uint8_t* y, int bytes) {
  return HammingDistance(x, y, bytes);
};

TEST(FreakRealData, RecallUnderRotationAndScale) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const cv::Mat image = Frame06(root);
  const Described original = DescribeAll(image, DetectOrb(image, 1500));
  std::printf("| transform | keypoints kept (orig/warped) | FREAK | ORB | BRISK |\n|---|---|---|---|---|\n");
  for (const TransformCase& c : kCases) {
    const Warp warp = MakeWarp(image.size(), c.degrees, c.scale);
    cv::Mat warped_image;
    cv::warpAffine(image, warped_image, warp.affine, warp.size, cv::INTER_LINEAR);
    const Described warped = DescribeAll(warped_image, DetectOrb(warped_image, 1500));
    std::map<std::string, double> recall;
    for (const std::string& name : kExtractors) recall[name] = Recall(original, warped, warp.affine, name, kFullHamming);
    std::printf("| %s | %zu / %zu | %.3f | %.3f | %.3f |\n", c.name, original.points.size(), warped.points.size(),
                recall["FREAK"], recall["ORB"], recall["BRISK"]);
    EXPECT_GE(recall["FREAK"], c.min_freak_recall) << c.name;
  }
}


// The cascade (hamming.h) compares the last 48 bytes only when the first 16 pass; this sweep prints, per coarse
// threshold, the recall it keeps and the share of candidate pairs it rejects after 16 bytes (docs/freak.md).
TEST(FreakRealData, CascadeThresholdKeepsRecall) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const cv::Mat image = Frame06(root);
  const Described original = DescribeAll(image, DetectOrb(image, 1500));
  const TransformCase& c = kCases[1];  // rot30
  const Warp warp = MakeWarp(image.size(), c.degrees, c.scale);
  cv::Mat warped_image;
  cv::warpAffine(image, warped_image, warp.affine, warp.size, cv::INTER_LINEAR);
  const Described warped = DescribeAll(warped_image, DetectOrb(warped_image, 1500));
  const double full = Recall(original, warped, warp.affine, "FREAK", kFullHamming);
  std::printf("| coarse threshold (of 128 bits) | recall rot30 | candidates rejected after 16 bytes |\n|---|---|---|\n");
  std::map<int, std::pair<double, double>> sweep;
  for (int threshold : {20, 25, 30, 35, 40, 128}) {
    long rejected = 0;
    long total = 0;
    const Distance cascade = [&](const uint8_t* x, const uint8_t* y, int bytes) {
      const int d = CascadeHammingDistance(x, y, bytes, threshold);
      rejected += d == kNoMatch;
      ++total;
      return d;
    };
    const double recall = Recall(original, warped, warp.affine, "FREAK", cascade);
    sweep[threshold] = {recall, static_cast<double>(rejected) / total};
    std::printf("| %d | %.3f | %.3f |\n", threshold, recall, sweep[threshold].second);
  }
  EXPECT_DOUBLE_EQ(sweep[128].first, full);  // no rejection at all: the cascade is plain Hamming
  EXPECT_EQ(sweep[128].second, 0.0);
  // The documented threshold (docs/freak.md): loses at most 0.01 recall and rejects most candidates early.
  EXPECT_GE(sweep[kDocumentedCoarseThreshold].first, full - 0.01);
  EXPECT_GE(sweep[kDocumentedCoarseThreshold].second, kMinRejectedAtDocumentedThreshold);
}

TEST(FreakRealData, SamePatchGivesIdenticalBits) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const cv::Mat image = Frame06(root);
  // The same 120x120 patch pasted twice into one canvas, at an integer offset of (200, 30).
  const cv::Rect patch(500, 150, 120, 120);
  cv::Mat canvas(200, 400, CV_8U, cv::Scalar(0));
  image(patch).copyTo(canvas(cv::Rect(10, 10, 120, 120)));
  image(patch).copyTo(canvas(cv::Rect(210, 40, 120, 120)));
  std::vector<cv::KeyPoint> keypoints;
  for (float size : {31.0f, 40.0f}) {
    keypoints.emplace_back(cv::Point2f(70.3f, 70.6f), size);
    keypoints.emplace_back(cv::Point2f(270.3f, 100.6f), size);
  }
  cv::Ptr<Freak> freak = Freak::create();
  cv::Mat first, second;
  std::vector<cv::KeyPoint> kept_first = keypoints, kept_second = keypoints;
  freak->compute(canvas, kept_first, first);
  freak->compute(canvas, kept_second, second);
  ASSERT_EQ(first.rows, 4);
  EXPECT_EQ(cv::norm(first, second, cv::NORM_HAMMING), 0.0);  // twice the same call
  for (int k = 0; k < 4; k += 2) {
    EXPECT_EQ(HammingDistance(first.ptr<uint8_t>(k), first.ptr<uint8_t>(k + 1), 64), 0) << "size " << k;
    EXPECT_NEAR(kept_first[k].angle, kept_first[k + 1].angle, 1e-3);  // integral sums differ in rounding only
  }
  // Not a constant descriptor: the two sizes sample different fields.
  EXPECT_GT(HammingDistance(first.ptr<uint8_t>(0), first.ptr<uint8_t>(2), 64), 10);
}

TEST(FreakRealData, UnrelatedPatchesAreHalfTheBitsApart) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  // Keypoints of two different sequences (06 and 00): no patch is shared.
  const cv::Mat a = Frame06(root);
  const cv::Mat b = LoadGray(root, "kitti/sequences/00/image_0/000000.png");
  std::vector<cv::KeyPoint> ka = DetectOrb(a, 1000), kb = DetectOrb(b, 1000);
  cv::Mat da, db;
  Freak::create()->compute(a, ka, da);
  Freak::create()->compute(b, kb, db);
  ASSERT_GT(da.rows, 500);
  ASSERT_GT(db.rows, 500);
  double sum = 0.0;
  long count = 0;
  for (int i = 0; i < da.rows; ++i) {
    for (int j = 0; j < db.rows; ++j) {
      sum += HammingDistance(da.ptr<uint8_t>(i), db.ptr<uint8_t>(j), 64);
      ++count;
    }
  }
  const double mean = sum / count;
  std::printf("mean Hamming distance of unrelated descriptors: %.1f of 512 bits\n", mean);
  EXPECT_GT(mean, kUnrelatedMeanLow);
  EXPECT_LT(mean, kUnrelatedMeanHigh);
}

TEST(FreakRealData, DropsInAsFeature2D) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const cv::Mat image = Frame06(root);
  // An exact integer shift of the frame: every descriptor must reappear bit for bit.
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 17, 0, 1, 9);
  cv::Mat shifted;
  cv::warpAffine(image, shifted, shift, image.size() + cv::Size(17, 9), cv::INTER_NEAREST);
  std::vector<cv::KeyPoint> keypoints = DetectOrb(image, 500), moved;
  for (cv::KeyPoint k : keypoints) {
    k.pt += cv::Point2f(17, 9);
    moved.push_back(k);
  }
  cv::Ptr<cv::Feature2D> extractor = Freak::create();
  EXPECT_EQ(extractor->descriptorSize(), 64);
  EXPECT_EQ(extractor->descriptorType(), CV_8U);
  EXPECT_EQ(extractor->defaultNorm(), cv::NORM_HAMMING);
  EXPECT_EQ(extractor->getDefaultName(), "CFORB.Freak");
  cv::Mat d1, d2;
  extractor->compute(image, keypoints, d1);
  extractor->compute(shifted, moved, d2);
  ASSERT_EQ(d1.rows, static_cast<int>(keypoints.size()));
  ASSERT_EQ(d1.rows, d2.rows);
  ASSERT_GT(d1.rows, 450);
  EXPECT_EQ(d1.type(), CV_8UC1);
  EXPECT_EQ(d1.cols, 64);
  std::vector<cv::DMatch> matches;
  cv::BFMatcher(extractor->defaultNorm(), /*crossCheck=*/true).match(d1, d2, matches);
  int exact = 0;
  for (const cv::DMatch& m : matches) {
    exact += m.distance == 0.0f && cv::norm(moved[m.trainIdx].pt - keypoints[m.queryIdx].pt - cv::Point2f(17, 9)) < 1e-3;
  }
  // Keypoints at the same position on different ORB levels may share a descriptor; all others match exactly.
  EXPECT_GE(exact, static_cast<int>(0.97 * d1.rows));
  // No detector: detect() through the base class must refuse clearly.
  std::vector<cv::KeyPoint> none;
  EXPECT_THROW(extractor->detect(image, none), std::invalid_argument);
}

TEST(Freak, RemovesKeypointsWhosePatternLeavesTheImage) {
  cv::Mat image(200, 300, CV_8U);
  cv::randu(image, 0, 255);
  // Size 31 is the reference size: the pattern radius is pattern_scale = 22 px.
  const std::vector<cv::KeyPoint> keypoints = {
      {cv::Point2f(21.9f, 100), 31},  {cv::Point2f(22.0f, 100), 31},  {cv::Point2f(150, 5), 31},
      {cv::Point2f(150, 100), 31},    {cv::Point2f(277.0f, 100), 31}, {cv::Point2f(277.1f, 100), 31},
      {cv::Point2f(150, 177.5f), 31}, {cv::Point2f(150, 60), 93},     {cv::Point2f(150, 100), 93}};
  for (bool integer_boxes : {false, true}) {
    FreakOptions options;
    options.integer_boxes = integer_boxes;
    std::vector<cv::KeyPoint> kept = keypoints;
    cv::Mat descriptors;
    Freak::create(options)->compute(image, kept, descriptors);
    // Size 93 = 3 x reference: radius 66 px (scale index rounding gives 2^(25/16) = 2.95, radius 65.0). Integer
    // boxes test the fit on the keypoint's pixel: 21.9 -> 22 and 277.1 -> 277 fit, 177.5 -> 178 does not.
    const std::vector<int> expected = integer_boxes ? std::vector<int>{0, 1, 3, 4, 5, 8} : std::vector<int>{1, 3, 4, 8};
    ASSERT_EQ(kept.size(), expected.size()) << integer_boxes;
    ASSERT_EQ(descriptors.rows, static_cast<int>(expected.size()));
    for (size_t k = 0; k < expected.size(); ++k) {
      EXPECT_EQ(kept[k].pt, keypoints[expected[k]].pt) << k;
      // Rows follow the kept keypoints: describing a kept keypoint alone gives the same row.
      std::vector<cv::KeyPoint> alone = {keypoints[expected[k]]};
      cv::Mat single;
      Freak::create(options)->compute(image, alone, single);
      EXPECT_EQ(cv::norm(single.row(0), descriptors.row(static_cast<int>(k)), cv::NORM_HAMMING), 0.0) << k;
    }
    std::vector<cv::KeyPoint> empty;
    Freak::create(options)->compute(image, empty, descriptors);
    EXPECT_EQ(descriptors.rows, 0);
  }
}

// The integer-box tables are built on first use of a scale; the frontend describes the left and right images
// on two threads with one Freak, so two threads that meet a new scale together must get what one thread gets.
TEST(Freak, TablesBuiltOnFirstUseAgreeAcrossThreads) {
  cv::Mat image(300, 400, CV_8U);
  cv::randu(image, 0, 255);
  std::vector<cv::KeyPoint> keypoints;
  for (int k = 0; k < 200; ++k) {
    const cv::Point2f pt(100.0f + static_cast<float>(k % 20) * 10, 100.0f + static_cast<float>(k / 20) * 10);
    keypoints.emplace_back(pt, 31.0f + static_cast<float>(k % 3));  // sizes 31-33: pattern scales 16 and 17
  }
  std::vector<cv::KeyPoint> alone = keypoints;
  cv::Mat expected;
  Freak::create()->compute(image, alone, expected);
  const cv::Ptr<Freak> shared = Freak::create();
  std::vector<cv::KeyPoint> kept[2] = {keypoints, keypoints};
  cv::Mat descriptors[2];
  std::thread other([&] { shared->compute(image, kept[1], descriptors[1]); });
  shared->compute(image, kept[0], descriptors[0]);
  other.join();
  for (int t = 0; t < 2; ++t) {
    ASSERT_EQ(descriptors[t].rows, expected.rows);
    EXPECT_EQ(cv::norm(descriptors[t], expected, cv::NORM_HAMMING), 0.0) << t;
  }
}

TEST(Freak, SizelessKeypointsTakeTheReferenceScale) {
  cv::Mat image(200, 300, CV_8U);
  cv::randu(image, 0, 255);
  FreakOptions options;
  options.n_octaves = 1;  // scales 0.5 .. 0.96: the reference scale 1 is clamped to the last one
  std::vector<cv::KeyPoint> keypoints = {{cv::Point2f(150, 100), 0.0f}, {cv::Point2f(150, 100), 29.8f}};
  cv::Mat descriptors;
  Freak::create(options)->compute(image, keypoints, descriptors);
  ASSERT_EQ(descriptors.rows, 2);
  EXPECT_EQ(cv::norm(descriptors.row(0), descriptors.row(1), cv::NORM_HAMMING), 0.0);
  // Upright pattern without scale normalisation: the angle is left alone, any size gives the same bits.
  options = FreakOptions{};
  options.orientation_normalized = false;
  options.scale_normalized = false;
  keypoints = {{cv::Point2f(150, 100), 10.0f, 45.0f}, {cv::Point2f(150, 100), 60.0f, 45.0f}};
  Freak::create(options)->compute(image, keypoints, descriptors);
  ASSERT_EQ(descriptors.rows, 2);
  EXPECT_EQ(cv::norm(descriptors.row(0), descriptors.row(1), cv::NORM_HAMMING), 0.0);
  EXPECT_EQ(keypoints[0].angle, 45.0f);
}

TEST(Freak, OptionsCheck) {
  FreakOptions options;
  EXPECT_NO_THROW(options.Check());
  options.pattern_scale = 0.0f;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  EXPECT_THROW(Freak::create(options), std::invalid_argument);
  options = FreakOptions{};
  options.n_octaves = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options.n_octaves = 9;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(Freak, PairTableIsValidAndCoarseFirst) {
  const auto& pairs = FreakPairs();
  const auto& unit = FreakPattern::UnitPattern();
  std::set<std::pair<int, int>> seen;
  for (const FreakPair& p : pairs) {
    ASSERT_GE(p.a, 0);
    ASSERT_LT(p.b, FreakPattern::kNumFields);
    ASSERT_NE(p.a, p.b);
    EXPECT_TRUE(seen.insert({std::min(p.a, p.b), std::max(p.a, p.b)}).second) << p.a << "," << p.b;
  }
  // Coarse to fine: the first 128 tests (the cascade's 16 bytes) use larger fields than any later test.
  auto size = [&](const FreakPair& p) { return unit[p.a].sigma + unit[p.b].sigma; };
  for (int i = 1; i < 512; ++i) EXPECT_GE(size(pairs[i - 1]), size(pairs[i]) - 1e-6f) << i;
  EXPECT_GT(size(pairs[0]), 2.0f * size(pairs[511]));
}

TEST(Freak, UnitPatternGeometry) {
  const auto& unit = FreakPattern::UnitPattern();
  // Outer ring + its sigma reaches radius 1; the centre field sits at the keypoint.
  EXPECT_NEAR(std::hypot(unit[0].x, unit[0].y) + unit[0].sigma, 1.0f, 1e-6f);
  EXPECT_EQ(unit[42].x, 0.0f);
  EXPECT_EQ(unit[42].y, 0.0f);
  // Odd rings are turned by 30 degrees against even ones.
  EXPECT_NEAR(std::atan2(unit[6].y, unit[6].x) - std::atan2(unit[0].y, unit[0].x), M_PI / 6, 1e-6);
  for (int i = 0; i < 42; ++i) EXPECT_NEAR(unit[i].sigma, 0.5f * std::hypot(unit[i].x, unit[i].y), 1e-6f) << i;
}

// A plain re-implementation of FREAK's documented sub-pixel arithmetic (FreakOptions::integer_boxes = false; one
// box at a time, all 43 fields in both passes, the comparisons one by one), against which the optimised paths (the
// 30-field upright pass, the AVX2 lanes) must be bit-identical. Keypoints of the reference size (radius 22 px).
// The orientation of the upright means (radians): the 45 pairs of the five outer rings, summed one by one.
float Orientation(const float* means) {
  float ox = 0.0f, oy = 0.0f;
  const auto& unit = FreakPattern::UnitPattern();
  for (int ring = 0; ring < 5; ++ring) {
    auto add = [&](int a, int b) {
      const float dx = unit[a].x - unit[b].x, dy = unit[a].y - unit[b].y;
      const float norm = std::sqrt(dx * dx + dy * dy);
      const float diff = means[a] - means[b];
      ox += diff * (dx / norm);
      oy += diff * (dy / norm);
    };
    for (int k = 0; k < 3; ++k) add(6 * ring + k, 6 * ring + k + 3);
    for (int k = 0; k < 6; ++k) add(6 * ring + k, 6 * ring + (k + 2) % 6);
  }
  return std::atan2(oy, ox);
}

// The 512 comparisons one by one.
std::vector<uint8_t> Bits(const float* means) {
  std::vector<uint8_t> bits(Freak::kDescriptorBytes, 0);
  for (int k = 0; k < 512; ++k) {
    if (means[FreakPairs()[k].a] > means[FreakPairs()[k].b]) bits[k / 8] |= static_cast<uint8_t>(1u << (k % 8));
  }
  return bits;
}

struct ReferenceFreak {
  const cv::Mat integral;
  explicit ReferenceFreak(const cv::Mat& gray) : integral(FreakPattern::Integral(gray)) {}

  double At(float u, float v) const {
    const int iu = static_cast<int>(u), iv = static_cast<int>(v);
    const double fu = u - static_cast<float>(iu);
    const double fv = v - static_cast<float>(iv);
    const int32_t* p = integral.ptr<int32_t>(iv) + iu;
    const int32_t* q = integral.ptr<int32_t>(iv + 1) + iu;
    const double top = p[0] + fu * (p[1] - p[0]);
    const double bottom = q[0] + fu * (q[1] - q[0]);
    return top + fv * (bottom - top);
  }

  void Means(float x, float y, float cos_a, float sin_a, float* means) const {
    constexpr float kScalePx = 22.0f;  // pattern_scale x the scale factor 1 of a size-31 keypoint
    for (int i = 0; i < FreakPattern::kNumFields; ++i) {
      const FreakField& f = FreakPattern::UnitPattern()[i];
      const float px = f.x * kScalePx, py = f.y * kScalePx;
      const float half = std::max(f.sigma * kScalePx, 0.5f);
      const double area = 4.0 * half * half;
      const float cx = x + cos_a * px - sin_a * py, cy = y + sin_a * px + cos_a * py;
      const float u0 = cx + 0.5f - half, u1 = cx + 0.5f + half, v0 = cy + 0.5f - half, v1 = cy + 0.5f + half;
      means[i] = static_cast<float>((At(u1, v1) - At(u0, v1) - At(u1, v0) + At(u0, v0)) / area);
    }
  }

  // The descriptor and angle (degrees) of a keypoint whose pattern fits.
  std::vector<uint8_t> Describe(const cv::Point2f& pt, float* angle_degrees) const {
    float means[FreakPattern::kNumFields];
    Means(pt.x, pt.y, 1.0f, 0.0f, means);
    const float angle = Orientation(means);
    Means(pt.x, pt.y, std::cos(angle), std::sin(angle), means);
    *angle_degrees = angle * static_cast<float>(180.0 / 3.14159265358979323846);
    if (*angle_degrees < 0.0f) *angle_degrees += 360.0f;
    return Bits(means);
  }
};

// The integer path's orientation: the pair sum regrouped per field (m_i times the pairs' summed directions, + for
// a, - for b), accumulated in eight lanes over the fields 0-31 and the lanes summed as halves, quarters, pair.
float LaneOrientation(const float* means) {
  double wx[32] = {}, wy[32] = {};
  const auto& unit = FreakPattern::UnitPattern();
  for (int ring = 0; ring < 5; ++ring) {
    auto add = [&](int a, int b) {
      const float dx = unit[a].x - unit[b].x, dy = unit[a].y - unit[b].y;
      const float norm = std::sqrt(dx * dx + dy * dy);
      wx[a] += dx / norm;
      wy[a] += dy / norm;
      wx[b] -= dx / norm;
      wy[b] -= dy / norm;
    };
    for (int k = 0; k < 3; ++k) add(6 * ring + k, 6 * ring + k + 3);
    for (int k = 0; k < 6; ++k) add(6 * ring + k, 6 * ring + (k + 2) % 6);
  }
  float ax[8] = {}, ay[8] = {};
  for (int i = 0; i < 32; ++i) {
    ax[i % 8] += means[i] * static_cast<float>(wx[i]);
    ay[i % 8] += means[i] * static_cast<float>(wy[i]);
  }
  auto reduce = [](const float* a) { return ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7])); };
  return std::atan2(reduce(ay), reduce(ax));
}

// The integer-box arithmetic (FreakOptions::integer_boxes = true, the default) written out per keypoint: the
// pattern turned by the nearest of 256 orientations, each box edge rounded to the pixel grid around the keypoint's
// pixel, mean = integer sum x (1 / integer area), the orientation from LaneOrientation.
struct IntegerReferenceFreak {
  const cv::Mat integral;
  explicit IntegerReferenceFreak(const cv::Mat& gray) : integral(FreakPattern::Integral(gray)) {}

  void Means(int kx, int ky, int bin, float* means) const {
    constexpr float kScalePx = 22.0f;
    const double angle = 2.0 * 3.14159265358979323846 * bin / 256;
    const double c = bin == 0 ? 1.0 : std::cos(angle), s = bin == 0 ? 0.0 : std::sin(angle);
    for (int i = 0; i < FreakPattern::kNumFields; ++i) {
      const FreakField& f = FreakPattern::UnitPattern()[i];
      const float px = f.x * kScalePx, py = f.y * kScalePx;
      const float half = std::max(f.sigma * kScalePx, 0.5f);
      const double cx = c * px - s * py + 0.5, cy = s * px + c * py + 0.5;
      const int left = kx + static_cast<int>(std::floor(cx - half + 0.5));
      const int right = kx + static_cast<int>(std::floor(cx + half + 0.5));
      const int top = ky + static_cast<int>(std::floor(cy - half + 0.5));
      const int bottom = ky + static_cast<int>(std::floor(cy + half + 0.5));
      const int sum = integral.at<int32_t>(bottom, right) - integral.at<int32_t>(bottom, left) -
                      integral.at<int32_t>(top, right) + integral.at<int32_t>(top, left);
      means[i] = static_cast<float>(sum) * (1.0f / static_cast<float>((right - left) * (bottom - top)));
    }
  }

  std::vector<uint8_t> Describe(const cv::Point2f& pt, float* angle_degrees) const {
    const int kx = static_cast<int>(std::floor(pt.x + 0.5f)), ky = static_cast<int>(std::floor(pt.y + 0.5f));
    float means[FreakPattern::kNumFields];
    Means(kx, ky, 0, means);
    const float angle = LaneOrientation(means);
    const int bin = static_cast<int>(std::floor(angle * static_cast<float>(256 / (2 * 3.14159265358979323846)) + 0.5f));
    Means(kx, ky, (bin + 256) % 256, means);
    *angle_degrees = angle * static_cast<float>(180.0 / 3.14159265358979323846);
    if (*angle_degrees < 0.0f) *angle_degrees += 360.0f;
    return Bits(means);
  }
};

// The kernel choices FreakOptions allows; each falls back to the next when the CPU lacks it.
struct SimdPath {
  const char* name;
  bool allow_avx2;
  bool allow_avx512;
};
const SimdPath kPaths[] = {{"AVX-512", true, true}, {"AVX2", true, false}, {"portable", false, false}};

FreakOptions OptionsFor(const SimdPath& path, bool integer_boxes = true) {
  FreakOptions options;
  options.allow_avx2 = path.allow_avx2;
  options.allow_avx512 = path.allow_avx512;
  options.integer_boxes = integer_boxes;
  return options;
}

// Asked of the CPU directly, not of FreakPattern, so that a dispatch that never picks AVX-512 fails the tests
// below instead of skipping them.
bool CpuHasAvx512() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

#define CFORB_SKIP_WITHOUT_AVX512() \
  if (!CpuHasAvx512()) GTEST_SKIP() << "the CPU has no AVX-512 F: the AVX-512 kernels are never chosen"

// Every optimised path (AVX-512 and AVX2 when the CPU has them, the portable one always) against its reference,
// on a real frame.
template <typename Reference>
void ExpectBitIdenticalToReference(bool integer_boxes) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const cv::Mat image = Frame06(root, 3);
  std::vector<cv::KeyPoint> detected = DetectOrb(image, 1500);
  for (cv::KeyPoint& kp : detected) kp.size = Freak::kReferenceKeypointSize;
  const Reference reference(image);
  for (const SimdPath& path : kPaths) {
    const FreakOptions options = OptionsFor(path, integer_boxes);
    std::vector<cv::KeyPoint> keypoints = detected;
    cv::Mat descriptors;
    Freak::create(options)->compute(image, keypoints, descriptors);
    ASSERT_GT(keypoints.size(), 1000u);
    int differing = 0;
    for (size_t k = 0; k < keypoints.size(); ++k) {
      float angle = 0.0f;
      const std::vector<uint8_t> expected = reference.Describe(keypoints[k].pt, &angle);
      const bool same = angle == keypoints[k].angle &&
                        std::memcmp(expected.data(), descriptors.ptr<uint8_t>(static_cast<int>(k)), 64) == 0;
      differing += same ? 0 : 1;
    }
    EXPECT_EQ(differing, 0) << "of " << keypoints.size() << " (" << path.name << " allowed)";
  }
}

TEST(FreakRealData, DescriptorsBitIdenticalToTheReference) {
  ExpectBitIdenticalToReference<ReferenceFreak>(/*integer_boxes=*/false);
}

TEST(FreakRealData, IntegerBoxDescriptorsBitIdenticalToTheReference) {
  ExpectBitIdenticalToReference<IntegerReferenceFreak>(/*integer_boxes=*/true);
}

// The three paths at every pattern scale (keypoint sizes 16-124, sub-pixel positions) on a real frame.
TEST(FreakRealData, SimdAndPortablePathsAgreeAtEveryScale) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const cv::Mat image = Frame06(root, 7);
  std::vector<cv::KeyPoint> keypoints;
  for (int k = 0; k < 2000; ++k) {
    const float size = 16.0f + static_cast<float>(k % 109);
    keypoints.emplace_back(cv::Point2f(70.0f + 0.37f * static_cast<float>(k % 2900), 70.0f + 0.113f * k), size);
  }
  for (bool integer_boxes : {false, true}) {
    constexpr int kNumPaths = sizeof(kPaths) / sizeof(kPaths[0]);
    cv::Mat descriptors[kNumPaths];
    std::vector<cv::KeyPoint> kept[kNumPaths];
    for (int path = 0; path < kNumPaths; ++path) {
      kept[path] = keypoints;
      Freak::create(OptionsFor(kPaths[path], integer_boxes))->compute(image, kept[path], descriptors[path]);
    }
    ASSERT_GT(kept[0].size(), 1000u);
    for (int path = 1; path < kNumPaths; ++path) {
      ASSERT_EQ(kept[0].size(), kept[path].size());
      for (size_t k = 0; k < kept[0].size(); ++k) EXPECT_EQ(kept[0][k].angle, kept[path][k].angle) << k;
      EXPECT_EQ(cv::norm(descriptors[0], descriptors[path], cv::NORM_HAMMING), 0.0)
          << kPaths[path].name << " against " << kPaths[0].name << ", integer boxes " << integer_boxes;
    }
  }
}

TEST(Freak, PathSelectionFollowsOptionsAndCpu) {
  const bool avx512 = CpuHasAvx512();
  EXPECT_EQ(FreakPattern(OptionsFor(kPaths[0])).UsesAvx512(), avx512);
  if (avx512) EXPECT_TRUE(FreakPattern(OptionsFor(kPaths[0])).UsesAvx2());  // AVX-512 F implies AVX2 in practice
  EXPECT_FALSE(FreakPattern(OptionsFor(kPaths[1])).UsesAvx512());
  // allow_avx2 = false is the portable path whatever allow_avx512 says.
  FreakOptions portable = OptionsFor(kPaths[2]);
  portable.allow_avx512 = true;
  EXPECT_FALSE(FreakPattern(portable).UsesAvx512());
  EXPECT_FALSE(FreakPattern(portable).UsesAvx2());
}

// Freak::Compare by every path against Bits() (the comparisons one by one, C++'s `>`: false for equal values and
// NaN), on `count` sets of lane means drawn by `draw`. The lanes past the 43 fields are NaN, never read.
void ExpectComparisonsMatchBits(const std::function<float(cv::RNG&)>& draw, int count, bool avx512_only) {
  std::vector<cv::Ptr<Freak>> freaks;
  for (const SimdPath& path : kPaths) {
    if (!avx512_only || path.allow_avx512) freaks.push_back(Freak::create(OptionsFor(path)));
  }
  cv::RNG rng(12345);
  alignas(64) float means[FreakPattern::kLaneFields];
  std::fill(means, means + FreakPattern::kLaneFields, std::numeric_limits<float>::quiet_NaN());
  for (int trial = 0; trial < count; ++trial) {
    for (int i = 0; i < FreakPattern::kNumFields; ++i) means[i] = draw(rng);
    const std::vector<uint8_t> expected = Bits(means);
    for (size_t p = 0; p < freaks.size(); ++p) {
      uint8_t row[Freak::kDescriptorBytes];
      freaks[p]->Compare(means, row);
      ASSERT_EQ(std::memcmp(row, expected.data(), sizeof(row)), 0) << kPaths[p].name << ", trial " << trial;
    }
  }
}

// The comparison kernels alone, on means the images rarely give: many ties, signed zeros, infinities, NaN, tiny
// and huge values. Equal means give bit 0 on every path, and so does NaN on either side.
void ExpectComparisonEdgeCases(bool avx512_only) {
  ExpectComparisonsMatchBits([](cv::RNG&) { return 7.0f; }, 1, avx512_only);
  ExpectComparisonsMatchBits([](cv::RNG& rng) { return static_cast<float>(rng.uniform(0, 3)); }, 200, avx512_only);
  const float specials[] = {0.0f, -0.0f, 1.0f, -1.0f, std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max(), 255.0f};
  ExpectComparisonsMatchBits([&](cv::RNG& rng) { return specials[rng.uniform(0, 10)]; }, 500, avx512_only);
  ExpectComparisonsMatchBits([](cv::RNG& rng) { return rng.uniform(0.0f, 255.0f); }, 500, avx512_only);
  // One field at a time above all others: each pair's bit in isolation, which pins the bit order.
  for (int field = 0; field < FreakPattern::kNumFields; ++field) {
    ExpectComparisonsMatchBits([field, i = 0](cv::RNG&) mutable { return i++ == field ? 2.0f : 1.0f; }, 1,
                               avx512_only);
  }
}

TEST(Freak, ComparisonKernelsOnEdgeCases) { ExpectComparisonEdgeCases(/*avx512_only=*/false); }

TEST(Freak, Avx512ComparisonsOnEdgeCases) {
  CFORB_SKIP_WITHOUT_AVX512();
  ExpectComparisonEdgeCases(/*avx512_only=*/true);
}

// The AVX-512 path on the keypoints the pipeline describes: ORB's own sizes and levels on a KITTI frame, both box
// forms. Whole descriptors against the AVX2 and portable paths, and the comparison kernel alone on each keypoint's
// real means against the comparisons one by one.
TEST(FreakRealData, Avx512BitIdenticalOnKittiKeypoints) {
  CFORB_SKIP_WITHOUT_AVX512();
  CFORB_DATA_ROOT_OR_SKIP(root);
  const cv::Mat image = Frame06(root, 11);
  const std::vector<cv::KeyPoint> detected = DetectOrb(image, 2000);
  for (bool integer_boxes : {true, false}) {
    SCOPED_TRACE(integer_boxes ? "integer boxes" : "sub-pixel boxes");
    const cv::Ptr<Freak> avx512 = Freak::create(OptionsFor(kPaths[0], integer_boxes));
    std::vector<cv::KeyPoint> kept = detected;
    cv::Mat descriptors;
    avx512->compute(image, kept, descriptors);
    ASSERT_GT(kept.size(), 1500u);
    for (const SimdPath& other : {kPaths[1], kPaths[2]}) {
      std::vector<cv::KeyPoint> kept_other = detected;
      cv::Mat descriptors_other;
      Freak::create(OptionsFor(other, integer_boxes))->compute(image, kept_other, descriptors_other);
      ASSERT_EQ(kept_other.size(), kept.size()) << other.name;
      EXPECT_EQ(cv::norm(descriptors, descriptors_other, cv::NORM_HAMMING), 0.0) << other.name;
    }
    const FreakPattern pattern(OptionsFor(kPaths[0], integer_boxes));
    const cv::Mat integral = FreakPattern::Integral(image);
    int differing = 0, described = 0;
    for (cv::KeyPoint keypoint : detected) {
      alignas(64) float means[FreakPattern::kLaneFields] = {};
      if (!pattern.LaneMeans(integral, &keypoint, means)) continue;
      uint8_t row[Freak::kDescriptorBytes];
      avx512->Compare(means, row);
      differing += std::memcmp(row, Bits(means).data(), sizeof(row)) != 0;
      ++described;
    }
    EXPECT_EQ(described, static_cast<int>(kept.size()));
    EXPECT_EQ(differing, 0) << "of " << described;
  }
}

}  // namespace
}  // namespace cforb
