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
  bool required = false;    // "--NAME VALUE is required"
  bool non_empty = false;   // a value of "" is refused
  bool repeatable = false;  // given any number of times, each value kept in order (else at most once)
};

/// A positional argument of a command, for its parsing and its help.
struct PositionalSpec {
  std::string name;  // "DIR"
  std::string help;
  bool repeated = false;  // the last one only: one or more
};

/// One command: an app that takes folders or files (mrvs_compare), or one subcommand of one (mrvs_sweep
/// run). Its arguments are parsed and its --help is written from this one definition, by the same code
/// that parses the scenario apps' command line (Parse below).
struct CommandSpec {
  std::string app;      // "mrvs_sweep"
  std::string name;     // "run"; "" for the app itself
  std::string summary;  // one line: what it does
  std::vector<PositionalSpec> positionals;
  std::vector<FlagSpec> flags;
  std::string details;  // paragraphs after the options (what it writes, how it decides)
};

struct CommandArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;              // flags with a value, given once
  std::map<std::string, std::vector<std::string>> lists;  // repeatable flags, their values in order
  std::map<std::string, bool> switches;                   // switches given
  bool Has(const std::string& flag) const { return values.count(flag) || lists.count(flag) || switches.count(flag); }
  std::string Value(const std::string& flag, const std::string& fallback = "") const;
};

/// Parses a command's arguments (after the app's name and the subcommand): "--name VALUE", "--name=VALUE",
/// switches, positionals (after "--", everything is one). UserError, each in one line with "; see --help":
/// an unknown option, a missing value (the next argument is another option), a value for a switch, a flag
/// given twice, an empty value where it must not be, a required flag missing, too few positionals ("run
/// needs FILE; see --help") or one too many ("unexpected argument 'X'").
CommandArgs ParseCommand(const CommandSpec& spec, const std::vector<std::string>& args);
/// "mrvs_sweep run FILE --out DIR [--jobs N] [--force]": the command's arguments in one line.
std::string CommandLine(const CommandSpec& spec);
/// `text` broken at spaces into lines of at most `width` characters, each after the first indented by
/// `indent` spaces; every line ends with '\n'.
std::string Wrapped(const std::string& text, size_t indent, size_t width = 110);
/// The command's --help: its line, what it does, its arguments and options, then `details`.
std::string CommandHelp(const CommandSpec& spec);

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
