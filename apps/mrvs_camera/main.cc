// mrvs_camera: the world and the camera. `snapshot` renders one frame; `serve` answers the controller's
// capture requests over LCM. Each subcommand lives in its own file in this folder.
#include "subcommand.h"

int main(int argc, char** argv) {
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_camera";
  spec.summary = "off-screen camera: renders the target and extracts its feature point";
  return mrvs::apps::RunSubcommandApp(spec, argc, argv);
}
