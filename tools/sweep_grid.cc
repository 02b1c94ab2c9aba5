#include "tools/sweep_grid.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "cforb/io/error.h"
#include "cforb/io/text_file.h"
#include "tools/run_config.h"

namespace cforb::tools {
namespace {

using io_internal::SplitFields;

bool IsFlagName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

// A value goes into a flagfile line and a folder name; whitespace or quotes would be read differently by either.
bool IsPlainValue(const std::string& value) {
  if (value.empty()) return false;
  for (char c : value) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '"' || c == '\'' || c == '\\') return false;
  }
  return true;
}

std::string FolderSafe(const std::string& value) {
  std::string safe = value;
  for (char& c : safe) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                      c == '+' || c == '-';
    if (!keep) c = '_';
  }
  return safe;
}

std::string Decimals(double value, int digits) {
  if (!std::isfinite(value)) return "nan";
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

constexpr const char* kManifestColumns[] = {"index", "config", "dataset", "sequence", "flagfile", "out"};
constexpr size_t kFixedColumns = sizeof(kManifestColumns) / sizeof(kManifestColumns[0]);

}  // namespace

std::vector<SweepParameter> ParseGrid(const std::string& text) {
  if (text.empty()) throw FlagError("--grid is empty; give e.g. --grid=\"huber_px=0.5,1,2;window=0,5\"");
  std::vector<SweepParameter> grid;
  std::set<std::string> names;
  for (const std::string& item : SplitFields(text, ';')) {
    const size_t equals = item.find('=');
    if (equals == std::string::npos) throw FlagError("--grid: '" + item + "' has no '=' (expected name=v1,v2)");
    SweepParameter parameter;
    parameter.name = item.substr(0, equals);
    if (!IsFlagName(parameter.name)) {
      throw FlagError("--grid: '" + parameter.name + "' is not a flag name (lower-case letters, digits, '_')");
    }
    if (!names.insert(parameter.name).second) throw FlagError("--grid: parameter '" + parameter.name + "' twice");
    std::set<std::string> seen;
    for (const std::string& value : SplitFields(item.substr(equals + 1), ',')) {
      if (!IsPlainValue(value)) {
        throw FlagError("--grid: " + parameter.name + " has an empty value or one with spaces or quotes: '" + value +
                        "'");
      }
      if (!seen.insert(value).second) throw FlagError("--grid: " + parameter.name + "=" + value + " twice");
      parameter.values.push_back(value);
    }
    grid.push_back(std::move(parameter));
  }
  return grid;
}

std::vector<SweepConfig> ExpandGrid(const std::vector<SweepParameter>& grid) {
  std::vector<SweepConfig> configs(1);
  for (const SweepParameter& parameter : grid) {
    std::vector<SweepConfig> next;
    for (const SweepConfig& prefix : configs) {
      for (const std::string& value : parameter.values) {
        SweepConfig config = prefix;
        config.name += (config.name.empty() ? "" : "_") + parameter.name + "-" + FolderSafe(value);
        config.values.emplace_back(parameter.name, value);
        next.push_back(std::move(config));
      }
    }
    configs = std::move(next);
  }
  std::set<std::string> names;
  for (const SweepConfig& config : configs) {
    if (!names.insert(config.name).second) {
      throw FlagError("--grid: two configurations share the folder name '" + config.name + "'");
    }
  }
  return configs;
}

std::string FormatManifest(const std::vector<SweepJob>& jobs) {
  std::ostringstream tsv;
  for (size_t c = 0; c < kFixedColumns; ++c) tsv << (c ? "\t" : "") << kManifestColumns[c];
  if (!jobs.empty()) {
    for (const auto& [name, value] : jobs.front().values) tsv << '\t' << name;
  }
  tsv << '\n';
  for (size_t i = 0; i < jobs.size(); ++i) {
    const SweepJob& job = jobs[i];
    tsv << i << '\t' << job.config << '\t' << job.dataset << '\t' << job.sequence << '\t' << job.flagfile << '\t'
        << job.out;
    for (const auto& [name, value] : job.values) tsv << '\t' << value;
    tsv << '\n';
  }
  return tsv.str();
}

std::vector<SweepJob> ParseManifest(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) ThrowInputError(path, 1, "empty sweep manifest");
  const std::vector<std::string> header = SplitFields(line, '\t');
  for (size_t c = 0; c < kFixedColumns; ++c) {
    if (c >= header.size() || header[c] != kManifestColumns[c]) {
      ThrowInputError(path, 1, "not a sweep manifest (expected the header 'index config dataset ...')");
    }
  }
  std::vector<SweepJob> jobs;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = SplitFields(line, '\t');
    if (cells.size() != header.size()) {
      ThrowInputError(path, number,
                      std::to_string(cells.size()) + " columns, the header has " + std::to_string(header.size()));
    }
    if (cells[0] != std::to_string(jobs.size())) ThrowInputError(path, number, "index out of order: " + cells[0]);
    SweepJob job{cells[1], cells[2], cells[3], cells[4], cells[5], {}};
    for (size_t c = kFixedColumns; c < cells.size(); ++c) job.values.emplace_back(header[c], cells[c]);
    jobs.push_back(std::move(job));
  }
  if (jobs.empty()) ThrowInputError(path, 2, "the sweep manifest lists no job");
  return jobs;
}

std::vector<PooledConfig> PoolByConfig(const std::vector<SweepJob>& jobs,
                                       const std::vector<SequenceEvaluation>& evaluations) {
  std::vector<PooledConfig> pooled;
  std::vector<std::vector<SequenceEvaluation>> members;
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < jobs.size() && i < evaluations.size(); ++i) {
    const auto [it, added] = index.emplace(jobs[i].config, pooled.size());
    if (added) {
      pooled.push_back({jobs[i].config, jobs[i].values});
      members.emplace_back();
    }
    members[it->second].push_back(evaluations[i]);
  }
  for (size_t c = 0; c < pooled.size(); ++c) {
    pooled[c].sequences = static_cast<int>(members[c].size());
    const KittiEvaluation total = PoolEvaluations(std::move(members[c]));
    pooled[c].segments = total.segments;
    pooled[c].t_err_percent = total.segments > 0 ? total.t_err_percent : std::nan("");
    pooled[c].r_err_deg_per_m = total.segments > 0 ? total.r_err_deg_per_m : std::nan("");
  }
  return pooled;
}

std::string SweepCsv(const std::vector<PooledConfig>& pooled) {
  std::ostringstream csv;
  csv << "config";
  if (!pooled.empty()) {
    for (const auto& [name, value] : pooled.front().values) csv << ',' << name;
  }
  csv << ",sequences,segments,t_err_percent,r_err_deg_per_m\n";
  for (const PooledConfig& p : pooled) {
    csv << p.config;
    for (const auto& [name, value] : p.values) csv << ',' << value;
    csv << ',' << p.sequences << ',' << p.segments << ',' << Decimals(p.t_err_percent, 6) << ','
        << Decimals(p.r_err_deg_per_m, 8) << '\n';
  }
  return csv.str();
}

std::string SweepMarkdown(const std::vector<PooledConfig>& pooled) {
  std::ostringstream md;
  md << "| config |";
  std::string rule = "|---|";
  if (!pooled.empty()) {
    for (const auto& [name, value] : pooled.front().values) {
      md << ' ' << name << " |";
      rule += "---:|";
    }
  }
  md << " sequences | segments | t_err % | r_err deg/m |\n" << rule << "---:|---:|---:|---:|\n";
  for (const PooledConfig& p : pooled) {
    md << "| " << p.config << " |";
    for (const auto& [name, value] : p.values) md << ' ' << value << " |";
    md << ' ' << p.sequences << " | " << p.segments << " | " << Decimals(p.t_err_percent, 3) << " | "
       << Decimals(p.r_err_deg_per_m, 4) << " |\n";
  }
  return md.str();
}

}  // namespace cforb::tools
