// export and export-walk: a decoded mesh (optionally with its reconstruction-error heatmap) as OBJ, PLY or
// glTF, and latent walks baked into one glTF as morph targets with an animation.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "model/core/colour_map.h"
#include "model/core/random.h"
#include "model/data/dataset.h"
#include "model/io/export_mesh.h"
#include "model/io/gltf_export.h"
#include "model/io/latent_walk.h"
#include "model/io/reconstruction_heatmap.h"
#include "model/format/checkpoint.h"
#include "model/inference/latent_space.h"
#include "model/inference/morphable_model.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kExportOptions = joinedOptions(
    {
        {"model", "M.n3dmm", "model file", ""},
        {"z", "z1,z2,...", "latent code to decode, one value per latent dimension", ""},
        {"sample", "SPLIT:I",
         "a dataset mesh, reconstructed by the network: test:I or train:I (with --data) or bundled:I (the model "
         "file's own test meshes)",
         ""},
        {"random", "", "a random code from the Gaussian of the training codes (with --seed)", ""},
        {"seed", "S", "seed for --random", "1"},
        {"principal", "K,S",
         "the mean code moved S standard deviations along principal direction K of the training codes (0: the "
         "direction of largest variance; S = 0: the mean face)",
         ""},
        {"out", "FILE", "file to write: .obj, .ply, .glb or .gltf (+ .bin beside it)", ""},
        {"colors", "MODE", "vertex colours: none, or error (per-vertex reconstruction error; needs --sample)", "none"},
        {"colour-map", "NAME", "heatmap colour map: viridis, turbo, magma, inferno or coolwarm", "viridis"},
        {"error-max", "E", "error (data units) at the top of the colour map; default: the largest error", ""},
        {"ground-truth", "", "with --sample: write the sample itself instead of its reconstruction", ""},
        {"scale", "S|auto", "multiply the coordinates by S; auto: glTF in metres from the model's units (mm: x 0.001), "
                            "OBJ and PLY in the model's units", "auto"},
        {"turntable", "SECONDS",
         "glTF only: the mesh turns once about the vertical axis every SECONDS, looping (a rotation animation)", ""},
    },
    datasetOptionSpecs(), {});

const std::vector<OptionSpec> kExportWalkOptions = joinedOptions(
    {
        {"model", "M.n3dmm", "model file", ""},
        {"from", "A", "start: a latent code (z1,z2,...) or a sample (test:I, train:I with --data; bundled:I)", ""},
        {"to", "B", "end, as --from (interpolation A -> B)", ""},
        {"sweep", "DIM", "instead of --to: sweep slider DIM around --from (default: the mean code)", ""},
        {"basis", "NAME", "slider basis of --sweep: axes (latent dimensions) or principal (directions)", "axes"},
        {"range", "LOW,HIGH", "--sweep range in standard deviations", "-3,3"},
        {"steps", "N", "frames, both ends included", "30"},
        {"fps", "F", "frames per second of the animation", "10"},
        {"interpolation", "MODE", "between frames: linear (smooth) or step", "linear"},
        {"out", "FILE", "file to write: .glb or .gltf (+ .bin beside it)", ""},
        {"scale", "S|auto", "multiply the coordinates by S; auto: glTF in metres from the model's units (mm: x 0.001), "
                            "OBJ and PLY in the model's units", "auto"},
    },
    datasetOptionSpecs(), {});

std::string generatorName() {
  return std::string("n3dmm ") + N3DMM_VERSION;
}

// --scale: nullopt for auto (the format's convention), else the factor asked for.
std::optional<double> scaleOption(const Arguments& arguments) {
  if (arguments.text("scale") == "auto") return std::nullopt;
  return arguments.number("scale", 1e-12, 1e12);
}

bool isSampleRef(const std::string& text) {
  return text.find(':') != std::string::npos;
}

bool hasDatasetOptions(const Arguments& arguments) {
  return arguments.has("data") || arguments.has("train") || arguments.has("test") || arguments.has("template");
}

// Resolves sample references ("test:3", "train:0", "bundled:5") to ground-truth positions; loads the dataset
// on first use only.
class SampleResolver {
 public:
  SampleResolver(const std::string& command, const Arguments& arguments, const Checkpoint& checkpoint)
      : command_(command), arguments_(arguments), checkpoint_(checkpoint) {}

  std::vector<float> positions(const std::string& option, const std::string& text) {
    const size_t colon = text.find(':');
    const std::string split = text.substr(0, colon);
    const std::string indexText = text.substr(colon + 1);
    if (indexText.empty() || indexText.size() > 9 || indexText.find_first_not_of("0123456789") != std::string::npos) {
      throw UsageError("n3dmm " + command_ + ": --" + option + " " + text +
                       ": expected SPLIT:INDEX with a non-negative index, e.g. test:3 or bundled:0");
    }
    const size_t index = std::stoul(indexText);
    const size_t vertexCount = checkpoint_.templateMesh.vertexCount();
    const MeshSet* set = nullptr;
    std::string where;
    if (split == "bundled") {
      set = &checkpoint_.sampleMeshes;
      where = "the model file's bundled test set";
    } else if (split == "test" || split == "train") {
      if (!hasDatasetOptions(arguments_)) {
        throw UsageError("n3dmm " + command_ + ": --" + option + " " + text +
                         " needs --data DIR (the dataset whose " + split +
                         " split it names); bundled:I uses the model file's own test meshes");
      }
      if (!dataset_) {
        dataset_ = loadDataset(datasetSourceFrom(arguments_));
        if (dataset_->vertexCount() != vertexCount || dataset_->templateMesh.triangles != checkpoint_.templateMesh.triangles) {
          throw std::runtime_error(dataset_->description + ": not the model's topology (expected " +
                                   std::to_string(vertexCount) + " vertices and the template's faces, found " +
                                   std::to_string(dataset_->vertexCount()) + " vertices)");
        }
      }
      set = split == "test" ? &dataset_->test : &dataset_->train;
      where = "the " + split + " split of " + dataset_->description;
    } else {
      throw UsageError("n3dmm " + command_ + ": --" + option + " " + text +
                       ": expected the split test, train or bundled before ':'");
    }
    if (index >= set->count) {
      throw std::runtime_error("--" + option + " " + text + ": " + where + " has " + std::to_string(set->count) +
                               " meshes" +
                               (set->count ? " (indices 0 to " + std::to_string(set->count - 1) + ")" : ""));
    }
    const float* begin = set->mesh(index, vertexCount);
    return std::vector<float>(begin, begin + vertexCount * 3);
  }

 private:
  std::string command_;
  const Arguments& arguments_;
  const Checkpoint& checkpoint_;
  std::optional<Dataset> dataset_;
};

std::vector<float> parseCodeOption(const std::string& command, const std::string& option, const std::string& text,
                                   int latentSize) {
  try {
    return parseCode(text, latentSize);
  } catch (const std::exception& error) {
    throw UsageError("n3dmm " + command + ": --" + option + ": " + error.what());
  }
}

ColourMap colourMapOption(const std::string& command, const Arguments& arguments) {
  try {
    return parseColourMap(arguments.text("colour-map"));
  } catch (const std::exception& error) {
    throw UsageError("n3dmm " + command + ": --colour-map: " + error.what());
  }
}

// --principal K,S: a direction index below the latent size and a finite number of standard deviations.
std::pair<int, double> principalOption(const std::string& text, int latentSize) {
  const size_t comma = text.find(',');
  const auto fail = [&]() {
    return UsageError("n3dmm export: --principal: expected K,S with K a direction from 0 to " +
                      std::to_string(latentSize - 1) + " and S standard deviations (e.g. 0,3 or 2,-3), got '" +
                      text + "'");
  };
  if (comma == std::string::npos) throw fail();
  const std::string directionText = text.substr(0, comma), sigmaText = text.substr(comma + 1);
  if (directionText.empty() || directionText.size() > 6 ||
      directionText.find_first_not_of("0123456789") != std::string::npos) {
    throw fail();
  }
  const int direction = std::stoi(directionText);
  size_t used = 0;
  double sigmas = 0;
  try {
    sigmas = std::stod(sigmaText, &used);
  } catch (const std::exception&) {
    throw fail();
  }
  if (used != sigmaText.size() || !std::isfinite(sigmas) || direction >= latentSize) throw fail();
  return {direction, sigmas};
}

std::string numberText(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

// The Gaussian of the file's training codes (the sliders' units), for --principal, --random and --sweep.
LatentGaussian trainingGaussian(const MorphableModel& model, const std::string& modelPath) {
  if (!model.checkpoint().autoencoder) throw std::runtime_error(modelPath + ": holds no autoencoder");
  return LatentGaussian::fromStatistics(model.checkpoint().autoencoder->latentStatistics);
}

ExportInfo exportInfoOf(const MorphableModel& model, const std::string& modelPath) {
  ExportInfo info;
  info.generator = generatorName();
  info.modelMetadata = model.checkpoint().metadata;
  info.properties.emplace_back("model", std::filesystem::path(modelPath).filename().string());
  return info;
}

// The usage errors of export, before any file is read.
void checkExportOptions(const Arguments& arguments, const std::filesystem::path& out) {
  const int sources = int{arguments.has("z")} + int{arguments.has("sample")} + int{arguments.has("random")} +
                      int{arguments.has("principal")};
  if (sources != 1) {
    throw UsageError("n3dmm export: give exactly one of --z CODE, --sample SPLIT:I, --random and --principal K,S");
  }
  const std::string colours = arguments.text("colors");
  if (colours != "none" && colours != "error") {
    throw UsageError("n3dmm export: --colors: expected none or error, got '" + colours + "'");
  }
  if (colours == "error" && !arguments.has("sample")) {
    throw UsageError(
        "n3dmm export: --colors error needs a ground truth to measure the error against: use --sample test:I "
        "(with --data) or --sample bundled:I; a --z or --random code has none");
  }
  if (arguments.has("ground-truth") && !arguments.has("sample")) {
    throw UsageError("n3dmm export: --ground-truth needs --sample");
  }
  colourMapOption("export", arguments);
  try {
    exportFormatForPath(out);
  } catch (const std::exception& error) {
    throw UsageError(std::string("n3dmm export: --out: ") + error.what());
  }
}

// --sample: the sample's reconstruction (or itself), with its error as colours when --colors error.
ExportMesh sampleExportMesh(const Arguments& arguments, MorphableModel& model, ExportInfo& info,
                            std::string& summary) {
  const std::string ref = arguments.text("sample");
  SampleResolver resolver("export", arguments, model.checkpoint());
  const std::vector<float> truth = resolver.positions("sample", ref);
  ReconstructionHeatmap reconstruction = reconstructionHeatmap(model, truth.data());
  const bool groundTruth = arguments.has("ground-truth");
  info.name = ref + (groundTruth ? " (ground truth)" : " (reconstruction)");
  info.properties.emplace_back("source", ref);
  info.properties.emplace_back("positions", groundTruth ? "ground truth" : "network reconstruction");
  info.properties.emplace_back("latent_code", formatCode(reconstruction.code));
  float meanError = 0, largest = 0;
  for (float e : reconstruction.errors) {
    meanError += e / static_cast<float>(reconstruction.errors.size());
    largest = std::max(largest, e);
  }
  info.properties.emplace_back("mean_error", numberText(meanError));
  std::vector<float> positions = groundTruth ? truth : std::move(reconstruction.reconstruction);
  const std::vector<Triangle>& triangles = model.checkpoint().templateMesh.triangles;
  if (arguments.text("colors") != "error") {
    summary = "mean error " + numberText(meanError) + ", no colours";
    return makeExportMesh(std::move(positions), triangles);
  }
  const ColourMap colourMap = colourMapOption("export", arguments);
  const float high = arguments.has("error-max") ? static_cast<float>(arguments.number("error-max", 1e-9, 1e9))
                                                : (largest > 0 ? largest : 1.0f);
  info.properties.emplace_back("colours", "per-vertex reconstruction error");
  info.properties.emplace_back("colour_map", colourMapName(colourMap));
  info.properties.emplace_back("error_range", "0," + numberText(high));
  summary = "error colours (" + std::string(colourMapName(colourMap)) + ", 0 to " + numberText(high) +
            "; mean error " + numberText(meanError) + ")";
  return makeHeatmapExportMesh(std::move(positions), triangles, std::move(reconstruction.errors), 0.0f, high,
                               colourMap);
}

// --z, --principal or --random: the code to decode.
std::vector<float> exportCode(const Arguments& arguments, const MorphableModel& model, const std::string& modelPath,
                              ExportInfo& info) {
  if (arguments.has("z")) {
    info.name = "decoded code";
    info.properties.emplace_back("source", "latent code");
    return parseCodeOption("export", "z", arguments.text("z"), model.latentSize());
  }
  if (arguments.has("principal")) {
    const auto [direction, sigmas] = principalOption(arguments.text("principal"), model.latentSize());
    const LatentGaussian gaussian = trainingGaussian(model, modelPath);
    std::vector<float> along(static_cast<size_t>(model.latentSize()), 0.0f);
    along[static_cast<size_t>(direction)] = static_cast<float>(sigmas);
    info.name = "principal direction " + std::to_string(direction) + " at " + numberText(sigmas) + " sigma";
    info.properties.emplace_back("source", info.name + " of the training codes");
    return gaussian.codeFromPrincipalSigmas(along);
  }
  const auto seed = static_cast<uint64_t>(arguments.integer("seed", 0, 1LL << 62));
  const LatentGaussian gaussian = trainingGaussian(model, modelPath);
  Random random(seed);
  info.name = "random code (seed " + std::to_string(seed) + ")";
  info.properties.emplace_back("source", "random code from the training codes' Gaussian, seed " + std::to_string(seed));
  return gaussian.sample(random);
}

// The mesh written as the format asks: with --turntable a glTF rotation animation, else the file itself.
void writeExportFile(const Arguments& arguments, const std::filesystem::path& out, const ExportMesh& mesh,
                     ExportInfo& info, std::string& summary) {
  if (!arguments.has("turntable")) {
    exportMesh(out, mesh, info);
    return;
  }
  const ExportFormat format = exportFormatForPath(out);
  if (format != ExportFormat::Glb && format != ExportFormat::Gltf) {
    throw UsageError("n3dmm export: --turntable: an animation needs glTF (.glb or .gltf), not " + out.string());
  }
  const auto seconds = static_cast<float>(arguments.number("turntable", 0.1, 3600.0));
  info.properties.emplace_back("turntable_seconds", numberText(seconds));
  writeTurntableGltf(out, mesh, seconds, info);
  summary += "; one turn every " + numberText(seconds) + " s";
}

// The usage errors of export-walk, before any file is read.
void checkWalkOptions(const Arguments& arguments, const std::filesystem::path& out) {
  try {
    const ExportFormat format = exportFormatForPath(out);
    if (format != ExportFormat::Glb && format != ExportFormat::Gltf) {
      throw std::runtime_error(out.string() + ": a walk is an animation: expected .glb or .gltf");
    }
  } catch (const std::exception& error) {
    throw UsageError(std::string("n3dmm export-walk: --out: ") + error.what());
  }
  const bool sweep = arguments.has("sweep");
  if (sweep == arguments.has("to")) {
    throw UsageError("n3dmm export-walk: give either --to B (interpolation from --from) or --sweep DIM");
  }
  if (!sweep && !arguments.has("from")) throw UsageError("n3dmm export-walk: --from A is required with --to");
  const std::string interpolation = arguments.text("interpolation");
  if (interpolation != "linear" && interpolation != "step") {
    throw UsageError("n3dmm export-walk: --interpolation: expected linear or step, got '" + interpolation + "'");
  }
  const std::string basisName = arguments.text("basis");
  if (basisName != "axes" && basisName != "principal") {
    throw UsageError("n3dmm export-walk: --basis: expected axes or principal, got '" + basisName + "'");
  }
}

// --range LOW,HIGH: two different finite numbers of standard deviations.
std::pair<float, float> sweepRangeOption(const std::string& text) {
  const size_t comma = text.find(',');
  char* end = nullptr;
  const std::string lowText = text.substr(0, comma);
  const std::string highText = comma == std::string::npos ? std::string() : text.substr(comma + 1);
  const float low = std::strtof(lowText.c_str(), &end);
  const bool lowOk = !lowText.empty() && *end == '\0';
  const float high = std::strtof(highText.c_str(), &end);
  const bool highOk = !highText.empty() && *end == '\0';
  if (!lowOk || !highOk || !std::isfinite(low) || !std::isfinite(high) || low == high) {
    throw UsageError("n3dmm export-walk: --range: expected LOW,HIGH (two different numbers of standard "
                     "deviations, e.g. -3,3), got '" + text + "'");
  }
  return {low, high};
}

// A walk's frames before decoding: their codes and names.
struct WalkFrames {
  std::vector<std::vector<float>> codes;
  std::vector<std::string> names;
};

// A latent code given as numbers or as a sample reference (encoded by the network).
using CodeOption = std::function<std::vector<float>(const std::string& option)>;

WalkFrames sweepFrames(const Arguments& arguments, const MorphableModel& model, const std::string& modelPath,
                       const CodeOption& codeOf, int steps, ExportInfo& info) {
  const int dimension = static_cast<int>(arguments.integer("sweep", 0, model.latentSize() - 1));
  const auto [low, high] = sweepRangeOption(arguments.text("range"));
  const LatentGaussian gaussian = trainingGaussian(model, modelPath);
  const std::vector<float> centre = arguments.has("from") ? codeOf("from") : gaussian.mean;
  const std::string basisName = arguments.text("basis");
  const SweepBasis basis = basisName == "axes" ? SweepBasis::Axes : SweepBasis::Principal;
  WalkFrames frames;
  frames.codes = sweepWalkCodes(gaussian, basis, dimension, low, high, steps, centre);
  const std::string slider = (basis == SweepBasis::Axes ? "z" : "pc") + std::to_string(dimension);
  for (int k = 0; k < steps; ++k) {
    const float sigma = low + (high - low) * static_cast<float>(k) / static_cast<float>(steps - 1);
    frames.names.push_back(slider + " " + numberText(sigma) + " sd");
  }
  info.name = "sweep of " + slider;
  info.properties.emplace_back("walk", "sweep of slider " + slider + " (" + basisName + " basis) from " +
                                           numberText(low) + " to " + numberText(high) + " standard deviations");
  info.properties.emplace_back("centre", arguments.has("from") ? arguments.text("from") : "mean code");
  return frames;
}

WalkFrames interpolationFrames(const Arguments& arguments, const CodeOption& codeOf, int steps, ExportInfo& info) {
  const std::vector<float> from = codeOf("from");
  const std::vector<float> to = codeOf("to");
  WalkFrames frames;
  frames.codes = interpolationWalkCodes(from, to, steps);
  for (int k = 0; k < steps; ++k) frames.names.push_back("alpha " + numberText(static_cast<double>(k) / (steps - 1)));
  const std::string fromName = isSampleRef(arguments.text("from")) ? arguments.text("from") : "code A";
  const std::string toName = isSampleRef(arguments.text("to")) ? arguments.text("to") : "code B";
  info.name = fromName + " to " + toName;
  info.properties.emplace_back("walk", "interpolation from " + fromName + " to " + toName);
  info.properties.emplace_back("from_code", formatCode(from));
  info.properties.emplace_back("to_code", formatCode(to));
  return frames;
}

}  // namespace

int runExport(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "export",
                       "Writes one mesh of a model: a decoded code (--z), a random code (--random) or a dataset\n"
                       "sample's network reconstruction (--sample), with normals and optionally the per-vertex\n"
                       "reconstruction error as heatmap colours (PLY also stores the raw error as 'quality',\n"
                       "glTF as the _ERROR attribute).",
                       kExportOptions)) {
    return 0;
  }
  const Arguments arguments("export", kExportOptions, words);
  const std::string modelPath = arguments.requiredText("model");
  const std::filesystem::path out = arguments.requiredText("out");
  checkExportOptions(arguments, out);

  MorphableModel model = MorphableModel::load(modelPath);
  ExportInfo info = exportInfoOf(model, modelPath);
  ExportMesh mesh;
  std::string summary;
  if (arguments.has("sample")) {
    mesh = sampleExportMesh(arguments, model, info, summary);
  } else {
    const std::vector<float> code = exportCode(arguments, model, modelPath, info);
    info.properties.emplace_back("latent_code", formatCode(code));
    mesh = makeExportMesh(model.decode(code.data(), 1), model.checkpoint().templateMesh.triangles);
    summary = "no colours";
  }
  const ExportScale scale = exportScaleFor(exportFormatForPath(out), metadataValue(model.checkpoint().metadata, "units"),
                                          scaleOption(arguments));
  scaleCoordinates(mesh.positions, scale.factor);
  info.properties.emplace_back("scale", scale.description);
  writeExportFile(arguments, out, mesh, info, summary);
  std::printf("wrote %s (%zu vertices, %zu triangles, %s; scale %s)\n", out.c_str(), mesh.vertexCount(),
              mesh.triangles.size(), summary.c_str(), scale.description.c_str());
  if (exportFormatForPath(out) == ExportFormat::Gltf) std::printf("wrote %s\n", gltfBufferPath(out).c_str());
  return 0;
}

int runExportWalk(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "export-walk",
                       "Bakes a latent walk into one glTF: interpolation from --from to --to, or a sweep of one\n"
                       "slider (--sweep DIM --range LOW,HIGH), decoded into --steps frames. The base mesh is the\n"
                       "first frame, every frame is a morph target, and an animation plays them in order.",
                       kExportWalkOptions)) {
    return 0;
  }
  const auto start = std::chrono::steady_clock::now();
  const Arguments arguments("export-walk", kExportWalkOptions, words);
  const std::string modelPath = arguments.requiredText("model");
  const std::filesystem::path out = arguments.requiredText("out");
  checkWalkOptions(arguments, out);
  const int steps = static_cast<int>(arguments.integer("steps", 2, 1000));
  const double fps = arguments.number("fps", 1e-3, 1000);

  MorphableModel model = MorphableModel::load(modelPath);
  SampleResolver resolver("export-walk", arguments, model.checkpoint());
  const CodeOption codeOf = [&](const std::string& option) {
    const std::string text = arguments.text(option);
    if (!isSampleRef(text)) return parseCodeOption("export-walk", option, text, model.latentSize());
    const std::vector<float> truth = resolver.positions(option, text);
    return model.encode(truth.data(), 1);
  };
  ExportInfo info = exportInfoOf(model, modelPath);
  const WalkFrames frames = arguments.has("sweep") ? sweepFrames(arguments, model, modelPath, codeOf, steps, info)
                                                   : interpolationFrames(arguments, codeOf, steps, info);
  info.properties.emplace_back("frames", std::to_string(steps));
  info.properties.emplace_back("fps", numberText(fps));

  MorphWalk walk = decodeWalk(model, frames.codes, frames.names);
  walk.secondsPerFrame = static_cast<float>(1.0 / fps);
  walk.interpolation =
      arguments.text("interpolation") == "linear" ? WalkInterpolation::Linear : WalkInterpolation::Step;
  const ExportScale scale = exportScaleFor(exportFormatForPath(out), metadataValue(model.checkpoint().metadata, "units"),
                                          scaleOption(arguments));
  for (std::vector<float>& frame : walk.frames) scaleCoordinates(frame, scale.factor);
  info.properties.emplace_back("scale", scale.description);
  writeMorphWalkGltf(out, walk, info);

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::uintmax_t bytes = std::filesystem::file_size(out);
  if (exportFormatForPath(out) == ExportFormat::Gltf) bytes += std::filesystem::file_size(gltfBufferPath(out));
  std::printf("wrote %s: %d frames of %zu vertices as morph targets, %.2f MB, in %.2f s\n", out.c_str(), steps,
              model.vertexCount(), static_cast<double>(bytes) / 1e6, seconds);
  return 0;
}

}  // namespace n3dmm::cli
