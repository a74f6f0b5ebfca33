#pragma once
// The command line every mrvs app shares:
//   APP [SUBCOMMAND] --config FILE [--out DIR] [--set key.path=value]... [--check] [--print-scenario]
//       [--help] [--version]
// plus app-specific flags declared by the app. Exit codes: 0 success, 2 bad usage or bad scenario,
// 1 failure while running. RunApp() turns every exception into one line on stderr.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mrvs::cli {

struct FlagSpec {
  std::string name;        // without the leading "--"
  std::string value_name;  // "" for a boolean switch
  std::string help;
};

struct AppSpec {
  std::string name;                      // "mrvs_analyze"
  std::string summary;                   // one line
  std::vector<std::string> subcommands;  // empty: no subcommand; otherwise one is required (but for --check)
  std::map<std::string, std::string> subcommand_help;
  std::vector<FlagSpec> flags;  // app-specific flags
  bool config_required = true;
};

struct Args {
  std::string subcommand;
  std::string config;                         // --config
  std::optional<std::string> out;             // --out
  std::vector<std::string> sets;              // --set, in order
  bool check = false;                         // --check
  bool print_scenario = false;                // --print-scenario
  std::vector<std::string> argv;              // the whole command line, argv[0] first
  std::map<std::string, std::string> values;  // app-specific flags with a value
  std::map<std::string, bool> switches;       // app-specific switches given

  bool Has(const std::string& flag) const { return values.count(flag) || switches.count(flag); }
  std::string Value(const std::string& flag, const std::string& fallback = "") const;
};

/// Project version, from CMake ("0.1.0").
const char* Version();
/// `git describe --always --dirty` of the source tree at build time; "" when not built from a checkout.
const char* GitDescribe();

/// Parses argv. --help/--version print and return std::nullopt with *exit_code = 0; bad usage throws
/// UserError: an unknown option, a missing value (the next argument is another option), an empty
/// --config or --out, a flag with a value given twice.
std::optional<Args> Parse(const AppSpec& spec, int argc, const char* const* argv, int* exit_code);

/// Usage text of an app.
std::string Usage(const AppSpec& spec);

/// Runs main_fn(args) with the standard error handling: UserError -> exit 2, RunError and any other
/// exception -> exit 1, each as one line "<app>: error: <what>" on stderr (control characters in <what>
/// are written as escapes such as \n).
int RunApp(const AppSpec& spec, int argc, const char* const* argv, const std::function<int(const Args&)>& main_fn);

/// RunApp's error handling around `fn`, for apps that parse their own arguments (mrvs_sweep, mrvs_compare).
int RunGuarded(const std::string& app, const std::function<int()>& fn);

/// A message on one line: control characters (a newline in a value or a file name) are written as
/// escapes (\n, \r, \t, \xNN), so that stderr gets exactly one line per error.
std::string OneLine(const std::string& text);

/// Parses "x,y" into two finite doubles; UserError naming the flag otherwise.
std::pair<double, double> ParsePair(const std::string& flag, const std::string& text);
/// Parses one finite double; UserError naming the flag otherwise.
double ParseNumber(const std::string& flag, const std::string& text);

}  // namespace mrvs::cli
