// mrvs_camera: the world and the camera. `snapshot` renders one frame; `serve` answers the controller's
// capture requests over LCM. Each subcommand lives in its own file in this folder.
#include <unistd.h>

#include <cstdio>

#include "subcommand.h"

int main(int argc, char** argv) {
  mrvs::cli::AppSpec spec;
  spec.name = "mrvs_camera";
  spec.summary = "off-screen camera: renders the target and extracts its feature point";
  const int rc = mrvs::apps::RunSubcommandApp(spec, argc, argv);
  // Every file of the subcommand is closed by now (its objects are gone). What is left to tear down are the
  // libraries' own: Mesa's screen and its threads, libLLVM's thousands of static objects, which take
  // milliseconds that the launcher waits for and write nothing of the run's; the process ends without them.
  // (Not under AddressSanitizer, whose leak check runs at exit.)
#if defined(__SANITIZE_ADDRESS__)
  return rc;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return rc;
#endif
#endif
  std::fflush(nullptr);
  ::_exit(rc);
}
