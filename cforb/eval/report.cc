#include "cforb/eval/report.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace cforb {
namespace {

std::string Format(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

// Fixed-width number, "n/a" when undefined (no segment fits the trajectory).
std::string Cell(double value, int width, int decimals) {
  if (!std::isfinite(value)) return Format("%*s", width, "n/a");
  return Format("%*.*f", width, decimals, value);
}

std::string JsonNumber(double value) { return std::isfinite(value) ? Format("%.10g", value) : "null"; }

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += Format("\\u%04x", c);
      continue;
    }
    out += c;
  }
  return out + "\"";
}

KittiEvaluation Single(const SequenceEvaluation& sequence) { return PoolEvaluations({sequence}); }

std::string BinsJson(const std::vector<ErrorBin>& bins, const char* key_name) {
  std::string out = "[";
  for (size_t i = 0; i < bins.size(); ++i) {
    if (i > 0) out += ",";
    out += Format("{\"%s\":%s,\"segments\":%d,\"t_err_percent\":%s,\"r_err_deg_per_m\":%s}", key_name,
                  JsonNumber(bins[i].key).c_str(), bins[i].segments, JsonNumber(bins[i].t_err_percent).c_str(),
                  JsonNumber(bins[i].r_err_deg_per_m).c_str());
  }
  return out + "]";
}

std::string BinsTable(const std::vector<ErrorBin>& bins, const char* key_header) {
  std::string out = Format("%12s  %8s  %9s  %13s\n", key_header, "segments", "t_err [%]", "r_err [deg/m]");
  for (const auto& bin : bins) {
    out += Format("%12g  %8d  ", bin.key, bin.segments) + Cell(bin.t_err_percent, 9, 4) + "  " +
           Cell(bin.r_err_deg_per_m, 13, 6) + "\n";
  }
  return out;
}

}  // namespace

std::string FormatEvaluationTable(const KittiEvaluation& e) {
  std::string out = Format("KITTI odometry metric: %zu sequence(s), %d segments\n", e.sequences.size(), e.segments);
  out += "  t_err      " + Cell(e.t_err_percent, 12, 4) + " %\n";
  out += "  r_err      " + Cell(e.r_err_deg_per_m, 12, 6) + " deg/m\n";
  out += "  ATE RMSE   " + Cell(e.ate_rmse_m, 12, 4) + " m (no alignment)\n";
  out += "  end drift  " + Cell(e.end_drift_m, 12, 4) + " m = " + Cell(e.end_drift_percent, 0, 3) + " % of path\n";
  int name_width = 8;
  for (const auto& sequence : e.sequences) name_width = std::max(name_width, static_cast<int>(sequence.name.size()));
  out += "\n" + Format("%-*s  %6s  %9s  %8s  %9s  %13s  %9s  %9s  %9s\n", name_width, "sequence", "poses", "path [m]",
                       "segments", "t_err [%]", "r_err [deg/m]", "ATE [m]", "drift [m]", "drift [%]");
  for (const auto& sequence : e.sequences) {
    const KittiEvaluation one = Single(sequence);
    out += Format("%-*s  %6d  ", name_width, sequence.name.c_str(), sequence.num_poses) + Cell(sequence.path_length_m, 9, 1) +
           Format("  %8d  ", one.segments) + Cell(one.t_err_percent, 9, 4) + "  " + Cell(one.r_err_deg_per_m, 13, 6) +
           "  " + Cell(sequence.ate_rmse_m, 9, 3) + "  " + Cell(sequence.end_drift_m, 9, 3) + "  " +
           Cell(sequence.end_drift_percent, 9, 3) + "\n";
  }
  out += "\n" + BinsTable(e.per_length, "length [m]");
  out += "\n" + BinsTable(e.per_speed, "speed [m/s]");
  return out;
}

std::string FormatEvaluationJson(const KittiEvaluation& e) {
  std::string out = Format("{\"t_err_percent\":%s,\"r_err_deg_per_m\":%s,\"segments\":%d,\"ate_rmse_m\":%s,"
                           "\"end_drift_m\":%s,\"end_drift_percent\":%s,\"sequences\":[",
                           JsonNumber(e.t_err_percent).c_str(), JsonNumber(e.r_err_deg_per_m).c_str(), e.segments,
                           JsonNumber(e.ate_rmse_m).c_str(), JsonNumber(e.end_drift_m).c_str(),
                           JsonNumber(e.end_drift_percent).c_str());
  for (size_t i = 0; i < e.sequences.size(); ++i) {
    const SequenceEvaluation& s = e.sequences[i];
    const KittiEvaluation one = Single(s);
    if (i > 0) out += ",";
    out += "{\"name\":" + JsonString(s.name) +
           Format(",\"poses\":%d,\"path_length_m\":%s,\"segments\":%d,\"t_err_percent\":%s,\"r_err_deg_per_m\":%s,"
                  "\"ate_rmse_m\":%s,\"end_drift_m\":%s,\"end_drift_percent\":%s}",
                  s.num_poses, JsonNumber(s.path_length_m).c_str(), one.segments,
                  JsonNumber(one.t_err_percent).c_str(), JsonNumber(one.r_err_deg_per_m).c_str(),
                  JsonNumber(s.ate_rmse_m).c_str(), JsonNumber(s.end_drift_m).c_str(),
                  JsonNumber(s.end_drift_percent).c_str());
  }
  out += "],\"per_length\":" + BinsJson(e.per_length, "length_m");
  out += ",\"per_speed\":" + BinsJson(e.per_speed, "speed_m_per_s") + "}";
  return out;
}

}  // namespace cforb
