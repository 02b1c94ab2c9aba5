#include "cforb/eval/motion_bias.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "solvers/disparity_offset.h"
#include "solvers/stereo_geometry.h"

namespace cforb {
namespace {

// (u_left, v_left, u_left - u_right) of a point in the current left camera.
Eigen::Vector3d ProjectUvd(const StereoRig& rig, const Eigen::Vector3d& point_in_cur) {
  double left[2], right[2];
  ProjectStereo(rig, point_in_cur.data(), left, right);
  return {left[0], left[1], left[0] - right[0]};
}

// The previous point triangulated with the disparity moved by `delta` (the right observation moved left by it).
Eigen::Vector3d PointWithDisparityOffset(const StereoRig& rig, const StereoCorrespondence& c, double delta) {
  Eigen::Vector3d point = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  TriangulateStereo(rig, c.left_in_prev, c.right_in_prev - Eigen::Vector2d(delta, 0.0), &point);
  return point;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

std::string Cell(double value, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << value;
  return s.str();
}

}  // namespace

void MotionBiasOptions::Check() const {
  if (disparity_edges.size() < 2 || !std::is_sorted(disparity_edges.begin(), disparity_edges.end()) ||
      !(disparity_edges.front() > 0.0)) {
    throw std::invalid_argument("MotionBiasOptions.disparity_edges must be >= 2 increasing values > 0");
  }
  if (column_bins < 1) throw std::invalid_argument("MotionBiasOptions.column_bins must be >= 1");
  if (!(outlier_px > 0.0)) throw std::invalid_argument("MotionBiasOptions.outlier_px must be > 0");
  if (row_bins < 1) throw std::invalid_argument("MotionBiasOptions.row_bins must be >= 1");
  if (!(huber_px > 0.0)) throw std::invalid_argument("MotionBiasOptions.huber_px must be > 0");
  if (first_frame < 0) throw std::invalid_argument("MotionBiasOptions.first_frame must be >= 0");
}

MotionBiasAccumulator::MotionBiasAccumulator(const MotionBiasOptions& options, const StereoRig& rig, int image_width,
                                             int image_height)
    : options_(options), rig_(rig), image_width_(image_width), image_height_(image_height) {
  options_.Check();
  if (!rig_.IsValid() || image_width_ <= 0 || image_height_ < 0) {
    throw std::invalid_argument("MotionBiasAccumulator: invalid rig or image size");
  }
}

void MotionBiasAccumulator::Add(const Correspondences& correspondences, const Eigen::Isometry3d& true_cur_from_prev) {
  ++frames_;
  true_cur_from_prev_.push_back(true_cur_from_prev);
  for (const StereoCorrespondence& c : correspondences) {
    Sample s;
    s.correspondence = c;
    s.motion = static_cast<int>(true_cur_from_prev_.size()) - 1;
    s.prev_disparity = c.left_in_prev.x() - c.right_in_prev.x();
    if (!(s.prev_disparity > 0.0) || !((true_cur_from_prev * c.point_in_prev).z() > 0.0)) continue;
    s.measured = {c.left_in_cur.x(), c.left_in_cur.y(), c.left_in_cur.x() - c.right_in_cur.x()};
    s.residual = Predict(s, 1.0, 0.0) - s.measured;
    if (!s.residual.allFinite() || s.residual.cwiseAbs().maxCoeff() > options_.outlier_px) {
      ++outliers_;
      continue;
    }
    samples_.push_back(s);
  }
}

Eigen::Vector3d MotionBiasAccumulator::Predict(const Sample& sample, double scale, double offset) const {
  const Eigen::Vector3d point =
      offset == 0.0 ? sample.correspondence.point_in_prev : PointWithDisparityOffset(rig_, sample.correspondence, offset);
  // The offset model is of every measured disparity, d_measured = d_true - offset: the current one too.
  return ProjectUvd(rig_, true_cur_from_prev_[sample.motion] * (scale * point)) - Eigen::Vector3d(0.0, 0.0, offset);
}

template <typename PredictFn>
double MotionBiasAccumulator::FitParameter(const std::vector<const Sample*>& samples, double start, double step,
                                           PredictFn predict) const {
  // Gauss-Newton on one parameter with central-difference derivatives; the projections are smooth, so a few
  // steps converge far below any effect this measures.
  double value = start;
  for (int iteration = 0; iteration < 5; ++iteration) {
    double numerator = 0.0, denominator = 0.0;
    for (const Sample* s : samples) {
      const Eigen::Vector3d residual = predict(*s, value) - s->measured;
      const Eigen::Vector3d jacobian = (predict(*s, value + step) - predict(*s, value - step)) / (2.0 * step);
      numerator += jacobian.dot(residual);
      denominator += jacobian.squaredNorm();
    }
    if (!(denominator > 0.0)) break;
    value -= numerator / denominator;
  }
  return value;
}

ResidualStats MotionBiasAccumulator::Summarize(const std::vector<const Sample*>& samples) const {
  ResidualStats stats;
  stats.count = static_cast<int>(samples.size());
  if (samples.empty()) return stats;
  std::vector<double> u, v, d;
  double outward = 0.0;
  for (const Sample* s : samples) {
    u.push_back(s->residual.x());
    v.push_back(s->residual.y());
    d.push_back(s->residual.z());
    outward += s->residual.x() * (s->measured.x() >= rig_.cu ? 1.0 : -1.0);
  }
  const double n = static_cast<double>(samples.size());
  auto mean = [n](const std::vector<double>& x) {
    double sum = 0.0;
    for (double value : x) sum += value;
    return sum / n;
  };
  stats.mean_u = mean(u);
  stats.mean_v = mean(v);
  stats.mean_disparity = mean(d);
  stats.median_u = Median(u);
  stats.median_v = Median(v);
  stats.median_disparity = Median(d);
  stats.mean_outward = outward / n;
  stats.depth_scale = FitParameter(samples, 1.0, 1e-4, [this](const Sample& s, double x) { return Predict(s, x, 0.0); });
  stats.disparity_offset =
      FitParameter(samples, 0.0, 1e-3, [this](const Sample& s, double x) { return Predict(s, 1.0, x); });
  return stats;
}

MotionBiasReport MotionBiasAccumulator::Report() const {
  MotionBiasReport report;
  report.frames = frames_;
  report.matches = static_cast<int>(samples_.size()) + outliers_;
  report.outliers = outliers_;
  report.disparity_edges = options_.disparity_edges;
  const int disparity_bins = static_cast<int>(options_.disparity_edges.size()) - 1;
  std::vector<const Sample*> all;
  std::vector<std::vector<const Sample*>> by_disparity(disparity_bins), by_column(options_.column_bins);
  std::vector<std::vector<std::vector<const Sample*>>> by_side(disparity_bins, std::vector<std::vector<const Sample*>>(2));
  for (const Sample& s : samples_) {
    all.push_back(&s);
    const int column = std::clamp(static_cast<int>(s.measured.x() * options_.column_bins / image_width_), 0, options_.column_bins - 1);
    by_column[column].push_back(&s);
    const auto& edges = options_.disparity_edges;
    const int bin = static_cast<int>(std::upper_bound(edges.begin(), edges.end(), s.prev_disparity) - edges.begin()) - 1;
    if (bin < 0 || bin >= disparity_bins) continue;
    by_disparity[bin].push_back(&s);
    by_side[bin][s.measured.x() >= rig_.cu ? 1 : 0].push_back(&s);
  }
  report.all = Summarize(all);
  for (const auto& bin : by_disparity) report.by_disparity.push_back(Summarize(bin));
  for (const auto& bin : by_column) report.by_column.push_back(Summarize(bin));
  for (const auto& sides : by_side) report.by_disparity_and_side.push_back({Summarize(sides[0]), Summarize(sides[1])});
  report.influence = InfluenceOfMatches(report.all.disparity_offset);
  return report;
}

std::vector<MotionBiasAccumulator::InfluenceTerm> MotionBiasAccumulator::InfluenceTerms(
    size_t first, size_t end, double disparity_offset, const InfluenceGrid& grid,
    Eigen::Matrix<double, 6, 6>* hessian) const {
  std::vector<InfluenceTerm> terms;
  hessian->setZero();
  Correspondences raw;
  for (size_t i = first; i < end; ++i) raw.push_back(samples_[i].correspondence);
  // Corrected exactly as StereoOdometry corrects what its solvers see.
  const Correspondences corrected = WithDisparityOffset(rig_, raw, disparity_offset);
  for (size_t k = 0; k < corrected.size(); ++k) {
    const StereoCorrespondence& c = corrected[k];
    InfluenceTerm term;
    Vector4d residual;
    if (!StereoResidual(rig_, true_cur_from_prev_[samples_[first + k].motion], c, &residual, &term.jacobian)) {
      continue;
    }
    Vector4d weight;  // Huber's IRLS weights, as the Ceres solver sees them at this point
    for (int k = 0; k < 4; ++k) {
      weight[k] = std::abs(residual[k]) <= options_.huber_px ? 1.0 : options_.huber_px / std::abs(residual[k]);
    }
    term.weighted_residual = weight.cwiseProduct(residual);
    *hessian += term.jacobian.transpose() * weight.asDiagonal() * term.jacobian;
    term.cell = grid.Cell(c.left_in_cur);
    terms.push_back(term);
  }
  return terms;
}

MotionInfluence MotionBiasAccumulator::InfluenceOfMatches(double disparity_offset) const {
  MotionInfluence influence;
  const InfluenceGrid grid{image_height_ > 0 ? options_.row_bins : 1, options_.column_bins, image_width_,
                           image_height_};
  influence.rows = grid.rows;
  influence.columns = grid.columns;
  influence.disparity_offset = disparity_offset;
  influence.cells.assign(grid.NumCells(), Eigen::Vector3d::Zero());
  influence.matches_per_frame.assign(grid.NumCells(), 0.0);
  if (frames_ == 0) return influence;
  constexpr double kMdegPerRad = 180.0 / 3.14159265358979323846 * 1000.0;
  const double per_frame = 1.0 / frames_;
  for (size_t first = 0; first < samples_.size();) {
    size_t end = first;  // samples_ are in motion order: [first, end) is one motion's
    while (end < samples_.size() && samples_[end].motion == samples_[first].motion) ++end;
    Eigen::Matrix<double, 6, 6> hessian;
    const std::vector<InfluenceTerm> terms = InfluenceTerms(first, end, disparity_offset, grid, &hessian);
    first = end;
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solver(hessian);
    if (terms.size() < 3 || solver.info() != Eigen::Success) continue;
    Eigen::Matrix<double, 6, 1> motion_step = Eigen::Matrix<double, 6, 1>::Zero();
    for (const InfluenceTerm& term : terms) {
      const Eigen::Matrix<double, 6, 1> step = -solver.solve(term.jacobian.transpose() * term.weighted_residual);
      const Eigen::Vector3d rotation = step.head<3>() * kMdegPerRad * per_frame;
      influence.cells[term.cell] += rotation;
      influence.total += rotation;
      influence.matches_per_frame[term.cell] += per_frame;
      motion_step += step;
    }
    // The step moves cur_from_prev; the camera's translation is that of its inverse.
    const Eigen::Isometry3d& truth = true_cur_from_prev_[samples_[first - 1].motion];
    const Eigen::Vector3d moved = ApplyIncrement(motion_step, truth).inverse().translation();
    influence.translation_mm += (moved - truth.inverse().translation()) * 1000.0 * per_frame;
  }
  return influence;
}

std::string MotionInfluence::Markdown() const {
  std::ostringstream md;
  md << "Step from the true motion (disparity offset " << Cell(disparity_offset, 3)
     << " px applied): rotation pitch " << Cell(total.x(), 2) << ", yaw " << Cell(total.y(), 2) << ", roll "
     << Cell(total.z(), 2) << " mdeg per frame pair; translation x, y, z " << Cell(translation_mm.x(), 2) << ", "
     << Cell(translation_mm.y(), 2) << ", " << Cell(translation_mm.z(), 2)
     << " mm per frame pair (camera axes: x right, y down, z forward); the rotation split over the current left "
     << "image (" << rows << " x " << columns << " cells, matches per frame pair in brackets)\n\n";
  const char* axes[3] = {"pitch", "yaw", "roll"};
  for (int axis = 0; axis < 3; ++axis) {
    md << "| " << axes[axis] << " |";
    for (int column = 0; column < columns; ++column) md << " " << column + 1 << " of " << columns << " |";
    md << "\n|---|";
    for (int column = 0; column < columns; ++column) md << "---:|";
    md << "\n";
    for (int row = 0; row < rows; ++row) {
      md << "| row " << row + 1 << " of " << rows << " |";
      for (int column = 0; column < columns; ++column) {
        const size_t cell = static_cast<size_t>(row) * columns + column;
        md << " " << Cell(cells[cell][axis], 2) << " [" << Cell(matches_per_frame[cell], 0) << "] |";
      }
      md << "\n";
    }
    md << "\n";
  }
  return md.str();
}

std::string MotionBiasReport::Markdown() const {
  std::ostringstream md;
  auto header = [&md](const std::string& first) {
    md << "| " << first
       << " | n | mean u | median u | mean v | mean d | median d | mean outward u | depth scale | disparity offset |\n"
       << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  };
  auto row = [&md](const std::string& name, const ResidualStats& s) {
    md << "| " << name << " | " << s.count << " | " << Cell(s.mean_u, 3) << " | " << Cell(s.median_u, 3) << " | "
       << Cell(s.mean_v, 3) << " | " << Cell(s.mean_disparity, 3) << " | " << Cell(s.median_disparity, 3) << " | "
       << Cell(s.mean_outward, 3) << " | " << Cell(s.depth_scale, 4) << " | " << Cell(s.disparity_offset, 3)
       << " |\n";
  };
  md << frames << " frame pairs, " << matches << " circular matches, " << outliers
     << " left out as outliers; residuals are predicted (true motion) - measured, px\n\n";
  header("previous disparity, px");
  for (size_t i = 0; i < by_disparity.size(); ++i) {
    row("[" + Cell(disparity_edges[i], 0) + ", " + Cell(disparity_edges[i + 1], 0) + ")", by_disparity[i]);
  }
  row("all", all);
  md << "\n";
  header("image column");
  for (size_t i = 0; i < by_column.size(); ++i) row(std::to_string(i + 1) + " of " + std::to_string(by_column.size()), by_column[i]);
  md << "\n";
  header("disparity, side of c_u");
  for (size_t i = 0; i < by_disparity_and_side.size(); ++i) {
    const std::string bin = "[" + Cell(disparity_edges[i], 0) + ", " + Cell(disparity_edges[i + 1], 0) + ")";
    row(bin + " left", by_disparity_and_side[i][0]);
    row(bin + " right", by_disparity_and_side[i][1]);
  }
  md << "\n" << influence.Markdown();
  return md.str();
}

}  // namespace cforb
