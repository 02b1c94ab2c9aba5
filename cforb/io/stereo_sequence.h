#pragma once
// Datasets as lazily loaded stereo sequences: the estimator only ever sees images, a rig and timestamps.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "cforb/io/trajectory_io.h"
#include "solvers/stereo_rig.h"

namespace cforb {

struct StereoCalibration {
  StereoRig rig;
  int width = 0;   // image size every frame must have
  int height = 0;
};

struct StereoFrame {
  int index = 0;
  double timestamp = 0.0;
  cv::Mat left;   // CV_8UC1, rectified (colour sources are converted to grayscale)
  cv::Mat right;
};

class StereoSequence {
 public:
  virtual ~StereoSequence() = default;
  virtual std::string Name() const = 0;  // e.g. "06"
  virtual int NumFrames() const = 0;
  virtual const StereoCalibration& Calibration() const = 0;
  virtual const std::vector<double>& Timestamps() const = 0;  // one per frame
  // Loads frame i from disk (never cached). Throws InputError naming the file when it is unreadable, of the
  // wrong size, or left and right disagree.
  virtual StereoFrame LoadFrame(int i) const = 0;
  // Left-camera world_from_cam poses, one per frame, when the dataset has them.
  virtual std::optional<Trajectory> GroundTruth() const = 0;

 protected:
  // For LoadFrame(): throws std::out_of_range naming the sequence unless 0 <= i < NumFrames().
  void CheckFrameIndex(int i) const;
};

enum class KittiCamera { kGray, kColor };  // image_0/1 with P0/P1, or image_2/3 with P2/P3

// KITTI odometry: ROOT/sequences/NN/{image_0,image_1 | image_2,image_3}, calib.txt, times.txt and, when present,
// ROOT/poses/NN.txt. Checks the folder at open time (frame counts, names, first-frame sizes, calib, times, pose
// count). KITTI poses are of cam0; for kColor GroundTruth() returns them converted to the colour left camera cam2
// (conjugated by its offset K^-1 * P2(:,3), about 6 cm), with cam2 of frame 0 as the world.
std::unique_ptr<StereoSequence> OpenKittiSequence(const std::string& root, const std::string& sequence,
                                                  KittiCamera camera = KittiCamera::kGray);

struct TsukubaOptions {
  // Frames per second, for the timestamps i / fps. 0: ROOT/frame_rate.txt when present (sequences CFORB's synthetic
  // world writes), else the real dataset's 30 (TsukubaFrameRate in cforb/io/tsukuba.h).
  double fps = 0.0;
};

// New Tsukuba Stereo Dataset: ROOT/illumination/<illum>/{left,right}/tsukuba_<illum>_{L,R}_%05d.png (from 00001) and
// ROOT/groundtruth/camera_track.txt, converted to left-camera poses in the KITTI convention.
std::unique_ptr<StereoSequence> OpenTsukubaSequence(const std::string& root, const std::string& illumination,
                                                    const TsukubaOptions& options = {});

}  // namespace cforb
