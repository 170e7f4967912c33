// n3dmm: the command-line tool. Thin: parses the command and reports errors at the boundary.
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"

namespace n3dmm::cli {

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"synth", "generate the default procedural face dataset (Neural3DMM layout)", runSynth},
      {"dataset", "summarise a dataset: counts, vertices, faces, components, bounding box", runDataset},
      {"hierarchy", "build the mesh hierarchy and spirals of a template and report each level", runHierarchy},
      {"train", "train a spiral autoencoder and the PCA baseline; write a model file", runTrain},
      {"eval", "test error of a model's network and PCA on a dataset", runEval},
      {"encode", "print the latent code of a mesh", runEncode},
      {"decode", "decode a latent code into a mesh file", runDecode},
      {"bench", "time decoding and training steps of a network", runBench},
      {"train-gan", "train the spiral mesh WGAN-GP; write its generator to a model file", runTrainGan},
      {"sample", "write meshes sampled from a model's GAN, autoencoder Gaussian or PCA", runSample},
      {"sample-metrics", "MMD, coverage and 1-NN accuracy of a model's samples on a test split", runSampleMetrics},
      {"export", "write a decoded mesh (optionally its error heatmap) as OBJ, PLY or glTF", runExport},
      {"export-walk", "bake a latent interpolation or slider sweep into an animated glTF", runExportWalk},
      {"compare", "train methods at several latent sizes; write a CSV, a Markdown table and a plot", runCompare},
      {"import-neural3dmm", "convert a results folder of the reference PyTorch code into a model file", runImportNeural3dmm},
  };
  return list;
}

}  // namespace n3dmm::cli

namespace {

void printOverview() {
  std::cout << "n3dmm " << N3DMM_VERSION << ": Neural 3D Morphable Models on the CPU\n\n"
            << "Usage: n3dmm <command> [options]    (n3dmm <command> --help for its options)\n\nCommands:\n";
  for (const auto& command : n3dmm::cli::commands()) {
    const size_t pad = command.name.size() < 19 ? 19 - command.name.size() : 1;
    std::cout << "  " << command.name << std::string(pad, ' ') << command.summary << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> words(argv + 1, argv + argc);
  if (words.empty() || words[0] == "--help" || words[0] == "-h" || words[0] == "help") {
    printOverview();
    return words.empty() ? 2 : 0;
  }
  if (words[0] == "--version") {
    std::cout << "n3dmm " << N3DMM_VERSION << "\n";
    return 0;
  }
  for (const auto& command : n3dmm::cli::commands()) {
    if (command.name != words[0]) continue;
    try {
      return command.run(std::vector<std::string>(words.begin() + 1, words.end()));
    } catch (const n3dmm::cli::UsageError& error) {
      std::cerr << error.what() << "\n";
      return 2;
    } catch (const std::exception& error) {
      std::cerr << "n3dmm " << command.name << ": " << error.what() << "\n";
      return 1;
    }
  }
  std::cerr << "n3dmm: unknown command '" << words[0] << "' (see n3dmm --help)\n";
  return 2;
}
