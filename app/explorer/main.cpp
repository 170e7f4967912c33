// n3dmm-explorer: the explorer window. Thin: options, the app, and errors at the boundary.
#include <iostream>

#include "app/explorer/explorer_app.h"
#include "app/explorer/explorer_options.h"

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
