#pragma once
// PNG plots are drawn by matplotlib scripts in scripts/plot/, run with Debian's python3 (which has
// python3-matplotlib and python3-numpy; a python3 earlier on PATH may not).
#include <memory>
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

/// A plot script started before its data exist, so that its imports (about 0.6 s of matplotlib and numpy)
/// overlap the computation: `<python> <script> args... --wait` imports what it needs, then reads one line
/// from stdin and plots on "go" (it exits without writing anything on any other line or at the end of its
/// input). The script must take --wait.
class EarlyPlot {
 public:
  /// Starts it now; where it cannot start (no script, no interpreter), Go runs it then and reports why.
  EarlyPlot(const std::string& script, std::vector<std::string> args);
  ~EarlyPlot();  // one never told to go ends without plotting
  EarlyPlot(const EarlyPlot&) = delete;
  EarlyPlot& operator=(const EarlyPlot&) = delete;
  /// Tells it to plot and waits for it; RunError with its last line when it fails.
  PlotUsage Go();

 private:
  struct Running;
  std::string script_;
  std::vector<std::string> args_;
  std::unique_ptr<Running> running_;
};

}  // namespace mrvs::io
