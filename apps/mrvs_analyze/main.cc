// mrvs_analyze: the visual loop's control design analysed exactly on the linear model (no images).
// Each subcommand lives in its own file in this folder.
#include "subcommand.h"

int main(int argc, char** argv) {
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_analyze";
  spec.summary = "exact analysis of the multirate visual servo on the linear model";
  return mrvs::apps::RunSubcommandApp(spec, argc, argv);
}
