#pragma once
// FREAK, the Fast Retina Keypoint descriptor (Alahi, Ortiz, Vandergheynst, CVPR 2012), written for CFORB because
// Debian's OpenCV ships without xfeatures2d. 43 overlapping receptive fields on concentric rings are smoothed
// with box means from an integral image, the pattern is rotated to the orientation given by 45 symmetric long
// pairs, and 512 trained field comparisons form a 64-byte descriptor ordered coarse to fine, so the first
// 16 bytes suit the paper's matching cascade (CascadeHammingDistance in cforb/features/hamming.h).
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

namespace cforb {

struct FreakOptions {
  // Rotate the pattern to the orientation of the 45 long pairs; when false it stays upright (angle 0).
  bool orientation_normalized = true;
  // Scale the pattern with KeyPoint::size; when false every keypoint uses the reference size below.
  bool scale_normalized = true;
  // Outer radius in pixels (outermost ring + its sigma) of the pattern for a keypoint of size
  // Freak::kReferenceKeypointSize (31, the cv::ORB patch), so default ORB keypoints always fit (ORB's own border
  // is 31 px at each level).
  float pattern_scale = 22.0f;
  // Octaves covered by the precomputed pattern scales, starting at half the reference size.
  int n_octaves = 4;
  // Use the AVX2 kernels (box means four sub-pixel or eight integer boxes at a time, gathered comparisons) when the
  // CPU has AVX2. They give bit-identical descriptors; false forces the portable path (the tests compare the two).
  bool allow_avx2 = true;
  // With the AVX2 kernels allowed, compare by the AVX-512 kernel (register permutes instead of gathers) when the
  // CPU has AVX-512 F. Bit-identical as well; false forces the AVX2 path.
  bool allow_avx512 = true;
  // Boxes with integer corners from tables precomputed per pattern scale and per one of
  // FreakPattern::kOrientationBins pattern orientations, on the keypoint rounded to the pixel grid, as in the
  // authors' reference code (and OpenCV's xfeatures2d FREAK): a field's box sum is four integral loads and its
  // mean an integer sum times a precomputed reciprocal area. False: the sub-pixel form -- the exact rotated
  // positions, bilinear integral samples at fractional box edges: 10x the box-mean instructions, 2.9x the whole
  // description's (docs/results.md, "Speed, third round"). One-level ORB/FAST keypoints lie on the pixel grid.
  bool integer_boxes = true;

  void Check() const;
};

// One receptive field of the pattern, in pixels relative to the keypoint (x right, y down).
struct FreakField {
  float x = 0.0f;
  float y = 0.0f;
  float sigma = 0.0f;
};

// The retina pattern and its smoothing, shared by Freak and the pair-training tool (tools/cforb_train_freak.cc).
class FreakPattern {
 public:
  static constexpr int kNumFields = 43;
  static constexpr int kNumOrientationPairs = 45;
  static constexpr int kScalesPerOctave = 16;
  // The five outer rings (fields 0-29), the only ones the orientation pairs use.
  static constexpr int kOrientationFields = 30;
  // kNumFields rounded up to whole groups of eight lanes (the integer AVX2 kernel's width; the sub-pixel one takes
  // four at a time), and exactly the three 16-float registers the AVX-512 comparison holds the means in.
  static constexpr int kLaneFields = 48;
  // Pattern orientations of the integer-box tables (FreakOptions::integer_boxes): 256 as in the reference code,
  // 1.4 degrees apart: rounding the angle to a bin moves the outer ring's centres (14.7 px out at the reference
  // size) by at most 0.18 px, less than the rounding of the box corners to the pixel grid.
  static constexpr int kOrientationBins = 256;

  explicit FreakPattern(const FreakOptions& options);

  // The unit pattern: the outermost field reaches radius 1 (ring radius + sigma), fields ordered outer ring first,
  // 6 per ring, the centre last.
  static const std::array<FreakField, kNumFields>& UnitPattern();

  // Integral image (CV_32S, (rows+1) x (cols+1)) of an 8-bit grey image, as FieldMeans expects.
  static cv::Mat Integral(const cv::Mat& gray);

  // Mean intensity of the 43 fields at `keypoint`, rotated to its FREAK orientation (written to keypoint->angle in
  // degrees when orientation is normalised). Returns false, leaving everything untouched, when the pattern does
  // not fit inside the image.
  bool FieldMeans(const cv::Mat& integral, cv::KeyPoint* keypoint, float* means) const;
  // The same into kLaneFields floats (the first kNumFields are the means, the rest padding), without the copy.
  bool LaneMeans(const cv::Mat& integral, cv::KeyPoint* keypoint, float* means) const;
  // The same with the keypoint's ScaleIndex given (it depends on KeyPoint::size only, so callers can reuse it).
  bool LaneMeans(const cv::Mat& integral, int scale, cv::KeyPoint* keypoint, float* means) const;
  // Index of the precomputed pattern scale nearest to the keypoint's size.
  int ScaleIndex(const cv::KeyPoint& keypoint) const;
  bool UsesAvx2() const { return use_avx2_; }
  bool UsesAvx512() const { return use_avx512_; }

  // Pattern radius in pixels (the fit margin) for this keypoint.
  float RadiusFor(const cv::KeyPoint& keypoint) const;

  // One field at one pattern scale, in pixels: offset, box half-size and box area (4 half^2), precomputed per
  // scale so that a keypoint's two passes over the 43 fields only rotate and sample.
  struct ScaledField {
    float px, py, half;
    double area;
  };
  // The fields of one scale as structure-of-arrays lanes, padded to kLaneFields, for the AVX2 kernel.
  struct FieldLanes {
    float px[kLaneFields], py[kLaneFields], half[kLaneFields];
    double area[kLaneFields];
  };
  // The integer boxes of one scale and orientation bin, relative to the keypoint's pixel in integral-image
  // coordinates: the box covers columns [left, right) and rows [top, bottom); padded like FieldLanes.
  struct BoxLanes {
    int32_t left[kLaneFields], right[kLaneFields], top[kLaneFields], bottom[kLaneFields];
    float inv_area[kLaneFields];
  };

 private:
  bool SubPixelMeans(const cv::Mat& integral, cv::KeyPoint* keypoint, int scale, float* means) const;
  bool IntegerMeans(const cv::Mat& integral, cv::KeyPoint* keypoint, int scale, float* means) const;
  // The kOrientationBins box tables of one scale, built on first use (thread-safe: the left and right images may
  // be described at the same time by one Freak).
  const BoxLanes* BoxTables(int scale) const;
  void BuildBoxTables(int scale) const;

  FreakOptions options_;
  int num_scales_ = 0;
  std::vector<float> scales_;  // pattern scale factor per index, relative to the reference keypoint size
  std::vector<ScaledField> scaled_fields_;  // kNumFields per scale index
  std::vector<FieldLanes> field_lanes_;     // one per scale index
  struct BoxTableCache;
  std::shared_ptr<BoxTableCache> box_tables_;  // shared by copies of the pattern; built lazily per scale
  bool use_avx2_ = false;
  bool use_avx512_ = false;  // implies use_avx2_
};

class Freak : public cv::Feature2D {
 public:
  static constexpr int kDescriptorBytes = 64;
  static constexpr float kReferenceKeypointSize = 31.0f;

  static cv::Ptr<Freak> create(const FreakOptions& options = {});

  explicit Freak(const FreakOptions& options);

  int descriptorSize() const override { return kDescriptorBytes; }
  int descriptorType() const override { return CV_8U; }
  int defaultNorm() const override { return cv::NORM_HAMMING; }
  cv::String getDefaultName() const override { return "CFORB.Freak"; }
  bool empty() const override { return false; }

  // Descriptor only: useProvidedKeypoints must be true (as through cv::Feature2D::compute). Keypoints whose
  // pattern leaves the image are removed; descriptor rows follow the kept keypoints. The mask is ignored, as in
  // OpenCV's descriptor-only extractors.
  void detectAndCompute(cv::InputArray image, cv::InputArray mask, std::vector<cv::KeyPoint>& keypoints,
                        cv::OutputArray descriptors, bool useProvidedKeypoints = false) override;

  const FreakOptions& options() const { return options_; }
  // The 512 comparisons of FreakPairs() on FreakPattern::kLaneFields means (as LaneMeans writes them) into a
  // kDescriptorBytes row, by the kernel this Freak's options and CPU select: bit k % 8 of byte k / 8 is set when
  // means[a] > means[b] of pair k (false for equal means and for NaN).
  void Compare(const float* lane_means, uint8_t* row) const;

 private:
  FreakOptions options_;
  FreakPattern pattern_;
};

// The 512 trained comparisons (field indices into FreakPattern::UnitPattern()), coarse first.
struct FreakPair {
  int a;
  int b;
};
const std::array<FreakPair, 512>& FreakPairs();

}  // namespace cforb
