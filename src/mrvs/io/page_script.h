#pragma once
// The pages (report.html, sweep.html, compare.html) are written by scripts/plot/report.py, run with
// Debian's python3 (Python's standard library only); the figures are SVG drawn by the apps (svg_plot.h).
#include <memory>
#include <string>
#include <vector>

namespace mrvs::io {

/// The interpreter of the page script: $MRVS_PYTHON if set, else /usr/bin/python3.
std::string PagePython();
/// Folder of the plot scripts: $MRVS_PLOT_DIR if set, else <the app's folder>/../share/mrvs/plot when it
/// exists (an installed tree), else <source tree>/scripts/plot.
std::string PageScriptDir();

/// What one plot process cost (wait4): user + system CPU seconds and its peak resident set.
struct PageUsage {
  double cpu_sec = 0.0;
  long max_rss_kb = 0;
};

/// Runs `<python> <PageScriptDir()>/<script> args...`. RunError with the script's last line of output
/// when it fails or cannot start.
PageUsage RunPageScript(const std::string& script, const std::vector<std::string>& args);

/// A plot script started before its data exist, so that its start and imports overlap the computation: `<python>
/// <script> args... --wait` imports what it needs, then reads one line from stdin and plots on "go" (it exits without
/// writing anything on any other line or at the end of its input). The script must take --wait.
class EarlyPage {
 public:
  /// Starts it now; where it cannot start (no script, no interpreter), Go runs it then and reports why.
  EarlyPage(const std::string& script, std::vector<std::string> args);
  ~EarlyPage();  // one never told to go ends without plotting
  EarlyPage(const EarlyPage&) = delete;
  EarlyPage& operator=(const EarlyPage&) = delete;
  /// Tells it to plot and waits for it; RunError with its last line when it fails.
  PageUsage Go();

 private:
  struct Running;
  std::string script_;
  std::vector<std::string> args_;
  std::unique_ptr<Running> running_;
};

}  // namespace mrvs::io
