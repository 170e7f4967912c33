#include <chrono>
#include <cstdio>
#include <iostream>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "model/core/atomic_file.h"
#include "model/data/dataset.h"
#include "model/data/synthetic_faces.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kSynthOptions = {
    {"out", "DIR", "output folder (created if missing)", ""},
    {"count", "N", "training meshes", "4000"},
    {"test-count", "M", "test meshes", "1000"},
    {"seed", "S", "random seed", "1"},
};

}  // namespace

int runSynth(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "synth",
                             "Generates the default procedural face dataset: template.obj, train.npy, test.npy and\n"
                             "each mesh's generating parameters (train_attributes.npy, test_attributes.npy,\n"
                             "attributes.txt) and units.txt (mm).",
                             kSynthOptions)) return 0;
  const Arguments arguments("synth", kSynthOptions, words);
  const std::filesystem::path out = arguments.requiredText("out");
  SyntheticDatasetOptions options;
  options.trainCount = static_cast<size_t>(arguments.integer("count", 1, 1000000));
  options.testCount = static_cast<size_t>(arguments.integer("test-count", 1, 1000000));
  options.seed = static_cast<uint64_t>(arguments.integer("seed", 0, (1LL << 62)));

  const auto start = std::chrono::steady_clock::now();
  const Dataset dataset = generateSyntheticDataset(options);
  const auto generated = std::chrono::steady_clock::now();
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) throw std::runtime_error(out.string() + ": cannot create folder: " + error.message());
  writeNeural3dmmDataset(out, dataset.templateMesh, dataset.attributeNames, dataset.train, dataset.test);
  // The faces are modelled in millimetres; train records this so errors are shown in mm.
  writeFileAtomically(out / "units.txt", [](std::ostream& stream) { stream << "mm\n"; });
  const auto written = std::chrono::steady_clock::now();
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::printf("wrote %zu train and %zu test meshes of %zu vertices to %s (generate %.0f ms, write %.0f ms)\n",
              dataset.train.count, dataset.test.count, dataset.vertexCount(), out.c_str(), ms(start, generated),
              ms(generated, written));
  return 0;
}

}  // namespace n3dmm::cli
