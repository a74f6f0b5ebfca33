#include "mrvs/io/plot.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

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
  return env && *env ? env : std::string(MRVS_SOURCE_DIR) + "/scripts/plot";
}

void RunPlotScript(const std::string& script, const std::vector<std::string>& args) {
  const std::string path = PlotScriptDir() + "/" + script;
  if (!std::filesystem::exists(path)) throw RunError("plot script not found: " + path);
  std::string cmd = ShellQuote(PlotPython()) + " " + ShellQuote(path);
  for (const auto& a : args) cmd += " " + ShellQuote(a);
  cmd += " 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw RunError("cannot run " + PlotPython() + " for " + script);
  std::array<char, 512> buf{};
  std::string last;
  while (std::fgets(buf.data(), buf.size(), p)) {
    std::string line(buf.data());
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (!line.empty()) last = line;
  }
  const int status = ::pclose(p);
  if (status != 0) {
    throw RunError("plot " + script + " failed (exit " +
                   std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "): " + last);
  }
}

}  // namespace mrvs::io
