// mrvs_controller: see README.md. This build validates scenarios (--check); the LCM pipeline is in progress.
#include "app_common.h"
#include "mrvs/common/error.h"

int main(int argc, char** argv) {
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_controller";
  spec.summary = "mrvs_controller";
  return mrvs::cli::RunApp(spec, argc, argv, [](const mrvs::cli::Args& args) {
    const auto s = mrvs::apps::LoadScenario(args);
    if (mrvs::apps::ReportCheck(args, s)) return 0;
    throw mrvs::RunError("only --check is available in this build");
  });
}
