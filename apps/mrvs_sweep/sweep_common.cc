#include "sweep_common.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include <fmt/core.h>

#include "mrvs/common/error.h"

namespace mrvs::apps::sweep {

namespace fs = std::filesystem;

namespace {

std::vector<SweepCommand>& Registry() {
  static std::vector<SweepCommand> all;
  return all;
}

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

void OnSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

}  // namespace

std::vector<SweepCommand> SweepCommands() {
  std::vector<SweepCommand> all = Registry();
  std::sort(all.begin(), all.end(), [](const SweepCommand& a, const SweepCommand& b) { return a.rank < b.rank; });
  return all;
}

SweepCommandRegistrar::SweepCommandRegistrar(SweepCommand c) { Registry().push_back(c); }

cli::CommandSpec SweepCommandSpec(const std::string& name) {
  cli::CommandSpec c;
  c.app = "mrvs_sweep";
  c.name = name;
  return c;
}

Plan ReadPlan(const std::string& dir) {
  const std::string path = summary::InSweep(dir, summary::SweepFile::kPlan);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UserError(dir + ": no such sweep folder");
  if (!fs::is_regular_file(path, ec))
    throw UserError(fmt::format("{}: not a sweep folder (no {}; make one with mrvs_sweep run)", dir,
                                summary::FileName(summary::SweepFile::kPlan)));
  try {
    return {dir, experiment::SweepPlan::Read(path)};
  } catch (const RunError& e) {
    throw UserError(std::string(e.what()) + " (not a sweep plan written by mrvs_sweep run)");
  }
}

void InstallSignals() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

const std::atomic<bool>& StopFlag() { return g_stop; }

bool Stopped() { return g_stop.load(); }

int StopSignal() { return g_signal.load(); }

std::string SelfDir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw RunError("cannot find the mrvs binaries (/proc/self/exe)");
  return p.parent_path().string();
}

int PositiveInt(const std::string& flag, const std::string& text, int max) {
  size_t pos = 0;
  long v = -1;
  try {
    v = std::stol(text, &pos);
  } catch (const std::exception&) {
  }
  if (pos != text.size() || v < 1 || v > max)
    throw UserError(fmt::format("--{} {}: expected an integer in [1, {}]", flag, text, max));
  return static_cast<int>(v);
}

std::string FindOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "";
  for (size_t begin = 0; begin <= p.size();) {
    const size_t colon = std::min(p.find(':', begin), p.size());
    const std::string d = p.substr(begin, colon - begin);
    if (!d.empty()) {
      const std::string f = d + "/" + program;
      if (::access(f.c_str(), X_OK) == 0) return f;
    }
    begin = colon + 1;
  }
  return "";
}

}  // namespace mrvs::apps::sweep
