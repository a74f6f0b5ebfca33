// Fuzz target: --set overrides as a user could type them, each line of the input one override of
// config/default.yaml, through the command-line parser and the loader as the apps use them. Either the
// scenario loads or a UserError refuses it; anything else is a bug.
#include <cstdint>
#include <string>
#include <vector>

#include "mrvs/common/cli.h"
#include "mrvs/common/error.h"
#include "mrvs/scenario/loader.h"

#ifndef MRVS_SOURCE_DIR
#error "MRVS_SOURCE_DIR must be defined by the build"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string config = std::string(MRVS_SOURCE_DIR) + "/config/default.yaml";
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> argv = {"mrvs_fuzz", "--config", config};
  size_t start = 0;
  for (int n = 0; n < 16 && start <= text.size(); ++n) {
    const size_t nl = text.find('\n', start);
    argv.push_back("--set");
    argv.push_back(text.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  std::vector<const char*> cargv;
  for (const auto& a : argv) cargv.push_back(a.c_str());
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_fuzz";
  spec.summary = "fuzz";
  try {
    int exit_code = 0;
    const auto args = mrvs::cli::Parse(spec, static_cast<int>(cargv.size()), cargv.data(), &exit_code);
    if (args) mrvs::scenario::LoadScenario(args->config, args->sets);
  } catch (const mrvs::UserError&) {
  }
  return 0;
}
