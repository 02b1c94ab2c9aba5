#include "cforb/eval/plots.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cforb/io/error.h"

namespace cforb {
namespace {

namespace fs = std::filesystem;

// Devkit saveErrorPlots keeps a bin only when num > 2.5: averages of one or two segments are noise.
constexpr int kMinPlotSegments = 3;
constexpr double kMetresPerSecondToKmh = 3.6;  // the devkit plots speed in km/h

void WriteFile(const fs::path& path, const std::string& contents) {
  std::ofstream out(path);
  out << contents;
  out.flush();  // a full disk shows here, not silently in the destructor
  if (!out) ThrowInputError(path.string(), 0, std::string("cannot write plot file: ") + std::strerror(errno));
}

// Single-quoted for /bin/sh.
std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string GnuplotString(const fs::path& path) {
  std::string out = "\"";
  for (char c : path.string()) out += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return out + "\"";
}

std::string PathScript(const SequenceEvaluation& sequence, const fs::path& dir, const fs::path& png) {
  std::ostringstream data;
  data.precision(10);
  for (size_t i = 0; i < sequence.gt_positions.size(); ++i) {
    data << sequence.gt_positions[i].x() << ' ' << sequence.gt_positions[i].z() << ' '
         << sequence.est_positions[i].x() << ' ' << sequence.est_positions[i].z() << '\n';
  }
  const fs::path dat = dir / (sequence.name + "_path.dat");
  WriteFile(dat, data.str());
  // A square region around both paths (as the devkit's computeRoi): with equal axes alone, a straight drive
  // squeezes into a sliver.
  double x_min = 1e300, x_max = -1e300, z_min = 1e300, z_max = -1e300;
  for (const auto* positions : {&sequence.gt_positions, &sequence.est_positions}) {
    for (const auto& p : *positions) {
      x_min = std::min(x_min, p.x()), x_max = std::max(x_max, p.x());
      z_min = std::min(z_min, p.z()), z_max = std::max(z_max, p.z());
    }
  }
  const double half = 0.55 * std::max({x_max - x_min, z_max - z_min, 1.0});
  const double x_mid = 0.5 * (x_min + x_max), z_mid = 0.5 * (z_min + z_max);
  std::ostringstream gp;
  gp << "reset\nset term png size 900,900 noenhanced\nset output " << GnuplotString(png) << "\n"
     << "set xrange [" << x_mid - half << ":" << x_mid + half << "]\nset yrange [" << z_mid - half << ":"
     << z_mid + half << "]\n"
     << "set size ratio -1\nset xlabel \"x [m]\"\nset ylabel \"z [m]\"\nset title \"sequence " << sequence.name
     << "\"\n"
     << "plot " << GnuplotString(dat) << " using 1:2 with lines lw 2 lc rgb \"#FF0000\" title \"Ground Truth\", "
     << GnuplotString(dat) << " using 3:4 with lines lw 2 lc rgb \"#0000FF\" title \"Estimate\", "
     << GnuplotString(dat) << " every ::0::0 using 1:2 with points pt 4 ps 2 lw 2 lc rgb \"#000000\" title \"Start\"\n";
  return gp.str();
}

std::string ErrorScript(const std::vector<ErrorBin>& bins, double key_scale, const std::string& xlabel, bool rotation,
                        const fs::path& dat, const fs::path& png) {
  std::ostringstream data;
  data.precision(10);
  int points = 0;
  for (const auto& bin : bins) {
    if (bin.segments < kMinPlotSegments) continue;
    ++points;
    data << bin.key * key_scale << ' ' << (rotation ? bin.r_err_deg_per_m : bin.t_err_percent) << '\n';
  }
  if (points == 0) return "";  // gnuplot aborts the whole script on an empty plot
  WriteFile(dat, data.str());
  std::ostringstream gp;
  gp << "reset\nset term png size 600,400 noenhanced\nset output " << GnuplotString(png) << "\n"
     << "set xlabel \"" << xlabel << "\"\nset ylabel \"" << (rotation ? "Rotation Error [deg/m]" : "Translation Error [%]")
     << "\"\nset yrange [0:*]\nset grid\n"
     << "plot " << GnuplotString(dat) << " using 1:2 with linespoints pt 4 lc rgb \"#0000FF\" title \""
     << (rotation ? "Rotation" : "Translation") << " Error\"\n";
  return gp.str();
}

}  // namespace

PlotResult WriteEvaluationPlots(const KittiEvaluation& evaluation, const std::string& dir_name) {
  PlotResult result;
  const fs::path dir(dir_name);
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir)) ThrowInputError(dir_name, 0, "cannot create plot folder: " + error.message());
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    result.message = "gnuplot not found: plots skipped";
    return result;
  }
  const std::string tag = evaluation.sequences.size() == 1 ? evaluation.sequences[0].name : "all";
  std::string script;
  for (const auto& sequence : evaluation.sequences) {
    const fs::path png = dir / (sequence.name + "_path.png");
    script += PathScript(sequence, dir, png);
    result.images.push_back(png.string());
  }
  struct ErrorPlot {
    const char* suffix;
    bool by_speed;
    bool rotation;
  };
  for (const ErrorPlot& plot : {ErrorPlot{"tl", false, false}, ErrorPlot{"rl", false, true},
                                ErrorPlot{"ts", true, false}, ErrorPlot{"rs", true, true}}) {
    const std::string stem = tag + "_" + plot.suffix;
    const fs::path png = dir / (stem + ".png");
    const std::string part =
        plot.by_speed ? ErrorScript(evaluation.per_speed, kMetresPerSecondToKmh, "Speed [km/h]", plot.rotation,
                                    dir / (stem + ".dat"), png)
                      : ErrorScript(evaluation.per_length, 1.0, "Path Length [m]", plot.rotation,
                                    dir / (stem + ".dat"), png);
    if (part.empty()) continue;
    script += part;
    result.images.push_back(png.string());
  }
  const fs::path script_path = dir / (tag + "_plots.gp");
  WriteFile(script_path, script);
  const std::string command = "gnuplot " + ShellQuote(script_path.string()) + " 2>" +
                              ShellQuote((dir / (tag + "_plots.log")).string());
  if (std::system(command.c_str()) != 0) {
    result.images.clear();
    result.message = "gnuplot failed on " + script_path.string() + " (see " + tag + "_plots.log): plots skipped";
    return result;
  }
  result.plotted = true;
  return result;
}

}  // namespace cforb
