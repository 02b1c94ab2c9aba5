#include "cforb/features/circular_matcher.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cforb/features/feature_grid.h"

namespace cforb {
namespace {

// Disparities below this are clamped for the window prediction only: such points are hundreds of metres away,
// where the predicted position is governed by the rotation alone.
constexpr double kMinPredictionDisparity = 0.5;

struct Window {
  cv::Point2f center;
  double half = 0.0;
};

// Best descriptor match of `query` among the grid entries inside `window` (ties go to the lower id) if its
// distance is at most max_distance and it is below `ratio` times the second best; -1 otherwise. Candidates
// farther than the second best so far, or too far to fail the ratio test of an acceptable best, cannot change
// that answer, so their distance is abandoned early (DescriptorDistance::WithBound).
template <typename Pop>
CFORB_ALWAYS_INLINE int BestInWindow(const FeatureGrid& grid, const Window& window, const uint8_t* query,
                                     const DescriptorDistance& distance, double ratio, int max_distance,
                                     int* best_distance) {
  const int relevant = RatioBound(max_distance, ratio);
  int best = -1;
  int second = kNoMatch;
  *best_distance = kNoMatch;
  grid.ForEachInWindow(window.center, window.half, [&](int k) {
    const int d = distance.WithBound<Pop>(query, grid.Descriptor(k), std::min(second, relevant));
    if (d == kNoMatch) return true;
    const int id = grid.Id(k);
    if (d < *best_distance || (d == *best_distance && id < best)) {
      second = *best_distance;
      *best_distance = d;
      best = id;
    } else if (d < second) {
      second = d;
    }
    return true;
  });
  if (best < 0 || *best_distance > max_distance) return -1;
  if (ratio < 1.0 && second != kNoMatch && *best_distance >= ratio * second) return -1;
  return best;
}

// Whether BestInWindow would return `target` (at `target_point`, with `target_descriptor`): its distance is
// acceptable and no other candidate is nearer (ties: the lower id) or near enough to fail the ratio test. Stops at
// the first candidate that spoils the target, and abandons each distance as soon as it is too large to.
template <typename Pop>
CFORB_ALWAYS_INLINE bool BestInWindowIs(const FeatureGrid& grid, const Window& window, const uint8_t* query,
                                        const DescriptorDistance& distance, double ratio, int max_distance, int target,
                                        const cv::Point2f& target_point, const uint8_t* target_descriptor) {
  if (!FeatureGrid::InWindow(target_point, window.center, window.half)) return false;
  const int d_target = distance.WithBound<Pop>(query, target_descriptor, max_distance);
  if (d_target == kNoMatch) return false;
  const int spoiling = RatioBound(d_target, ratio);
  return grid.ForEachInWindow(window.center, window.half, [&](int k) {
    const int id = grid.Id(k);
    if (id == target) return true;
    const int d = distance.WithBound<Pop>(query, grid.Descriptor(k), spoiling);
    // Within `spoiling`: with a ratio test it fails it (d_target >= ratio * d); without, only a nearer candidate
    // or an equal one with a lower id takes the target's place.
    return d == kNoMatch || !(ratio < 1.0 || d < d_target || id < target);
  });
}

// Where `point_in_from` (in the left camera of one frame) appears in the other frame, or nullopt behind it.
std::optional<Eigen::Vector2d> PredictPixel(const StereoRig& rig, const Eigen::Isometry3d& to_from_from,
                                            const Eigen::Vector3d& point_in_from, bool right_camera) {
  const Eigen::Vector3d p = to_from_from * point_in_from;
  if (p.z() < 0.1) return std::nullopt;
  double left[2], right[2];
  ProjectStereo(rig, p.data(), left, right);
  return right_camera ? Eigen::Vector2d(right[0], right[1]) : Eigen::Vector2d(left[0], left[1]);
}

Window MakeWindow(const cv::Point2f& own, double half, const std::optional<Eigen::Vector2d>& predicted,
                  double predicted_half) {
  if (!predicted) return {own, half};
  return {cv::Point2f(static_cast<float>(predicted->x()), static_cast<float>(predicted->y())), predicted_half};
}

Eigen::Vector3d TriangulateClamped(const StereoRig& rig, const cv::Point2f& left, const cv::Point2f& right) {
  cv::Point2f r = right;
  r.x = std::min<float>(r.x, left.x - kMinPredictionDisparity);
  return TriangulateStereo(rig, left, r);
}

// Everything the per-match loop search reads.
struct LoopSearch {
  const StereoFeatures& prev;
  const StereoFeatures& cur;
  const StereoRig& rig;
  const FeatureGrid& prev_grid;
  const FeatureGrid& right_grid;
  const DescriptorDistance& distance;
  const CircularMatchOptions& options;
  Eigen::Isometry3d cur_from_prev;
  Eigen::Isometry3d prev_from_cur;
  bool predict;
  int max_distance;
};

// The previous match a current match's loop closes through (prev = -1: none) and its current-left distance.
struct Loop {
  int prev = -1;
  int distance = kNoMatch;
};

// The loop search of the current matches [begin, end): l_c -> best previous left in its window -> that match's
// right r_p -> best current right in its window, which must be r_c.
template <typename Pop>
CFORB_ALWAYS_INLINE void FindLoops(const LoopSearch& s, int begin, int end, Loop* found) {
  const StereoFeatures& prev = s.prev;
  const StereoFeatures& cur = s.cur;
  const CircularMatchOptions& options = s.options;
  for (int c = begin; c < end; ++c) {
    const cv::Point2f& lc = cur.left.keypoints[cur.matches[c].left].pt;
    const cv::Point2f rc = cur.matches[c].RightPoint(cur.left);
    std::optional<Eigen::Vector2d> predicted;
    if (s.predict) predicted = PredictPixel(s.rig, s.prev_from_cur, TriangulateClamped(s.rig, lc, rc), false);
    const Window prev_window =
        MakeWindow(lc, options.prev_left_window_half, predicted, options.predicted_window_half);
    int d_prev = kNoMatch;
    const int p = BestInWindow<Pop>(s.prev_grid, prev_window, cur.left.descriptors.ptr<uint8_t>(cur.matches[c].left),
                                    s.distance, options.ratio, s.max_distance, &d_prev);
    if (p < 0) continue;

    const StereoMatch& pm = prev.matches[p];
    const cv::Point2f& lp = prev.left.keypoints[pm.left].pt;
    const cv::Point2f rp = pm.RightPoint(prev.left);
    predicted.reset();
    if (s.predict) predicted = PredictPixel(s.rig, s.cur_from_prev, TriangulateClamped(s.rig, lp, rp), true);
    const Window right_window =
        MakeWindow(rp, options.cur_right_window_half, predicted, options.predicted_window_half);
    const int rc_id = cur.matches[c].right;
    if (!BestInWindowIs<Pop>(s.right_grid, right_window, prev.right.descriptors.ptr<uint8_t>(pm.right), s.distance,
                             options.ratio, s.max_distance, rc_id, cur.right.keypoints[rc_id].pt,
                             cur.right.descriptors.ptr<uint8_t>(rc_id))) {
      continue;
    }
    found[c] = {p, d_prev};
  }
}

// The same with the POPCNT instruction (call only when HasPopcntInstruction()).
void FindLoopsPopcnt(const LoopSearch& s, int begin, int end, Loop* found) {
  FindLoops<HardwarePopCount>(s, begin, end, found);
}

}  // namespace

void CircularMatchOptions::Check() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("CircularMatchOptions.") + what);
  };
  require(std::isfinite(prev_left_window_half) && prev_left_window_half > 0.0, "prev_left_window_half must be > 0");
  require(std::isfinite(cur_right_window_half) && cur_right_window_half > 0.0, "cur_right_window_half must be > 0");
  require(std::isfinite(predicted_window_half) && predicted_window_half > 0.0, "predicted_window_half must be > 0");
  require(max_distance_fraction > 0.0 && max_distance_fraction <= 1.0, "max_distance_fraction must be in (0, 1]");
  require(ratio > 0.0 && ratio <= 1.0, "ratio must be in (0, 1] (1 disables the ratio test)");
  require(subpixel_half_window >= 0 && subpixel_half_window <= 10, "subpixel_half_window must be in [0, 10]");
}

Eigen::Vector3d TriangulateStereo(const StereoRig& rig, const cv::Point2f& left, const cv::Point2f& right) {
  const double z = rig.f * rig.baseline / (left.x - right.x);
  return {(left.x - rig.cu) * z / rig.f, (left.y - rig.cv) * z / rig.f, z};
}

std::vector<CircularMatch> MatchCircular(const StereoFeatures& prev, const StereoFeatures& cur, const StereoRig& rig,
                                         const cv::Size& image_size, const DescriptorDistance& distance,
                                         const CircularMatchOptions& options,
                                         const std::optional<Eigen::Isometry3d>& cur_from_prev,
                                         BackgroundWorker* worker) {
  options.Check();
  // Only previous-left features with a stereo partner can close a loop, so only those are indexed.
  std::vector<cv::Point2f> prev_points;
  std::vector<int> prev_ids;
  std::vector<const uint8_t*> prev_descriptors;
  for (int i = 0; i < static_cast<int>(prev.matches.size()); ++i) {
    prev_points.push_back(prev.left.keypoints[prev.matches[i].left].pt);
    prev_ids.push_back(i);
    prev_descriptors.push_back(prev.left.descriptors.ptr<uint8_t>(prev.matches[i].left));
  }
  const FeatureGrid prev_grid(prev_points, prev_ids, prev_descriptors, distance.bytes, image_size);
  // All current-right features are candidates: landing on r_c among all of them is the strict loop test.
  std::vector<cv::Point2f> right_points;
  std::vector<int> right_ids;
  std::vector<const uint8_t*> right_descriptors;
  for (int i = 0; i < static_cast<int>(cur.right.keypoints.size()); ++i) {
    right_points.push_back(cur.right.keypoints[i].pt);
    right_ids.push_back(i);
    right_descriptors.push_back(cur.right.descriptors.ptr<uint8_t>(i));
  }
  const FeatureGrid right_grid(right_points, right_ids, right_descriptors, distance.bytes, image_size);

  LoopSearch search{prev, cur, rig, prev_grid, right_grid, distance, options, {}, {}, false, 0};
  search.predict = options.use_motion_prediction && cur_from_prev.has_value();
  if (search.predict) {
    search.cur_from_prev = *cur_from_prev;
    search.prev_from_cur = cur_from_prev->inverse();
  }
  search.max_distance = static_cast<int>(options.max_distance_fraction * distance.Bits());
  const int num_cur = static_cast<int>(cur.matches.size());
  std::vector<Loop> found(num_cur);
  // Each current match's loop is searched on its own, so the halves may run on two threads.
  constexpr int kMinMatchesPerHalf = 64;
  SplitInTwo(worker, num_cur, kMinMatchesPerHalf, [&](int begin, int end) {
    if (HasPopcntInstruction()) {
      FindLoopsPopcnt(search, begin, end, found.data());
    } else {
      FindLoops<SwarPopCount>(search, begin, end, found.data());
    }
  });

  std::vector<int> owner(prev.matches.size(), -1);  // current match that closed a loop through each previous one
  std::vector<int> owner_distance(prev.matches.size(), kNoMatch);
  for (int c = 0; c < num_cur; ++c) {
    const int p = found[c].prev;
    if (p < 0) continue;
    if (found[c].distance < owner_distance[p]) {  // strictly smaller: on ties the earlier (lower) current match stays
      owner[p] = c;
      owner_distance[p] = found[c].distance;
    }
  }

  std::vector<CircularMatch> loops;
  for (int p = 0; p < static_cast<int>(owner.size()); ++p) {
    if (owner[p] >= 0) loops.push_back({owner[p], p});
  }
  std::sort(loops.begin(), loops.end(), [](const CircularMatch& a, const CircularMatch& b) { return a.cur < b.cur; });
  return loops;
}

}  // namespace cforb
