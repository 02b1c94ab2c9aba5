#include "tests/solvers/synthetic_stereo.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include "solvers/stereo_geometry.h"

namespace cforb::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool InImage(const Eigen::Vector2d& uv) {
  return uv.x() >= 0.0 && uv.x() < kImageWidth && uv.y() >= 0.0 && uv.y() < kImageHeight;
}

void Project(const StereoRig& rig, const Eigen::Vector3d& point_in_cam, Eigen::Vector2d* left, Eigen::Vector2d* right) {
  ProjectStereo(rig, point_in_cam.data(), left->data(), right->data());
}

Eigen::Isometry3d Pose(const Eigen::Vector3d& euler_rad, const Eigen::Vector3d& translation) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(euler_rad.y(), Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(euler_rad.x(), Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(euler_rad.z(), Eigen::Vector3d::UnitZ()))
                      .toRotationMatrix();
  pose.translation() = translation;
  return pose;
}

}  // namespace

StereoRig KittiRig() {
  StereoRig rig;
  rig.f = 718.856;
  rig.cu = 607.1928;
  rig.cv = 185.2157;
  rig.baseline = 0.537;
  return rig;
}

Eigen::Isometry3d KittiLikeCurFromPrev() {
  // The current camera seen from the previous one: yaw 1 deg, pitch 0.5 deg, roll 0.3 deg, 1 m forward.
  const Eigen::Isometry3d prev_from_cur =
      Pose(Eigen::Vector3d(0.5, 1.0, 0.3) * kPi / 180.0, Eigen::Vector3d(0.03, -0.02, 1.0));
  return prev_from_cur.inverse();
}

SyntheticProblem MakeSyntheticProblem(const SyntheticOptions& options, const Eigen::Isometry3d& cur_from_prev) {
  SyntheticProblem problem;
  problem.rig = KittiRig();
  problem.cur_from_prev = cur_from_prev;
  const StereoRig& rig = problem.rig;
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> u_dist(0.0, kImageWidth), v_dist(0.0, kImageHeight);
  std::uniform_real_distribution<double> depth_dist(options.min_depth_m, options.max_depth_m);
  std::uniform_real_distribution<double> disparity_dist(1.0, 80.0);
  std::normal_distribution<double> noise(0.0, options.noise_px);
  auto noisy = [&](const Eigen::Vector2d& uv) { return Eigen::Vector2d(uv.x() + noise(rng), uv.y() + noise(rng)); };

  const int num_outliers = static_cast<int>(std::lround(options.outlier_ratio * options.num_points));
  std::vector<int> order(options.num_points);
  for (int i = 0; i < options.num_points; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  problem.is_inlier.assign(options.num_points, true);
  for (int k = 0; k < num_outliers; ++k) problem.is_inlier[order[k]] = false;

  while (static_cast<int>(problem.correspondences.size()) < options.num_points) {
    const double depth = depth_dist(rng);
    const Eigen::Vector3d point_in_prev((u_dist(rng) - rig.cu) * depth / rig.f, (v_dist(rng) - rig.cv) * depth / rig.f,
                                        depth);
    const Eigen::Vector3d point_in_cur = cur_from_prev * point_in_prev;
    Eigen::Vector2d left_prev, right_prev, left_cur, right_cur;
    Project(rig, point_in_prev, &left_prev, &right_prev);
    Project(rig, point_in_cur, &left_cur, &right_cur);
    if (point_in_cur.z() <= 1.0 || !InImage(left_cur) || !InImage(right_cur) || !InImage(right_prev)) continue;
    StereoCorrespondence c;
    c.left_in_prev = noisy(left_prev);
    c.right_in_prev = noisy(right_prev);
    if (!TriangulateStereo(rig, c.left_in_prev, c.right_in_prev, &c.point_in_prev)) continue;
    c.track_id = static_cast<int64_t>(problem.correspondences.size());
    if (problem.is_inlier[c.track_id]) {
      c.left_in_cur = noisy(left_cur);
      c.right_in_cur = noisy(right_cur);
    } else {
      // A mismatch: anywhere in the image with any disparity, but clearly not at the true projection.
      do {
        c.left_in_cur = Eigen::Vector2d(u_dist(rng), v_dist(rng));
        c.right_in_cur = c.left_in_cur - Eigen::Vector2d(disparity_dist(rng), noise(rng));
      } while ((c.left_in_cur - left_cur).squaredNorm() + (c.right_in_cur - right_cur).squaredNorm() < 100.0);
    }
    problem.correspondences.push_back(c);
  }
  return problem;
}

double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180.0 / kPi;
}

SyntheticSequence MakeSyntheticSequence(int num_frames, int num_world_points, double noise_px, uint64_t seed) {
  SyntheticSequence sequence;
  sequence.rig = KittiRig();
  std::mt19937_64 rng(seed);
  for (int k = 0; k < num_frames; ++k) {
    const Eigen::Vector3d euler(0.01 * std::sin(0.5 * k), 0.05 * std::sin(0.3 * k), 0.005 * std::cos(0.7 * k));
    sequence.world_from_cam.push_back(Pose(euler, Eigen::Vector3d(2.0 * std::sin(0.15 * k), 0.0, 1.0 * k)));
  }
  // Points in a box around the drive: 30 m wide, from 3 m above the cameras to the road 1.7 m below.
  std::uniform_real_distribution<double> x_dist(-15.0, 15.0), y_dist(-3.0, 1.7);
  std::uniform_real_distribution<double> z_dist(5.0, num_frames + 50.0);
  std::vector<Eigen::Vector3d> points_in_world;
  for (int i = 0; i < num_world_points; ++i) points_in_world.emplace_back(x_dist(rng), y_dist(rng), z_dist(rng));
  std::normal_distribution<double> noise(0.0, noise_px);
  sequence.observations.resize(num_frames);
  for (int k = 0; k < num_frames; ++k) {
    const Eigen::Isometry3d cam_from_world = sequence.world_from_cam[k].inverse();
    for (int i = 0; i < num_world_points; ++i) {
      const Eigen::Vector3d point_in_cam = cam_from_world * points_in_world[i];
      if (point_in_cam.z() < 5.0 || point_in_cam.z() > 50.0) continue;
      WindowObservation o;
      o.track_id = i;
      Project(sequence.rig, point_in_cam, &o.left, &o.right);
      if (!InImage(o.left) || !InImage(o.right)) continue;
      o.left += Eigen::Vector2d(noise(rng), noise(rng));
      o.right += Eigen::Vector2d(noise(rng), noise(rng));
      sequence.observations[k].push_back(o);
    }
  }
  return sequence;
}

Correspondences CorrespondencesBetween(const SyntheticSequence& sequence, int a, int b) {
  std::unordered_map<int64_t, const WindowObservation*> in_a;
  for (const WindowObservation& o : sequence.observations[a]) in_a[o.track_id] = &o;
  Correspondences correspondences;
  for (const WindowObservation& o : sequence.observations[b]) {
    const auto it = in_a.find(o.track_id);
    if (it == in_a.end()) continue;
    StereoCorrespondence c;
    c.left_in_prev = it->second->left;
    c.right_in_prev = it->second->right;
    if (!TriangulateStereo(sequence.rig, c.left_in_prev, c.right_in_prev, &c.point_in_prev)) continue;
    c.left_in_cur = o.left;
    c.right_in_cur = o.right;
    c.track_id = o.track_id;
    correspondences.push_back(c);
  }
  return correspondences;
}

}  // namespace cforb::testing
