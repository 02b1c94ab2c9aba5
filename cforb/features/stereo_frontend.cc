#include <algorithm>
#include <chrono>
#include <future>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cforb/features/frontend.h"

namespace cforb {
namespace {

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void CheckImage(const cv::Mat& image, const char* name) {
  if (image.empty() || image.type() != CV_8UC1) {
    throw std::invalid_argument(std::string("StereoFrontend::Process: ") + name + " image must be non-empty CV_8UC1");
  }
}

}  // namespace

struct StereoFrontend::Frame {
  StereoFeatures features;
  std::vector<int64_t> track_ids;  // one per features.matches entry
  cv::Size image_size;
  cv::Mat left_image;  // own copy: the caller may reuse its buffer; the next frame's sub-pixel step reads it
};

void FrontendOptions::Check() const {
  extractor.Check();
  stereo.Check();
  circular.Check();
  if (!(std::isfinite(min_triangulation_disparity) && min_triangulation_disparity > 0.0)) {
    throw std::invalid_argument("FrontendOptions.min_triangulation_disparity must be finite and > 0");
  }
  if (right_max_per_cell < 0) throw std::invalid_argument("FrontendOptions.right_max_per_cell must be >= 0 (0 = off)");
  if (cascade_coarse_threshold < -1 || cascade_coarse_threshold > 128) {
    throw std::invalid_argument("FrontendOptions.cascade_coarse_threshold must be in [0, 128] or -1 (off)");
  }
}

StereoFrontend::StereoFrontend(const FrontendOptions& options, const StereoRig& rig) : options_(options), rig_(rig) {
  options_.Check();
  if (!rig_.IsValid()) throw std::invalid_argument("StereoFrontend: the stereo rig needs f > 0 and baseline > 0");
  detector_ = CreateDetector(options_.extractor);
  descriptor_ = CreateDescriptor(options_.extractor);
  if (options_.parallel_left_right) worker_ = std::make_unique<BackgroundWorker>();
}

StereoFrontend::~StereoFrontend() = default;

void StereoFrontend::Reset() {
  prev_.reset();
  next_track_id_ = 0;
}

void StereoFrontend::Extract(const cv::Mat& left, const cv::Mat& right, StereoFeatures* features,
                             FrontendStats* stats) {
  BackgroundWorker* worker = worker_.get();
  if (worker != nullptr && DescribesKeypointsIndependently(options_.extractor)) {
    ExtractShared(left, right, features, stats);
    return;
  }
  double ms_detect_right = 0.0, ms_describe_right = 0.0;
  ExtractorOptions right_options = options_.extractor;
  right_options.bucketing.max_per_cell = options_.right_max_per_cell;
  auto extract_right = [&] {
    features->right =
        ExtractFeatures(right, right_options, *detector_, *descriptor_, &ms_detect_right, &ms_describe_right);
  };
  if (worker != nullptr) worker->Start(extract_right);
  try {
    features->left =
        ExtractFeatures(left, options_.extractor, *detector_, *descriptor_, &stats->ms_detect, &stats->ms_describe);
  } catch (...) {
    if (worker != nullptr) worker->Wait();  // the right job must not outlive this frame's buffers
    throw;
  }
  if (worker != nullptr) {
    worker->Wait();
  } else {
    extract_right();
  }
  stats->ms_detect += ms_detect_right;
  stats->ms_describe += ms_describe_right;
}

// The right image keeps more keypoints than the left (right_max_per_cell), so with the left on this thread and the
// right on the worker, the worker's half was the frame's critical path (KITTI 06: 2,610 right against 1,620 left
// keypoints). Here the worker detects the right keypoints and describes the first `split` of them, where `split`
// gives both threads the same number of descriptions (the left count of the previous pair stands in for this
// one's, which is not known yet when the worker chooses), and this thread describes the rest after the left
// image. Equal to one description call per image (DescribesKeypointsIndependently).
void StereoFrontend::ExtractShared(const cv::Mat& left, const cv::Mat& right, StereoFeatures* features,
                                   FrontendStats* stats) {
  ExtractorOptions right_options = options_.extractor;
  right_options.bucketing.max_per_cell = options_.right_max_per_cell;
  std::promise<std::vector<cv::KeyPoint>> right_tail;  // the keypoints left to this thread, once detected
  std::future<std::vector<cv::KeyPoint>> tail_ready = right_tail.get_future();
  double ms_detect_right = 0.0, ms_describe_right = 0.0;
  const int left_estimate = last_left_keypoints_;
  worker_->Start([&] {
    std::vector<cv::KeyPoint> head;
    try {
      const auto start = std::chrono::steady_clock::now();
      head = DetectFeatures(right, right_options, *detector_);
      ms_detect_right = MsSince(start);
      const int n = static_cast<int>(head.size());
      const int split = std::clamp((left_estimate + n + 1) / 2, 0, n);
      right_tail.set_value(std::vector<cv::KeyPoint>(head.begin() + split, head.end()));
      head.resize(split);
    } catch (...) {
      right_tail.set_exception(std::current_exception());
      return;  // this thread reports it through the future
    }
    const auto start = std::chrono::steady_clock::now();
    features->right = DescribeFeatures(right, std::move(head), *descriptor_);
    ms_describe_right = MsSince(start);
  });
  FeatureSet tail;
  try {
    features->left =
        ExtractFeatures(left, options_.extractor, *detector_, *descriptor_, &stats->ms_detect, &stats->ms_describe);
    std::vector<cv::KeyPoint> tail_keypoints = tail_ready.get();
    const auto start = std::chrono::steady_clock::now();
    tail = DescribeFeatures(right, std::move(tail_keypoints), *descriptor_);
    stats->ms_describe += MsSince(start);
  } catch (...) {
    worker_->Wait();  // the right job must not outlive this frame's buffers
    throw;
  }
  worker_->Wait();
  Append(tail, &features->right);
  last_left_keypoints_ = static_cast<int>(features->left.keypoints.size());
  stats->ms_detect += ms_detect_right;
  stats->ms_describe += ms_describe_right;
}

FrontendOutput StereoFrontend::Process(const cv::Mat& left, const cv::Mat& right,
                                       const std::optional<Eigen::Isometry3d>& predicted_cur_from_prev) {
  CheckImage(left, "left");
  CheckImage(right, "right");
  if (left.size() != right.size()) throw std::invalid_argument("StereoFrontend::Process: left and right sizes differ");
  if (prev_ && prev_->image_size != left.size()) {
    throw std::invalid_argument("StereoFrontend::Process: image size changed since the previous frame");
  }
  const auto start = std::chrono::steady_clock::now();
  FrontendOutput out;
  FrontendStats& stats = out.stats;
  auto cur = std::make_unique<Frame>();
  cur->image_size = left.size();

  Extract(left, right, &cur->features, &stats);
  stats.ms_extract_wall = MsSince(start);
  stats.keypoints_left = static_cast<int>(cur->features.left.keypoints.size());
  stats.keypoints_right = static_cast<int>(cur->features.right.keypoints.size());
  BackgroundWorker* worker = worker_.get();

  DescriptorDistance distance;
  distance.bytes = cur->features.left.descriptors.cols;
  if (options_.extractor.descriptor == DescriptorType::kFreak && distance.bytes == 64) {
    distance.coarse_threshold = options_.cascade_coarse_threshold;
  }
  auto stage = std::chrono::steady_clock::now();
  cur->features.matches = MatchStereo(cur->features.left, cur->features.right, distance, options_.stereo, worker);
  RefineDisparities(left, right, cur->features.left, options_.stereo, &cur->features.matches, worker);
  stats.ms_stereo = MsSince(stage);
  stats.stereo_matches = static_cast<int>(cur->features.matches.size());

  stage = std::chrono::steady_clock::now();
  cur->track_ids.assign(cur->features.matches.size(), -1);
  if (prev_) {
    const StereoFeatures& p = prev_->features;
    const StereoFeatures& c = cur->features;
    for (const CircularMatch& loop : MatchCircular(p, c, rig_, left.size(), distance, options_.circular,
                                                   predicted_cur_from_prev, worker)) {
      const StereoMatch& pm = p.matches[loop.prev];
      const StereoMatch& cm = c.matches[loop.cur];
      cur->track_ids[loop.cur] = prev_->track_ids[loop.prev];  // the track goes on even when too far to triangulate
      const cv::Point2f& lp = p.left.keypoints[pm.left].pt;
      const cv::Point2f rp = pm.RightPoint(p.left);
      if (lp.x - rp.x < options_.min_triangulation_disparity) continue;
      StereoCorrespondence corr;
      corr.point_in_prev = TriangulateStereo(rig_, lp, rp);
      corr.left_in_prev = Eigen::Vector2d(lp.x, lp.y);
      corr.right_in_prev = Eigen::Vector2d(rp.x, rp.y);
      const cv::Point2f lc = RefineTemporalMatch(prev_->left_image, left, lp, c.left.keypoints[cm.left].pt,
                                                 options_.circular.subpixel_half_window);
      const cv::Point2f rc(lc.x - cm.disparity, lc.y);
      corr.left_in_cur = Eigen::Vector2d(lc.x, lc.y);
      corr.right_in_cur = Eigen::Vector2d(rc.x, rc.y);
      corr.track_id = cur->track_ids[loop.cur];
      out.correspondences.push_back(corr);
    }
  }
  for (int64_t& id : cur->track_ids) {
    if (id < 0) id = next_track_id_++;
  }
  stats.ms_circular = MsSince(stage);
  stats.circular_matches = static_cast<int>(out.correspondences.size());
  if (options_.circular.subpixel_half_window > 0) left.copyTo(cur->left_image);
  prev_ = std::move(cur);
  stats.ms_total = MsSince(start);
  return out;
}

}  // namespace cforb
