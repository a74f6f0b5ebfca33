#include "mrvs/io/plot.h"

#include <cstdlib>
#include <filesystem>

#include "mrvs/common/error.h"
#include "mrvs/common/process.h"

#ifndef MRVS_SOURCE_DIR
#error "MRVS_SOURCE_DIR must be defined by the build"
#endif

namespace mrvs::io {

std::string PlotPython() {
  const char* env = std::getenv("MRVS_PYTHON");
  return env && *env ? env : "/usr/bin/python3";
}

std::string PlotScriptDir() {
  const char* env = std::getenv("MRVS_PLOT_DIR");
  if (env && *env) return env;
  // Installed (cmake --install): <prefix>/bin/<app> beside <prefix>/share/mrvs/plot.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share" / "mrvs" / "plot";
    if (std::filesystem::is_directory(installed, ec)) return installed.string();
  }
  return std::string(MRVS_SOURCE_DIR) + "/scripts/plot";  // a build tree
}

PlotUsage RunPlotScript(const std::string& script, const std::vector<std::string>& args) {
  const std::string path = PlotScriptDir() + "/" + script;
  if (!std::filesystem::exists(path)) throw RunError("plot script not found: " + path);
  std::vector<std::string> argv = {PlotPython(), path};
  argv.insert(argv.end(), args.begin(), args.end());
  const ChildProcess c = RunCaptured("plot " + script, argv);
  if (!c.ok()) throw RunError("plot " + script + " failed (" + c.HowEnded() + "): " + c.last_line);
  return {c.cpu_sec, c.max_rss_kb};
}

}  // namespace mrvs::io
