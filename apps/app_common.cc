#include "app_common.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <system_error>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/yaml_reader.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/summary/run_folder.h"

namespace mrvs::apps {

namespace {

// One argument as a reader would retype it in a POSIX shell (for the comment in scenario.yaml only;
// nothing is ever run from this text).
std::string Quoted(const std::string& arg) {
  const bool plain = !arg.empty() && arg.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                         "0123456789_-.,/=:+@%") == std::string::npos;
  if (plain) return arg;
  std::string q = "'";
  for (char c : arg) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

scenario::Scenario LoadScenario(const cli::Args& args) {
  if (args.out) {  // the same rule as output.dir, so that --check refuses what the run could not create
    const std::string rule = scenario::OutputDirRule(*args.out);
    if (!rule.empty()) throw UserError("--out " + ShortText(*args.out) + " " + rule);
  }
  return scenario::LoadScenario(args.config, args.sets);
}

std::string OutputDir(const cli::Args& args, const scenario::Scenario& s) {
  const std::string dir = args.out ? *args.out : s.output.dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw RunError("cannot create the output folder " + dir + ": " + (ec ? ec.message() : "not a directory"));
  return dir;
}

bool ReportCheck(const cli::Args& args, const scenario::Scenario& s) {
  if (args.print_scenario) {
    std::fputs(scenario::ResolvedYaml(s, args.out ? *args.out : s.output.dir).c_str(), stdout);
    return true;
  }
  if (!args.check) return false;
  fmt::print("{}: ok ({}, hash {})\n", s.file, s.name, s.resolved_hash);
  return true;
}

void WriteScenarioFile(const std::string& dir, const cli::Args& args, const scenario::Scenario& s) {
  std::string command;
  for (size_t i = 0; i < args.argv.size(); ++i)
    command += (i ? " " : "") + Quoted(i == 0 ? std::filesystem::path(args.argv[0]).filename().string() : args.argv[i]);
  std::string sets;
  for (const auto& set : args.sets) sets += (sets.empty() ? "" : " ") + Quoted(set);
  std::string header = "# The resolved scenario of this run: every key with the value it used, defaults included.\n";
  header += "# mrvs " + std::string(cli::Version()) +
            (*cli::GitDescribe() ? std::string(" (git ") + cli::GitDescribe() + ")" : std::string()) + "\n";
  header += "# command: " + cli::OneLine(command) + "\n";
  header += "# from: " + cli::OneLine(args.config) + (sets.empty() ? "" : " with --set " + cli::OneLine(sets)) + "\n";
  header += "# scenario hash: " + s.resolved_hash + "\n";
  io::WriteFileAtomic(summary::InRun(dir, summary::RunFile::kScenario), scenario::ResolvedYaml(s, dir, header));
}

io::Json RunEnvironment() {
  // The variables that change how a run goes (never its results): the project's own, LCM's default URL
  // and Mesa's renderer.
  static const char* const kNamed[] = {"LCM_DEFAULT_URL", "LP_NUM_THREADS", "GALLIUM_DRIVER"};
  io::Json env = io::Json::object();
  for (char** e = environ; e && *e; ++e) {
    const std::string kv(*e);
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) continue;
    const std::string name = kv.substr(0, eq);
    const bool named = std::find(std::begin(kNamed), std::end(kNamed), name) != std::end(kNamed);
    if (named || name.rfind("MRVS_", 0) == 0) env[name] = kv.substr(eq + 1);
  }
  return env;
}

io::Json Provenance(const cli::Args& args, const scenario::Scenario& s) {
  io::Json command = io::Json::array(), sets = io::Json::array();
  for (const auto& a : args.argv) command.push_back(a);
  for (const auto& set : args.sets) sets.push_back(set);
  return io::Json{{"mrvs_version", cli::Version()},
                  {"git_describe", cli::GitDescribe()},
                  {"command", command},
                  {"scenario_file", args.config},
                  {"overrides", sets},
                  {"scenario_hash", s.resolved_hash},
                  {"environment", RunEnvironment()}};
}

}  // namespace mrvs::apps
