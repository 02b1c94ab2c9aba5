#include "cforb/io/calibration_file.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "cforb/io/error.h"
#include "cforb/io/text_file.h"

namespace cforb {
namespace {

constexpr double kRotationTolerance = 1e-4;

YAML::Node LoadYaml(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) ThrowInputError(path, 0, "calibration file not found");
  try {
    YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) ThrowInputError(path, 0, "expected a YAML map of keys");
    return root;
  } catch (const YAML::BadFile&) {
    ThrowInputError(path, 0, "cannot open calibration file");
  } catch (const YAML::Exception& e) {
    ThrowInputError(path, e.mark.line + 1, "not valid YAML: " + e.msg);
  }
}

// `where` names the key path in messages, e.g. "cam1.intrinsics".
YAML::Node Require(const YAML::Node& map, const std::string& key, const std::string& path, const std::string& where) {
  // yaml-cpp throws its own BadSubscript when a scalar is indexed; the message must name the file instead.
  if (!map.IsMap()) {
    ThrowInputError(path, map.Mark().line + 1,
                    "'" + (where.empty() ? std::string("the file") : where.substr(0, where.size() - 1)) +
                        "' must be a map of keys");
  }
  const YAML::Node node = map[key];
  if (!node.IsDefined() || node.IsNull()) ThrowInputError(path, 0, "missing key '" + where + key + "'");
  return node;
}

double ToDouble(const YAML::Node& node, const std::string& path, const std::string& what) {
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    ThrowInputError(path, node.Mark().line + 1, what + ": not a number");
  }
  if (!std::isfinite(value)) ThrowInputError(path, node.Mark().line + 1, what + ": not a finite number");
  return value;
}

// A flat sequence of numbers; `count` < 0 accepts any length.
std::vector<double> Numbers(const YAML::Node& map, const std::string& key, const std::string& path,
                            const std::string& where, int count) {
  const YAML::Node node = Require(map, key, path, where);
  if (!node.IsSequence()) ThrowInputError(path, node.Mark().line + 1, "'" + where + key + "' must be a list of numbers");
  if (count >= 0 && static_cast<int>(node.size()) != count) {
    ThrowInputError(path, node.Mark().line + 1,
                    "'" + where + key + "' must have " + std::to_string(count) + " numbers, got " +
                        std::to_string(node.size()));
  }
  std::vector<double> values;
  for (const auto& item : node) values.push_back(ToDouble(item, path, "'" + where + key + "'"));
  return values;
}

std::string Text(const YAML::Node& map, const std::string& key, const std::string& path, const std::string& where) {
  const YAML::Node node = Require(map, key, path, where);
  try {
    return node.as<std::string>();
  } catch (const YAML::Exception&) {
    ThrowInputError(path, node.Mark().line + 1, "'" + where + key + "' must be a string");
  }
}

DistortionModel ParseModel(const std::string& name, const std::string& path, const std::string& key) {
  if (name == "radial-tangential" || name == "radtan" || name == "plumb_bob" || name == "pinhole") {
    return DistortionModel::kRadialTangential;
  }
  if (name == "equidistant" || name == "fisheye") return DistortionModel::kEquidistant;
  ThrowInputError(path, 0,
                  "'" + key + "' is '" + name + "', expected radial-tangential (radtan) or equidistant");
}

// Row-major 4x4 rigid transform; the last row must be 0 0 0 1 and the rotation block a rotation.
Eigen::Isometry3d RigidFromRows(const std::vector<double>& m, const std::string& path, const std::string& what) {
  Eigen::Matrix4d matrix;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) matrix(r, c) = m[4 * r + c];
  }
  if ((matrix.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    ThrowInputError(path, 0, what + ": last row must be 0 0 0 1");
  }
  const Eigen::Matrix3d r = matrix.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > kRotationTolerance ||
      r.determinant() < 0.0) {
    ThrowInputError(path, 0, what + ": rotation block is not a rotation matrix");
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
  out.translation() = matrix.topRightCorner<3, 1>();
  return out;
}

// intrinsics [fu fv cu cv] and resolution [w h], shared by EuRoC and Kalibr.
void ReadPinhole(const YAML::Node& map, const std::string& path, const std::string& where, CameraIntrinsics* camera) {
  const std::string model = Text(map, "camera_model", path, where);
  if (model != "pinhole") {
    ThrowInputError(path, 0, "'" + where + "camera_model' is '" + model + "', only pinhole is supported");
  }
  const std::vector<double> k = Numbers(map, "intrinsics", path, where, 4);
  camera->fx = k[0];
  camera->fy = k[1];
  camera->cx = k[2];
  camera->cy = k[3];
  const std::vector<double> size = Numbers(map, "resolution", path, where, 2);
  if (size[0] != std::floor(size[0]) || size[1] != std::floor(size[1])) {
    ThrowInputError(path, 0, "'" + where + "resolution' must be two integers");
  }
  camera->width = static_cast<int>(size[0]);
  camera->height = static_cast<int>(size[1]);
}

// Checks one camera right away so the message names the file even when only one camera is read.
void CheckOne(const CameraIntrinsics& camera, const std::string& path, const std::string& side) {
  RawStereoCalibration probe;
  probe.left = probe.right = camera;
  probe.right_from_left.translation() = Eigen::Vector3d(-1.0, 0.0, 0.0);
  try {
    probe.Check(path);
  } catch (const InputError& e) {
    std::string message = e.what();
    const std::string left = "left camera: ";
    const size_t at = message.find(left);
    if (at != std::string::npos) message.replace(at, left.size(), side.empty() ? "" : side + ": ");
    throw InputError(message);
  }
}

cv::Mat RequireMat(const cv::FileStorage& fs, const std::string& key, const std::string& path) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) ThrowInputError(path, 0, "missing key '" + key + "'");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty()) ThrowInputError(path, 0, "'" + key + "' must be a matrix (!!opencv-matrix)");
  m.convertTo(m, CV_64F);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      if (!std::isfinite(m.at<double>(r, c))) ThrowInputError(path, 0, "'" + key + "' holds a non-finite number");
    }
  }
  return m;
}

void RequireSize(const cv::Mat& m, int rows, int cols, const std::string& key, const std::string& path) {
  if (m.rows != rows || m.cols != cols) {
    ThrowInputError(path, 0,
                    "'" + key + "' must be a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " +
                        std::to_string(m.rows) + "x" + std::to_string(m.cols));
  }
}

int RequireInt(const cv::FileStorage& fs, const std::string& key, const std::string& path) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) ThrowInputError(path, 0, "missing key '" + key + "'");
  if (!node.isInt()) ThrowInputError(path, 0, "'" + key + "' must be an integer");
  return static_cast<int>(node);
}

CameraIntrinsics CameraFromMats(const cv::Mat& k, const cv::Mat& d, const std::string& k_key, const std::string& d_key,
                                const std::string& path) {
  RequireSize(k, 3, 3, k_key, path);
  if (d.rows != 1 && d.cols != 1) {
    ThrowInputError(path, 0, "'" + d_key + "' must be a row or column vector, got " + std::to_string(d.rows) + "x" +
                                 std::to_string(d.cols));
  }
  if (k.at<double>(0, 1) != 0.0 || k.at<double>(1, 0) != 0.0 || k.at<double>(2, 0) != 0.0 ||
      k.at<double>(2, 1) != 0.0 || k.at<double>(2, 2) != 1.0) {
    ThrowInputError(path, 0, "'" + k_key + "' must be [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  CameraIntrinsics camera;
  camera.fx = k.at<double>(0, 0);
  camera.fy = k.at<double>(1, 1);
  camera.cx = k.at<double>(0, 2);
  camera.cy = k.at<double>(1, 2);
  camera.distortion.assign(d.begin<double>(), d.end<double>());
  return camera;
}

bool LooksLikeFileStorage(const std::string& path) {
  std::ifstream in(path);
  std::string first;
  while (std::getline(in, first)) {
    if (first.find_first_not_of(" \t\r") != std::string::npos) break;
  }
  return first.rfind("%YAML", 0) == 0 || first.rfind("<?xml", 0) == 0 ||
         std::filesystem::path(path).extension() == ".xml";
}

}  // namespace

EurocCamera ReadEurocSensorYaml(const std::string& path) {
  const YAML::Node root = LoadYaml(path);
  EurocCamera camera;
  ReadPinhole(root, path, "", &camera.intrinsics);
  camera.intrinsics.model = ParseModel(Text(root, "distortion_model", path, ""), path, "distortion_model");
  camera.intrinsics.distortion = Numbers(root, "distortion_coefficients", path, "", -1);
  const YAML::Node t_bs = Require(root, "T_BS", path, "");
  const std::vector<double> dims = {ToDouble(Require(t_bs, "rows", path, "T_BS."), path, "'T_BS.rows'"),
                                    ToDouble(Require(t_bs, "cols", path, "T_BS."), path, "'T_BS.cols'")};
  if (dims[0] != 4 || dims[1] != 4) ThrowInputError(path, 0, "'T_BS' must be a 4x4 matrix (rows: 4, cols: 4)");
  camera.body_from_sensor = RigidFromRows(Numbers(t_bs, "data", path, "T_BS.", 16), path, "'T_BS'");
  CheckOne(camera.intrinsics, path, "");
  return camera;
}

void WriteEurocSensorYaml(const std::string& path, const EurocCamera& camera, const std::string& comment) {
  const CameraIntrinsics& k = camera.intrinsics;
  std::string text = "# General sensor definitions.\nsensor_type: camera\ncomment: " + comment +
                     "\n\n# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [";
  char number[40];
  const Eigen::Matrix4d t = camera.body_from_sensor.matrix();
  for (int i = 0; i < 16; ++i) {
    std::snprintf(number, sizeof(number), "%s%.17g", i == 0 ? "" : (i % 4 == 0 ? ",\n         " : ", "), t(i / 4, i % 4));
    text += number;
  }
  text += "]\n\n# Camera specific definitions.\nrate_hz: 10\n";
  text += "resolution: [" + std::to_string(k.width) + ", " + std::to_string(k.height) + "]\n";
  text += "camera_model: pinhole\n";
  std::snprintf(number, sizeof(number), "%.17g", k.fx);
  text += std::string("intrinsics: [") + number;
  for (double v : {k.fy, k.cx, k.cy}) {
    std::snprintf(number, sizeof(number), ", %.17g", v);
    text += number;
  }
  text += "] #fu, fv, cu, cv\n";
  text += std::string("distortion_model: ") +
          (k.model == DistortionModel::kEquidistant ? "equidistant" : "radial-tangential") + "\n";
  text += "distortion_coefficients: [";
  for (size_t i = 0; i < k.distortion.size(); ++i) {
    std::snprintf(number, sizeof(number), "%s%.17g", i == 0 ? "" : ", ", k.distortion[i]);
    text += number;
  }
  text += "]\n";
  io_internal::WriteTextFile(path, text);
}

RawStereoCalibration ReadKalibrCamchain(const std::string& path) {
  const YAML::Node root = LoadYaml(path);
  RawStereoCalibration calibration;
  CameraIntrinsics* cameras[2] = {&calibration.left, &calibration.right};
  for (int i = 0; i < 2; ++i) {
    const std::string name = "cam" + std::to_string(i);
    const YAML::Node cam = Require(root, name, path, "");
    ReadPinhole(cam, path, name + ".", cameras[i]);
    cameras[i]->model = ParseModel(Text(cam, "distortion_model", path, name + "."), path, name + ".distortion_model");
    cameras[i]->distortion = Numbers(cam, "distortion_coeffs", path, name + ".", -1);
  }
  const YAML::Node rows = Require(root["cam1"], "T_cn_cnm1", path, "cam1.");
  if (!rows.IsSequence() || rows.size() != 4) ThrowInputError(path, 0, "'cam1.T_cn_cnm1' must be a 4x4 matrix (4 rows)");
  std::vector<double> m;
  for (const auto& row : rows) {
    if (!row.IsSequence() || row.size() != 4) {
      ThrowInputError(path, row.Mark().line + 1, "'cam1.T_cn_cnm1' must be a 4x4 matrix (rows of 4 numbers)");
    }
    for (const auto& v : row) m.push_back(ToDouble(v, path, "'cam1.T_cn_cnm1'"));
  }
  calibration.right_from_left = RigidFromRows(m, path, "'cam1.T_cn_cnm1'");
  calibration.Check(path);
  return calibration;
}

RawStereoCalibration ReadOpenCvStereoCalibration(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) ThrowInputError(path, 0, "calibration file not found");
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception&) {
    ThrowInputError(path, 0, "not a valid OpenCV FileStorage YAML/XML file");
  }
  if (!fs.isOpened()) ThrowInputError(path, 0, "cannot open as an OpenCV FileStorage YAML/XML file");
  RawStereoCalibration calibration;
  calibration.left = CameraFromMats(RequireMat(fs, "K1", path), RequireMat(fs, "D1", path), "K1", "D1", path);
  calibration.right = CameraFromMats(RequireMat(fs, "K2", path), RequireMat(fs, "D2", path), "K2", "D2", path);
  const cv::Mat r = RequireMat(fs, "R", path);
  RequireSize(r, 3, 3, "R", path);
  cv::Mat t = RequireMat(fs, "T", path);
  if (t.total() != 3 || (t.rows != 1 && t.cols != 1)) {
    ThrowInputError(path, 0, "'T' must be a 3x1 matrix, got " + std::to_string(t.rows) + "x" + std::to_string(t.cols));
  }
  t = t.reshape(1, 3);
  std::vector<double> m(16, 0.0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[4 * i + j] = r.at<double>(i, j);
    m[4 * i + 3] = t.at<double>(i);
  }
  m[15] = 1.0;
  calibration.right_from_left = RigidFromRows(m, path, "'R'");
  const int width = RequireInt(fs, "image_width", path);
  const int height = RequireInt(fs, "image_height", path);
  const cv::FileNode model = fs["distortion_model"];
  DistortionModel distortion = DistortionModel::kRadialTangential;
  if (!model.empty() && !model.isNone()) {
    if (!model.isString()) ThrowInputError(path, 0, "'distortion_model' must be a string");
    distortion = ParseModel(static_cast<std::string>(model), path, "distortion_model");
  }
  for (CameraIntrinsics* camera : {&calibration.left, &calibration.right}) {
    camera->width = width;
    camera->height = height;
    camera->model = distortion;
  }
  calibration.Check(path);
  return calibration;
}

void WriteOpenCvStereoCalibration(const std::string& path, const RawStereoCalibration& calibration) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) ThrowInputError(path, 0, "cannot open for writing");
  const auto distortion = [](const CameraIntrinsics& c) { return cv::Mat(c.distortion, true).reshape(1, 1); };
  fs << "image_width" << calibration.left.width << "image_height" << calibration.left.height;
  fs << "distortion_model"
     << (calibration.left.model == DistortionModel::kEquidistant ? std::string("equidistant") : std::string("radtan"));
  fs << "K1" << cv::Mat(calibration.left.K()) << "D1" << distortion(calibration.left);
  fs << "K2" << cv::Mat(calibration.right.K()) << "D2" << distortion(calibration.right);
  cv::Mat r(3, 3, CV_64F), t(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = calibration.right_from_left.linear()(i, j);
    t.at<double>(i) = calibration.right_from_left.translation()(i);
  }
  fs << "R" << r << "T" << t;
}

RawStereoCalibration ReadStereoCalibrationFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) ThrowInputError(path, 0, "calibration file not found");
  if (LooksLikeFileStorage(path)) return ReadOpenCvStereoCalibration(path);
  const YAML::Node root = LoadYaml(path);
  if (root["cam0"].IsDefined() && root["cam1"].IsDefined()) return ReadKalibrCamchain(path);
  ThrowInputError(path, 0,
                  "unknown calibration format: expected an OpenCV FileStorage file starting with %YAML:1.0 "
                  "(K1 D1 K2 D2 R T) or a Kalibr camchain.yaml (cam0, cam1)");
}

}  // namespace cforb
