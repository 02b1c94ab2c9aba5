#pragma once
// Human-readable table and JSON of a KittiEvaluation, shared by cforb_eval and the batch runner.
#include <string>

#include "cforb/eval/kitti_metric.h"

namespace cforb {

// Multi-line table: pooled t_err %, r_err deg/m, segments, ATE, drift; per-sequence, per-length, per-speed rows.
std::string FormatEvaluationTable(const KittiEvaluation& evaluation);
// One JSON object (single line) with t_err_percent, r_err_deg_per_m, segments, ate_rmse_m, end_drift_m,
// end_drift_percent, and arrays sequences, per_length, per_speed. Undefined values (no segment) are null.
std::string FormatEvaluationJson(const KittiEvaluation& evaluation);

}  // namespace cforb
