#pragma once
// PNG plots are drawn by matplotlib scripts in scripts/plot/, run with Debian's python3 (which has
// python3-matplotlib and python3-numpy; a python3 earlier on PATH may not).
#include <string>
#include <vector>

namespace mrvs::io {

/// The interpreter used for plots: $MRVS_PYTHON if set, else /usr/bin/python3.
std::string PlotPython();
/// Folder of the plot scripts: $MRVS_PLOT_DIR if set, else <the app's folder>/../share/mrvs/plot when it
/// exists (an installed tree), else <source tree>/scripts/plot.
std::string PlotScriptDir();

/// What one plot process cost (wait4): user + system CPU seconds and its peak resident set.
struct PlotUsage {
  double cpu_sec = 0.0;
  long max_rss_kb = 0;
};

/// Runs `<python> <PlotScriptDir()>/<script> args...`. RunError with the script's last line of output
/// when it fails or cannot start.
PlotUsage RunPlotScript(const std::string& script, const std::vector<std::string>& args);

}  // namespace mrvs::io
