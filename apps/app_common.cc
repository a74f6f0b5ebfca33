#include "app_common.h"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "mrvs/common/error.h"
#include "mrvs/common/yaml_reader.h"
#include "mrvs/scenario/loader.h"

namespace mrvs::apps {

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
  if (!args.check) return false;
  std::printf("%s: ok (%s, hash %s)\n", s.file.c_str(), s.name.c_str(), s.resolved_hash.c_str());
  return true;
}

}  // namespace mrvs::apps
