// n3dmm-explorer: the explorer window. Thin: options, the app, and errors at the boundary.
#include <cstdlib>
#include <iostream>

#include "app/explorer/explorer_app.h"
#include "app/explorer/explorer_options.h"

namespace {

// libgomp reads OMP_WAIT_POLICY once, while it loads, before main. By default its idle workers spin for a
// while after every parallel region; in the explorer they would take the cores that the software
// rasteriser and a background training run need between two decodes (p95 frame time 21 -> 18.5 ms under
// llvmpipe, decode 2.0 -> 1.5 ms). A .preinit_array entry runs before any shared library's initialiser,
// so the setting is in place when libgomp reads it. A value the user set wins.
void preferPassiveOpenMpWorkers(int, char**, char**) { setenv("OMP_WAIT_POLICY", "PASSIVE", 0); }
__attribute__((section(".preinit_array"), used)) void (*const passiveOpenMpAtLoad)(int, char**, char**) =
    &preferPassiveOpenMpWorkers;

}  // namespace

int main(int argc, char** argv) {
  try {
    const n3dmm::ExplorerOptions options = n3dmm::parseExplorerOptions(argc, argv);
    if (options.help) {
      std::cout << n3dmm::explorerUsage();
      return 0;
    }
    if (options.version) {
      std::cout << "n3dmm-explorer " << N3DMM_VERSION << "\n";
      return 0;
    }
    n3dmm::ExplorerApp app(options);
    return app.run();
  } catch (const std::exception& error) {
    std::cerr << "n3dmm-explorer: " << error.what() << "\n";
    return 1;
  }
}
