#include "cforb/synth/euroc_layout.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cforb/io/error.h"
#include "cforb/io/text_file.h"
#include "cforb/synth/output_files.h"

namespace cforb {
namespace {

using synth_internal::MakeDir;
using synth_internal::WritePng;

namespace fs = std::filesystem;
constexpr double kDegToRad = M_PI / 180.0;
constexpr int64_t kFrameStepNs = 100000000;  // the world's 10 Hz

Eigen::Matrix3d FromRotationVectorDeg(const Eigen::Vector3d& deg) {
  const double angle = deg.norm() * kDegToRad;
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, deg.normalized()).toRotationMatrix();
}


// For every raw pixel, where the rendered camera sees the same ray: undistort (iterated to 1e-12, the default
// 5 iterations of cv::undistortPoints leave ~0.1 px at the corners), rotate into the rendered camera, project.
void RawFromRenderedMaps(const CameraIntrinsics& raw, const Eigen::Matrix3d& rendered_from_raw, const StereoRig& rig,
                         cv::Mat* map_x, cv::Mat* map_y) {
  std::vector<cv::Point2f> pixels;
  for (int v = 0; v < raw.height; ++v) {
    for (int u = 0; u < raw.width; ++u) pixels.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  std::vector<cv::Point2f> normalized;
  cv::undistortPoints(pixels, normalized, cv::Mat(raw.K()), cv::Mat(raw.distortion, true), cv::noArray(),
                          cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  map_x->create(raw.height, raw.width, CV_32FC1);
  map_y->create(raw.height, raw.width, CV_32FC1);
  for (int v = 0; v < raw.height; ++v) {
    for (int u = 0; u < raw.width; ++u) {
      const cv::Point2f& n = normalized[static_cast<size_t>(v) * raw.width + u];
      const Eigen::Vector3d ray = rendered_from_raw * Eigen::Vector3d(n.x, n.y, 1.0);
      map_x->at<float>(v, u) = static_cast<float>(rig.f * ray.x() / ray.z() + rig.cu);
      map_y->at<float>(v, u) = static_cast<float>(rig.f * ray.y() / ray.z() + rig.cv);
    }
  }
}

Eigen::Isometry3d Interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  pose.translation() = (1.0 - s) * a.translation() + s * b.translation();
  return pose;
}

void WriteGroundTruth(const SyntheticWorld& world, const EurocLayoutOptions& options, const fs::path& path) {
  const Eigen::Isometry3d raw_from_rendered_left = [&] {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = RenderedFromRawLeft(options).transpose();
    return t;
  }();
  // world_from_body at each frame; the body moves along slerp/linear segments between frames.
  Trajectory world_from_body;
  for (const Eigen::Isometry3d& world_from_rendered : world.GroundTruth()) {
    world_from_body.push_back(world_from_rendered * raw_from_rendered_left.inverse() * options.body_from_cam0.inverse());
  }
  const int64_t first = options.first_timestamp_ns;
  const int64_t last = first + kFrameStepNs * (world.NumFrames() - 1);
  std::string text = "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n";
  char row[256];
  for (int64_t t = first + options.ground_truth_start_offset_ns; t <= last - options.ground_truth_end_offset_ns;
       t += options.ground_truth_step_ns) {
    const int64_t since = t - first;
    const int i = static_cast<int>(since / kFrameStepNs);
    const double s = static_cast<double>(since % kFrameStepNs) / kFrameStepNs;
    const Eigen::Isometry3d pose =
        i + 1 < world.NumFrames() ? Interpolate(world_from_body[i], world_from_body[i + 1], s) : world_from_body[i];
    const Eigen::Quaterniond q(pose.linear());
    const Eigen::Vector3d p = pose.translation();
    std::snprintf(row, sizeof(row), "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(t),
                  p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
    text += row;
  }
  io_internal::WriteTextFile(path.string(), text);
}

}  // namespace

Eigen::Isometry3d EurocLayoutOptions::DefaultBodyFromCam0() {
  // Camera z (forward) = body x, camera x (right) = body -y, camera y (down) = body -z; 5 cm ahead, 2 cm up.
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(0.05, 0.0, 0.02);
  return t;
}

void EurocLayoutOptions::Check() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("EurocLayoutOptions: " + what); };
  if (!(focal_scale >= 0.5 && focal_scale <= 2.0)) fail("focal_scale must be in [0.5, 2]");
  if (left_distortion.size() != 4 || right_distortion.size() != 4) fail("distortions need k1 k2 p1 p2");
  if (left_rotation_deg.norm() > 10.0 || right_rotation_deg.norm() > 10.0) fail("rotations must be <= 10 degrees");
  if (ground_truth_step_ns <= 0 || ground_truth_step_ns > kFrameStepNs) fail("ground_truth_step_ns in (0, 1e8]");
  if (ground_truth_start_offset_ns < 0 || ground_truth_end_offset_ns < 0) fail("ground-truth offsets must be >= 0");
  if (first_timestamp_ns < 0) fail("first_timestamp_ns must be >= 0");
}

Eigen::Matrix3d RenderedFromRawLeft(const EurocLayoutOptions& options) {
  return options.unrectified ? FromRotationVectorDeg(options.left_rotation_deg) : Eigen::Matrix3d::Identity();
}

Eigen::Matrix3d RenderedFromRawRight(const EurocLayoutOptions& options) {
  return options.unrectified ? FromRotationVectorDeg(options.right_rotation_deg) : Eigen::Matrix3d::Identity();
}

RawStereoCalibration EurocLayoutCalibration(const SyntheticWorld& world, const EurocLayoutOptions& options) {
  options.Check();
  const StereoCalibration& rendered = world.Calibration();
  RawStereoCalibration raw;
  for (CameraIntrinsics* camera : {&raw.left, &raw.right}) {
    const double scale = options.unrectified ? options.focal_scale : 1.0;
    camera->fx = camera->fy = rendered.rig.f * scale;
    camera->cx = rendered.rig.cu;
    camera->cy = rendered.rig.cv;
    camera->width = rendered.width;
    camera->height = rendered.height;
    camera->model = DistortionModel::kRadialTangential;
  }
  raw.left.distortion = options.unrectified ? options.left_distortion : std::vector<double>(4, 0.0);
  raw.right.distortion = options.unrectified ? options.right_distortion : std::vector<double>(4, 0.0);
  // X_rendered_right = X_rendered_left - (b, 0, 0); each raw camera is its rendered one turned by rendered_from_raw.
  Eigen::Isometry3d rendered_right_from_left = Eigen::Isometry3d::Identity();
  rendered_right_from_left.translation() = Eigen::Vector3d(-rendered.rig.baseline, 0.0, 0.0);
  Eigen::Isometry3d raw_right_from_rendered = Eigen::Isometry3d::Identity();
  raw_right_from_rendered.linear() = RenderedFromRawRight(options).transpose();
  Eigen::Isometry3d rendered_from_raw_left = Eigen::Isometry3d::Identity();
  rendered_from_raw_left.linear() = RenderedFromRawLeft(options);
  raw.right_from_left = raw_right_from_rendered * rendered_right_from_left * rendered_from_raw_left;
  return raw;
}

void WriteEurocLayout(const SyntheticWorld& world, const std::string& root, const EurocLayoutOptions& options) {
  const RawStereoCalibration raw = EurocLayoutCalibration(world, options);
  const fs::path mav0 = fs::path(root) / "mav0";
  const EurocCamera cam0{raw.left, options.body_from_cam0};
  const EurocCamera cam1{raw.right, options.body_from_cam0 * raw.right_from_left.inverse()};
  const Eigen::Matrix3d rotations[2] = {RenderedFromRawLeft(options), RenderedFromRawRight(options)};
  cv::Mat map_x[2], map_y[2];
  for (int c = 0; c < 2; ++c) {
    const fs::path folder = mav0 / ("cam" + std::to_string(c));
    MakeDir(folder / "data");
    WriteEurocSensorYaml((folder / "sensor.yaml").string(), c == 0 ? cam0 : cam1,
                         std::string("CFORB synthetic ") + (options.unrectified ? "unrectified" : "rectified") + " cam" +
                             std::to_string(c));
    if (options.unrectified) RawFromRenderedMaps(c == 0 ? raw.left : raw.right, rotations[c], world.Calibration().rig,
                                                 &map_x[c], &map_y[c]);
  }
  std::string csv = "#timestamp [ns],filename\n";
  for (int i = 0; i < world.NumFrames(); ++i) {
    cv::Mat rendered[2];
    world.Render(i, &rendered[0], &rendered[1]);
    const std::string name = std::to_string(options.first_timestamp_ns + kFrameStepNs * i) + ".png";
    for (int c = 0; c < 2; ++c) {
      cv::Mat image = rendered[c];
      if (options.unrectified) {
        cv::remap(rendered[c], image, map_x[c], map_y[c], cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
      }
      WritePng(mav0 / ("cam" + std::to_string(c)) / "data" / name, image);
    }
    csv += name.substr(0, name.size() - 4) + "," + name + "\n";
  }
  for (int c = 0; c < 2; ++c) io_internal::WriteTextFile((mav0 / ("cam" + std::to_string(c)) / "data.csv").string(), csv);
  MakeDir(mav0 / "state_groundtruth_estimate0");
  WriteGroundTruth(world, options, mav0 / "state_groundtruth_estimate0" / "data.csv");
}

}  // namespace cforb
