#include "mrvs/io/page_script.h"

#include <atomic>
#include <cstdlib>
#include <filesystem>

#include "mrvs/common/error.h"
#include "mrvs/common/process.h"

#ifndef MRVS_SOURCE_DIR
#error "MRVS_SOURCE_DIR must be defined by the build"
#endif

namespace mrvs::io {

std::string PagePython() {
  const char* env = std::getenv("MRVS_PYTHON");
  return env && *env ? env : "/usr/bin/python3";
}

namespace {

// The interpreter's command line for a script: -S, without the site module, which a script of the standard
// library alone does not need and whose start (the site folders and their .pth files) is about a third of
// the interpreter's own (docs/PERFORMANCE.md "Before the first frame and after the last").
std::vector<std::string> ScriptCommand(const std::string& path, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {PagePython(), "-S", path};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

}  // namespace

std::string PageScriptDir() {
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

PageUsage RunPageScript(const std::string& script, const std::vector<std::string>& args) {
  const std::string path = PageScriptDir() + "/" + script;
  if (!std::filesystem::exists(path)) throw RunError("plot script not found: " + path);
  const ChildProcess c = RunCaptured("plot " + script, ScriptCommand(path, args));
  if (!c.ok()) throw RunError("plot " + script + " failed (" + c.HowEnded() + "): " + c.last_line);
  return {c.cpu_sec, c.max_rss_kb};
}

struct EarlyPage::Running {
  Supervisor procs;
  ChildProcess* child = nullptr;
};

EarlyPage::EarlyPage(const std::string& script, std::vector<std::string> args)
    : script_(script), args_(std::move(args)) {
  const std::string path = PageScriptDir() + "/" + script_;
  if (!std::filesystem::exists(path)) return;  // Go says so
  std::vector<std::string> argv = ScriptCommand(path, args_);
  argv.push_back("--wait");
  auto r = std::make_unique<Running>();
  try {
    r->child = &r->procs.Start("plot " + script_, argv, "/dev/null", /*forward_stderr=*/false, /*stdin_pipe=*/true);
  } catch (const RunError&) {
    return;  // Go runs it the plain way, which reports why it cannot start
  }
  running_ = std::move(r);
}

EarlyPage::~EarlyPage() {
  if (!running_) return;
  running_->procs.CloseStdin(*running_->child);  // it reads the end of its input and exits
  const std::atomic<bool> never{false};
  try {
    running_->procs.WaitAll({running_->child}, 10.0, never, nullptr);
  } catch (...) {  // a destructor does not throw; the Supervisor kills what still runs
  }
}

PageUsage EarlyPage::Go() {
  if (!running_) return RunPageScript(script_, args_);
  const std::unique_ptr<Running> r = std::move(running_);
  const bool told = r->procs.WriteStdin(*r->child, "go\n");
  r->procs.CloseStdin(*r->child);
  const std::atomic<bool> never{false};
  r->procs.WaitAll({r->child}, 1e9, never, nullptr);
  if (!told || !r->child->ok())
    throw RunError("plot " + script_ + " failed (" + r->child->HowEnded() + "): " + r->child->last_line);
  return {r->child->cpu_sec, r->child->max_rss_kb};
}

}  // namespace mrvs::io
