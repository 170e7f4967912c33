#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <utility>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "model/core/atomic_file.h"
#include "model/data/dataset.h"
#include "model/data/expression_sequences.h"
#include "model/data/synthetic_dataset.h"
#include "model/data/subdivided_dataset.h"
#include "model/data/synthetic_heads.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kSynthOptions = {
    {"out", "DIR", "output folder (created if missing)", ""},
    {"subjects", "N", "subjects, each performing all twelve expressions", "16"},
    {"frames", "F", "frames per expression sequence (at least 10)", "30"},
    {"held-out", "KIND", "the extrapolation protocol's test expression", "high_smile"},
    {"expressions", "LIST", "comma-separated subset of the twelve kinds (default: all; holds out the last)",
     ""},
    {"seed", "S", "random seed", "1"},
    {"subdivide", "K", "midpoint-subdivide every head K times (4x the triangles each), for high-resolution "
     "benchmarks", "0"},
};

// One protocol's folder: the Neural3DMM layout, the meshes' labels (one per line, in the order of the
// .npy files), and the unit.
void writeProtocol(const std::filesystem::path& folder, const Dataset& dataset) {
  writeNeural3dmmDataset(folder, dataset.templateMesh, dataset.attributeNames, dataset.train, dataset.test);
  for (const auto& [name, set] : {std::pair<const char*, const MeshSet*>{"train_labels.txt", &dataset.train},
                                  {"test_labels.txt", &dataset.test}}) {
    writeFileAtomically(folder / name, [&](std::ostream& stream) {
      for (const std::string& label : set->labels) stream << label << '\n';
    });
  }
  // The heads are modelled in millimetres; train records this so errors are shown in mm.
  writeFileAtomically(folder / "units.txt", [](std::ostream& stream) { stream << "mm\n"; });
}

}  // namespace

int runSynth(const std::vector<std::string>& words) {
  if (printHelpIfAsked(
          words, "synth",
          "Generates the default procedural dataset, shaped like COMA: synthetic heads (scalp, ears,\n"
          "neck, lids over eyeballs that gaze, a mouth cavity behind the lips), subjects x the twelve\n"
          "COMA expressions (bareteeth, cheeks_in, eyebrow, high_smile, lips_back, lips_up, mouth_down,\n"
          "mouth_extreme, mouth_middle, mouth_open, mouth_side, mouth_up), each a sequence neutral ->\n"
          "apex -> neutral. Writes the paper's two protocols:\n"
          "  DIR/                interpolation: every 10th frame of every sequence tested, the rest train\n"
          "  DIR/extrapolation/  extrapolation: the held-out expression tested, the other eleven train\n"
          "each with template.obj, train.npy, test.npy, the meshes' attributes (train_attributes.npy,\n"
          "test_attributes.npy, attributes.txt), labels like subject03/high_smile/frame017\n"
          "(train_labels.txt, test_labels.txt) and units.txt (mm).",
          kSynthOptions)) {
    return 0;
  }
  const Arguments arguments("synth", kSynthOptions, words);
  const std::filesystem::path out = arguments.requiredText("out");
  SyntheticDatasetOptions options;
  options.subjects = static_cast<size_t>(arguments.integer("subjects", 1, 1000));
  options.framesPerSequence = static_cast<size_t>(arguments.integer("frames", 10, 1000));
  options.heldOutExpression = arguments.text("held-out");
  for (size_t begin = 0, comma = 0;
       arguments.has("expressions") && begin <= arguments.text("expressions").size(); begin = comma + 1) {
    const std::string list = arguments.text("expressions");
    comma = std::min(list.find(',', begin), list.size());
    options.expressions.push_back(list.substr(begin, comma - begin));
  }
  // Without --held-out, a subset holds out its last kind.
  if (!options.expressions.empty() && !arguments.has("held-out"))
    options.heldOutExpression = options.expressions.back();
  options.seed = static_cast<uint64_t>(arguments.integer("seed", 0, (1LL << 62)));
  options.validate();
  const int subdivisions = static_cast<int>(arguments.integer("subdivide", 0, 3));

  const auto start = std::chrono::steady_clock::now();
  double generateMs = 0;
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::error_code error;
  std::filesystem::create_directories(out / "extrapolation", error);
  if (error) throw std::runtime_error(out.string() + ": cannot create folder: " + error.message());
  size_t counts[2][2] = {};
  size_t vertexCount = 0;
  // One model (template and fields) for both protocols; each protocol regenerates the same meshes.
  const SyntheticHeadModel model;
  generateMs += ms(start, std::chrono::steady_clock::now());
  for (const SyntheticProtocol protocol :
       {SyntheticProtocol::Interpolation, SyntheticProtocol::Extrapolation}) {
    const auto before = std::chrono::steady_clock::now();
    const Dataset dataset =
        subdividedDataset(generateSyntheticDataset(model, options.withProtocol(protocol)), subdivisions);
    generateMs += ms(before, std::chrono::steady_clock::now());
    writeProtocol(protocol == SyntheticProtocol::Interpolation ? out : out / "extrapolation", dataset);
    const int p = protocol == SyntheticProtocol::Interpolation ? 0 : 1;
    counts[p][0] = dataset.train.count;
    counts[p][1] = dataset.test.count;
    vertexCount = dataset.vertexCount();
  }
  std::printf(
      "wrote %zu subjects x %zu expressions x %zu frames of %zu vertices to %s: interpolation %zu train / "
      "%zu test, "
      "extrapolation (%s held out, in extrapolation/) %zu train / %zu test (generate %.0f ms, total %.0f "
      "ms)\n",
      options.subjects, options.kinds().size(), options.framesPerSequence, vertexCount, out.c_str(),
      counts[0][0], counts[0][1], options.heldOutExpression.c_str(), counts[1][0], counts[1][1], generateMs,
      ms(start, std::chrono::steady_clock::now()));
  return 0;
}

}  // namespace n3dmm::cli
