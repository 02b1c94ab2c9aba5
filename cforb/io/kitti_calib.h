#pragma once
// KITTI odometry calib.txt: labelled lines "P0: 12 numbers" ... "P3: ...", optionally "Tr: ...".
#include <map>
#include <string>

#include <Eigen/Core>

#include "cforb/io/stereo_sequence.h"
#include "solvers/stereo_rig.h"

namespace cforb {

using ProjectionMatrix = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;

// All labelled 3x4 matrices of the file. Throws InputError("file:line: problem") for a malformed line.
std::map<std::string, ProjectionMatrix> ReadKittiCalib(const std::string& path);

// The rectified rig of the chosen camera pair: f, cu, cv from the left matrix; baseline
// gray = -P1[0][3]/P1[0][0], colour = (P2[0][3] - P3[0][3])/P2[0][0]. Throws InputError naming `path` when a
// matrix is missing or f / baseline are not positive.
StereoRig RigFromKittiCalib(const std::map<std::string, ProjectionMatrix>& calib, KittiCamera camera,
                            const std::string& path);

// Writes P0..P3 (P2/P3 equal to P0/P1) for a rectified rig, as the synthetic world does.
void WriteKittiCalib(const std::string& path, const StereoRig& rig);

}  // namespace cforb
