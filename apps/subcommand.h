#pragma once
// Apps with subcommands (mrvs_analyze, mrvs_camera) keep one .cc per subcommand; each registers itself
// with MRVS_SUBCOMMAND, so adding one touches no shared file. (mrvs_sweep's subcommands, which read no
// scenario and are parsed from cli::CommandSpec, register the same way: mrvs_sweep/sweep_common.h.)
#include <functional>
#include <string>
#include <vector>

#include "app_common.h"
#include "mrvs/common/cli.h"
#include "mrvs/common/error.h"

namespace mrvs::apps {

struct Subcommand {
  std::string name;
  std::string help;
  std::vector<cli::FlagSpec> flags;  // flags only this subcommand takes
  std::function<int(const cli::Args&)> run;
  bool needs_config = true;  // false: the subcommand reads no scenario of its own (mrvs_camera worker)
};

inline std::vector<Subcommand>& Subcommands() {
  static std::vector<Subcommand> all;
  return all;
}

struct SubcommandRegistrar {
  explicit SubcommandRegistrar(Subcommand s) { Subcommands().push_back(std::move(s)); }
};

/// Runs the app: builds the spec from the registered subcommands, parses, dispatches.
inline int RunSubcommandApp(cli::AppSpec spec, int argc, const char* const* argv) {
  // --config is required by each subcommand that needs it, here rather than by the parser.
  bool any_without = false;
  for (const auto& s : Subcommands()) any_without |= !s.needs_config;
  const bool config_required = spec.config_required;
  if (any_without) spec.config_required = false;
  for (const auto& s : Subcommands()) {
    spec.subcommands.push_back(s.name);
    spec.subcommand_help[s.name] = s.help;
    for (const auto& f : s.flags) {
      bool seen = false;
      for (const auto& g : spec.flags) seen |= (g.name == f.name);
      if (!seen) spec.flags.push_back(f);
    }
  }
  return cli::RunApp(spec, argc, argv, [config_required](const cli::Args& args) {
    if (config_required && args.config.empty()) {
      bool needs = true;
      for (const auto& s : Subcommands())
        if (s.name == args.subcommand) needs = s.needs_config;
      if (needs || args.check || args.print_scenario) throw UserError("--config FILE is required; see --help");
    }
    if (args.check || args.print_scenario) {  // with or without a subcommand: the scenario only
      ReportCheck(args, LoadScenario(args));
      return 0;
    }
    for (const auto& s : Subcommands())
      if (s.name == args.subcommand) return s.run(args);
    return 2;
  });
}

}  // namespace mrvs::apps

#define MRVS_SUBCOMMAND_CAT2(a, b) a##b
#define MRVS_SUBCOMMAND_CAT(a, b) MRVS_SUBCOMMAND_CAT2(a, b)
/// MRVS_SUBCOMMAND({"name", "help", {flags...}, fn});
#define MRVS_SUBCOMMAND(...)                                                     \
  static ::mrvs::apps::SubcommandRegistrar MRVS_SUBCOMMAND_CAT(mrvs_subcommand_, \
                                                               __LINE__)(::mrvs::apps::Subcommand __VA_ARGS__)
