#pragma once
// Calibration files of raw stereo rigs. EuRoC's sensor.yaml and Kalibr's camchain.yaml are parsed with yaml-cpp
// (cv::FileStorage of OpenCV 4.6 refuses YAML without its "%YAML:1.0" header, which neither format has); the
// cv::stereoCalibrate format is an OpenCV FileStorage (YAML or XML) and read with cv::FileStorage.
// Every reader throws InputError("FILE: problem") naming the key that is missing or wrong.
#include <string>

#include <Eigen/Geometry>

#include "cforb/io/rectification.h"

namespace cforb {

// One camera of the EuRoC ASL layout: mav0/camN/sensor.yaml (intrinsics [fu fv cu cv], distortion_model,
// distortion_coefficients, resolution [w h], T_BS {rows: 4, cols: 4, data: [16 numbers]}).
struct EurocCamera {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d body_from_sensor = Eigen::Isometry3d::Identity();  // T_BS
};
EurocCamera ReadEurocSensorYaml(const std::string& path);
void WriteEurocSensorYaml(const std::string& path, const EurocCamera& camera, const std::string& comment);

// Kalibr camchain.yaml: cam0 and cam1 with camera_model pinhole, intrinsics, distortion_model (radtan |
// equidistant), distortion_coeffs, resolution, and cam1.T_cn_cnm1 (cam1_from_cam0, 4x4 list of rows).
RawStereoCalibration ReadKalibrCamchain(const std::string& path);

// OpenCV FileStorage (YAML with "%YAML:1.0" or XML) holding what cv::stereoCalibrate returns: K1, D1, K2, D2
// (matrices), R (3x3), T (3x1, right_from_left), image_width, image_height (integers), and optionally
// distortion_model: "radtan" (default) or "equidistant".
RawStereoCalibration ReadOpenCvStereoCalibration(const std::string& path);
void WriteOpenCvStereoCalibration(const std::string& path, const RawStereoCalibration& calibration);

// Either of the two formats above, told apart by content: a FileStorage file starts with "%YAML" or is XML,
// a Kalibr file has top-level cam0 and cam1.
RawStereoCalibration ReadStereoCalibrationFile(const std::string& path);

}  // namespace cforb
