#pragma once
// Direct measurement of a frontend's depth bias against ground truth (issue 9): every circular match's previous
// stereo point is moved by the TRUE motion and projected into the current pair; the signed residuals
// (predicted - measured) of u, v and disparity are binned by previous disparity and by image column.
//
// Why these residuals tell depth: for a forward motion t_z, a point at depth Z moves outwards by
// (u - c_u) * t_z / (Z - t_z) pixels. A point triangulated too far away is predicted to move outwards too little,
// so its u residual has the sign opposite to (u - c_u): the "outward" residual r_u * sign(u - c_u) is negative.
// A pose solver can only explain such points by moving further, which is the translation overestimate.
//
// The depth scale the data implies: each point's triangulated position is scaled, point_in_prev -> s *
// point_in_prev (bearing-preserving), and s is fitted by least squares (Gauss-Newton) to the current observations. s < 1: the points are nearer than triangulated. The inverse-depth
// offset model d_true = d_measured + delta (of the previous and the current disparity) is fitted the same way, so a constant disparity offset (a calibration
// or matching convention) can be told from a depth-proportional one (focal length or baseline).
//
// Which matches pull the rotation: with the fitted disparity offset applied, each motion's Huber-weighted
// Gauss-Newton step away from the true motion, delta = -H^-1 sum_i J_i^T W_i r_i (H = sum_i J_i^T W_i J_i, the
// stereo residual of solvers/stereo_geometry.h), is a sum over the matches. Its rotation part, summed per image
// cell, is where a rotation bias of a frame-to-frame solver comes from (KITTI 06's roll, docs/bias.md).
#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "solvers/correspondence.h"
#include "solvers/stereo_rig.h"

namespace cforb {

struct MotionBiasOptions {
  // Bin edges of the previous disparity, px. KITTI f*b = 380 px*m: 5 px is 76 m, 20 px 19 m, 60 px 6 m.
  std::vector<double> disparity_edges = {1, 5, 10, 20, 40, 60, 150};
  int column_bins = 4;  // equal-width columns of the image
  // Residuals (any of u, v, disparity) larger than this are mismatches or moving objects, not bias: they are
  // counted apart and left out of every statistic. 3 px is ~6 sigma of KITTI's matches (docs/frontend.md).
  double outlier_px = 3.0;
  int row_bins = 3;          // rows of the rotation-influence grid (its columns are column_bins)
  double huber_px = 1.0;     // the Huber delta of the influence's weights: CeresRansacOptions' default
  int first_frame = 0;       // MeasureFrontendBias: frames before this one are tracked but not measured

  void Check() const;  // throws std::invalid_argument
};

struct ResidualStats {
  int count = 0;
  double mean_u = 0.0, median_u = 0.0;    // left-image u, predicted - measured
  double mean_v = 0.0, median_v = 0.0;
  double mean_disparity = 0.0, median_disparity = 0.0;
  double mean_outward = 0.0;  // r_u * sign(u - c_u): < 0 means the points move outwards more than predicted
  double depth_scale = 1.0;   // least-squares s of point -> s * point, see the header comment
  double disparity_offset = 0.0;  // least-squares delta of d -> d + delta, px
};

// The step from the true motion, delta = -H^-1 sum J_i^T W_i r_i, that a solver linearised there would take: the
// error the matches alone pull the estimate into. Its rotation is split over the image, mdeg per frame pair:
// cells[row * columns + column] is the (x, y, z) = (pitch, yaw, roll) part of delta that the matches seen in that
// cell of the current left image contribute.
struct MotionInfluence {
  int rows = 0;
  int columns = 0;
  double disparity_offset = 0.0;  // px, applied before linearising (MotionBiasReport::all.disparity_offset)
  std::vector<Eigen::Vector3d> cells;
  std::vector<double> matches_per_frame;  // per cell
  Eigen::Vector3d total = Eigen::Vector3d::Zero();  // the whole step's rotation, mdeg per frame pair
  // The whole step's change of the camera's translation prev_from_cur (x right, y down, z forward), mm per frame
  // pair: what scripts/frame_errors.py would report as the translation error of a solver that takes the step.
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();

  std::string Markdown() const;  // one table per axis
};

struct MotionBiasReport {
  int frames = 0;
  int matches = 0;
  int outliers = 0;
  ResidualStats all;
  std::vector<double> disparity_edges;
  std::vector<ResidualStats> by_disparity;  // [i] covers [edges[i], edges[i + 1])
  std::vector<ResidualStats> by_column;     // left to right
  std::vector<std::vector<ResidualStats>> by_disparity_and_side;  // [bin][0 = left of c_u, 1 = right of c_u]
  MotionInfluence influence;

  std::string Markdown() const;
};

// Accumulates residuals frame by frame; Report() can be called at any time.
class MotionBiasAccumulator {
 public:
  // image_height 0: the influence grid has a single row.
  MotionBiasAccumulator(const MotionBiasOptions& options, const StereoRig& rig, int image_width, int image_height = 0);

  // `true_cur_from_prev` is the ground-truth motion of the left camera between the frames of `correspondences`.
  void Add(const Correspondences& correspondences, const Eigen::Isometry3d& true_cur_from_prev);
  MotionBiasReport Report() const;

 private:
  struct Sample {
    StereoCorrespondence correspondence;
    int motion = 0;  // index into true_cur_from_prev_
    double prev_disparity = 0.0;
    Eigen::Vector3d measured = Eigen::Vector3d::Zero();  // current u, v, disparity
    Eigen::Vector3d residual = Eigen::Vector3d::Zero();  // predicted - measured at scale 1, offset 0
  };
  // Current (u, v, disparity) of a sample's point with its depth scaled by `scale` and its previous disparity
  // moved by `offset` px.
  Eigen::Vector3d Predict(const Sample& sample, double scale, double offset) const;
  // Least-squares value of the one parameter of `predict(sample, parameter)` from `start`.
  template <typename PredictFn>
  double FitParameter(const std::vector<const Sample*>& samples, double start, double step, PredictFn predict) const;
  ResidualStats Summarize(const std::vector<const Sample*>& samples) const;
  // The cells of the influence grid over the current left image.
  struct InfluenceGrid {
    int rows, columns, width, height;
    size_t NumCells() const { return static_cast<size_t>(rows) * columns; }
    int Cell(const Eigen::Vector2d& pixel) const {
      const int column = std::clamp(static_cast<int>(pixel.x() * columns / width), 0, columns - 1);
      const int row = height > 0 ? std::clamp(static_cast<int>(pixel.y() * rows / height), 0, rows - 1) : 0;
      return row * columns + column;
    }
  };
  // One match's part of the step: its cell, Jacobian and Huber-weighted residual.
  struct InfluenceTerm {
    int cell = 0;
    Eigen::Matrix<double, 4, 6> jacobian;
    Eigen::Matrix<double, 4, 1> weighted_residual;
  };
  // The terms of samples_[first, end) (one motion) and their Gauss-Newton Hessian.
  std::vector<InfluenceTerm> InfluenceTerms(size_t first, size_t end, double disparity_offset,
                                            const InfluenceGrid& grid, Eigen::Matrix<double, 6, 6>* hessian) const;
  MotionInfluence InfluenceOfMatches(double disparity_offset) const;

  MotionBiasOptions options_;
  StereoRig rig_;
  int image_width_ = 0;
  int image_height_ = 0;
  int frames_ = 0;
  int outliers_ = 0;
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> true_cur_from_prev_;
  std::vector<Sample> samples_;
};

}  // namespace cforb
