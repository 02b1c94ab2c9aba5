#pragma once
// Trajectory files. Poses are world_from_cam of the left camera (KITTI convention: the 3x4 [R|t] maps a point
// in camera i into the first camera's frame). All readers throw InputError("file:line: problem").
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace cforb {

using Trajectory = std::vector<Eigen::Isometry3d>;  // world_from_cam, one per frame

// KITTI rows: 12 numbers, row-major 3x4. Rejects non-numeric, wrong count, NaN/Inf and non-rotation blocks.
Trajectory ReadKittiTrajectory(const std::string& path);
void WriteKittiTrajectory(const std::string& path, const Trajectory& world_from_cam);
// One KITTI row (no newline), full double precision; the pipeline appends rows as frames finish.
std::string FormatKittiRow(const Eigen::Isometry3d& world_from_cam);

// TUM rows: "t tx ty tz qx qy qz qw".
Trajectory ReadTumTrajectory(const std::string& path, std::vector<double>* timestamps = nullptr);
void WriteTumTrajectory(const std::string& path, const Trajectory& world_from_cam,
                        const std::vector<double>& timestamps);
std::string FormatTumRow(double timestamp, const Eigen::Isometry3d& world_from_cam);

// KITTI times.txt: one timestamp in seconds per line, non-decreasing.
std::vector<double> ReadTimestamps(const std::string& path);
void WriteTimestamps(const std::string& path, const std::vector<double>& timestamps);

}  // namespace cforb
