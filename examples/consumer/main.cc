// Using CFORB as a library through the installed package: track a stereo sequence, print the drift at its end.
// Without arguments it renders 30 frames of the synthetic street; with ROOT SEQ it reads KITTI ROOT/sequences/SEQ.
#include <cstdio>
#include <memory>

#include "cforb/io/stereo_sequence.h"
#include "cforb/odometry/stereo_odometry.h"
#include "cforb/synth/synthetic_sequence.h"

int main(int argc, char** argv) {
  cforb::SynthOptions street;
  street.frames = 30;
  const std::unique_ptr<cforb::StereoSequence> sequence =
      argc == 3 ? cforb::OpenKittiSequence(argv[1], argv[2]) : cforb::MakeSyntheticSequence(street);
  cforb::StereoOdometry odometry(cforb::StereoOdometryOptions{}, sequence->Calibration().rig);
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  for (int i = 0; i < sequence->NumFrames(); ++i) {
    const cforb::StereoFrame frame = sequence->LoadFrame(i);
    world_from_cam = odometry.Track(frame.left, frame.right, frame.timestamp).world_from_cam;
  }
  const Eigen::Vector3d end_gt = sequence->GroundTruth()->back().translation();
  std::printf("%d frames, end position error %.3f m\n", sequence->NumFrames(),
              (world_from_cam.translation() - end_gt).norm());
  return 0;
}
