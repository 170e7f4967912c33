#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "app/cli/distributed_run.h"
#include "app/cli/progress_bar.h"
#include "app/cli/training_length.h"
#include "model/core/atomic_file.h"
#include "model/data/dataset.h"
#include "model/training/autoencoder_trainer.h"
#include "model/format/checkpoint.h"
#include "model/io/comparison.h"
#include "model/training/model_export.h"
#include "model/inference/morphable_model.h"
#include "model/metrics/reconstruction_error.h"
#include "model/training/training_stretches.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kCompareOptions = joinedOptions(datasetOptionSpecs(), trainingLengthOptionSpecs(ConvergenceRule(), "per network"), {
    {"out", "DIR", "report folder: results.csv, results.md, error_vs_latent.png, models/", ""},
    {"latent", "D,...", "latent sizes", "8,16,32"},
    {"operators", "NAME,...", "convolutions to train with the fixed spiral ordering: spiral, cheb", "spiral,cheb"},
    {"spiral-orders", "NAME,...", "further spiral networks with these training orderings (fixed, random-per-mesh, "
                                  "random-per-epoch, random-per-mesh-and-epoch)", ""},
    {"arch", "NAME", "filters and levels of every network: simple (COMA's, as the coma preset), large or dilated", "simple"},
    {"batch", "B", "batch size", "16"},
    {"lr", "RATE", "initial learning rate (auto: halved on each plateau; fixed epochs: x0.99 after each)", "1e-3"},
    {"validation", "FRACTION", "share of the training split held out for validation", "0.05"},
    {"seed", "S", "seed of every run (initialisation, split, shuffling, orderings)", "1"},
    {"threads", "N", "CPU threads (0: all cores)", "0"},
    {"save-every", "K", "also save each network every K epochs, so that a stopped comparison resumes its row there (0: only at the end)", "10"},
    {"retrain", "", "train every configuration again instead of reusing rows of an existing results.csv or saved runs", ""},
    {"units", "NAME", "unit of the data's coordinates (default: the data folder's units.txt)", ""},
});

const char* const kComparisonSettingsKey = "comparison_settings";

std::atomic<bool> interrupted{false};
void onInterrupt(int) { interrupted.store(true); }

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

// The saved run of a row that was stopped mid-training (or finished after the CSV was last written), if
// the file is one of this comparison's: same settings, method, latent size and template. Anything else in
// its place is trained afresh and overwritten.
std::optional<TrainingState> resumableRun(const std::filesystem::path& path, const std::string& rowSettings,
                                          const Dataset& dataset) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  try {
    const Checkpoint saved = loadCheckpoint(path);
    const bool sameSettings = metadataValue(saved.metadata, kComparisonSettingsKey) == rowSettings;
    if (saved.autoencoder && sameSettings && saved.templateMesh.triangles == dataset.templateMesh.triangles) {
      return saved.autoencoder->training;
    }
    std::printf("%s: saved with other settings; training afresh\n", path.c_str());
  } catch (const std::exception& error) {
    std::printf("%s: not resumable (%s); training afresh\n", path.c_str(), error.what());
  }
  return std::nullopt;
}

std::string fileStem(const ComparisonMethod& method, int latent) {
  std::string stem = method.name;
  for (char& c : stem) {
    if (c == ' ') c = '-';
  }
  return stem + "-d" + std::to_string(latent);
}

}  // namespace

int runCompare(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "compare",
                       "Trains every method at every latent size on one dataset and writes the comparison: a CSV, a\n"
                       "Markdown table and a plot of test error against latent size (the paper's figure), plus each\n"
                       "trained model. Rows of an existing results.csv with the same length and seed are reused, and a\n"
                       "network stopped mid-training resumes from its saved model (every --save-every epochs and on\n"
                       "Ctrl+C), so an interrupted comparison continues where it stopped.",
                       kCompareOptions)) {
    return 0;
  }
  const Arguments arguments("compare", kCompareOptions, words);
  const std::filesystem::path out = arguments.requiredText("out");
  const std::vector<int> latents = arguments.integerList("latent", 1, 4096);
  std::vector<SpiralOrder> orders;
  for (const std::string& name : splitList(arguments.text("spiral-orders"))) orders.push_back(parseSpiralOrder(name));
  const std::vector<ComparisonMethod> methods = comparisonMethods(splitList(arguments.text("operators")), orders);
  const std::string preset = arguments.text("arch");
  Architecture::fromPreset(preset, latents.front());  // refuses an unknown preset before any work
  if (preset == "coma") {
    throw UsageError("n3dmm compare: --arch: coma is the simple preset with Chebyshev convolutions; give --arch "
                     "simple and the convolutions with --operators");
  }
  TrainingOptions options;
  const TrainingLength length = trainingLengthFrom(arguments, ConvergenceRule(), nullptr, kAutoencoderLengthKey);
  options.epochs = length.epochs;
  options.convergence = length.rule;
  options.batchSize = static_cast<int>(arguments.integer("batch", 1, 4096));
  options.learningRate = arguments.number("lr", 1e-8, 10.0);
  options.seed = static_cast<uint64_t>(arguments.integer("seed", 0, 1LL << 62));
  const double validationFraction = arguments.number("validation", 0.0, 0.5);
  const int saveEvery = static_cast<int>(arguments.integer("save-every", 0, 100000));
  const bool retrain = arguments.has("retrain");
  setTorchThreads(arguments);
  const std::string units = dataUnits(arguments);

  Dataset dataset = loadDataset(datasetSourceFrom(arguments));
  if (dataset.test.count == 0) throw std::runtime_error(dataset.description + ": has no test meshes to compare on");
  if (validationFraction > 0 && dataset.train.count >= 2) splitValidation(dataset, validationFraction, options.seed);
  std::filesystem::create_directories(out / "models");

  std::vector<ComparisonRow> rows;
  const std::filesystem::path csvPath = out / "results.csv";
  if (!retrain && std::filesystem::exists(csvPath)) {
    std::ifstream file(csvPath, std::ios::binary);
    std::stringstream text;
    text << file.rdbuf();
    for (const ComparisonRow& row : parseComparisonCsv(text.str(), csvPath.string())) {
      const bool sameLength = options.epochs > 0 ? !row.untilConvergence && row.epochs == options.epochs
                                                 : row.untilConvergence;
      const bool current = row.seed == options.seed && (row.method == "PCA" || sameLength);
      if (current) rows.push_back(row);
    }
  }
  auto existing = [&](const std::string& method, int latent) {
    for (const ComparisonRow& row : rows) {
      if (row.method == method && row.latentSize == latent) return true;
    }
    return false;
  };
  std::ostringstream settings;
  settings << "Dataset " << dataset.description << ": " << dataset.train.count << " training, " << dataset.validation.count
           << " validation, " << dataset.test.count << " test meshes. Every network: the " << preset
           << " preset's filters, trained " << length.description() << ", batch " << options.batchSize
           << ", Adam lr " << options.learningRate
           << (options.epochs > 0 ? " (x0.99 per epoch)" : " (halved on each plateau)") << ", seed " << options.seed
           << "; the weights of the best validation epoch. Chebyshev networks use K = 6.";
  auto writeReport = [&] {
    const auto writeText = [](const std::filesystem::path& path, const std::string& text) {
      writeFileAtomically(path, [&](std::ostream& stream) { stream << text; });
    };
    writeText(csvPath, comparisonCsv(rows));
    writeText(out / "results.md", comparisonMarkdown(rows, methods, units, settings.str()));
    const RgbImage plot = renderLinePlot(
        comparisonPlot(rows, methods, units,
                       "Test error by latent size (" +
                           (options.epochs > 0 ? std::to_string(options.epochs) + " epochs" : std::string("trained until convergence")) + ")"),
        960, 600);
    savePng(out / "error_vs_latent.png", plot);
  };

  // Every network normalises by the training split the same way: PCA is fitted once per latent size, on demand,
  // and serves that size's row and every network's model file.
  const Normalisation normalisation = Normalisation::fit(dataset.train, dataset.vertexCount());
  interrupted.store(false);
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  for (int latent : latents) {
    std::optional<PcaModel> pca;
    auto pcaOfLatent = [&]() -> const PcaModel& {
      if (!pca) pca = fitPcaBaseline(dataset, normalisation, latent);
      return *pca;
    };
    for (const ComparisonMethod& method : methods) {
      if (existing(method.name, latent)) {
        std::printf("%-34s d=%-3d reused from %s\n", method.name.c_str(), latent, csvPath.c_str());
        continue;
      }
      ComparisonRow row;
      row.method = method.name;
      row.latentSize = latent;
      row.seed = options.seed;
      if (method.isPca()) {
        const std::vector<float> codes =
            pcaEncodeMeshes(pcaOfLatent(), normalisation, dataset.test.positions.data(), dataset.test.count);
        const std::vector<float> reconstruction =
            pcaDecodeCodes(pcaOfLatent(), normalisation, codes.data(), dataset.test.count);
        const ReconstructionErrors errors = reconstructionErrors(
            dataset.test.positions.data(), reconstruction.data(), dataset.test.count, dataset.vertexCount());
        row.parameters = pcaOfLatent().components.numel();
        row.meanError = errors.mean;
        row.medianError = errors.median;
      } else {
        Architecture architecture = Architecture::fromPreset(preset, latent);
        architecture.convolution = method.convolution;
        if (method.convolution == "cheb" && preset == "simple") architecture.preset = "coma";
        TrainingOptions runOptions = options;
        runOptions.spiralOrder = method.spiralOrder;
        AutoencoderTrainer trainer(dataset, architecture, runOptions);
        row.parameters = parameterCount(*trainer.network());
        row.untilConvergence = options.epochs == 0;
        std::printf("%-34s d=%-3d %lld parameters\n", method.name.c_str(), latent, static_cast<long long>(row.parameters));
        const std::filesystem::path modelPath = out / "models" / (fileStem(method, latent) + ".n3dmm");
        const std::string rowSettings =
            settings.str() + " Method " + method.name + ", latent size " + std::to_string(latent) + ".";
        if (std::optional<TrainingState> saved = retrain ? std::nullopt : resumableRun(modelPath, rowSettings, dataset)) {
          trainer.resumeFrom(*saved);
          std::printf("%-34s d=%-3d resuming %s at epoch %lld\n", method.name.c_str(), latent, modelPath.c_str(),
                      static_cast<long long>(trainer.schedule().epoch + 1));
        }
        std::vector<std::pair<std::string, std::string>> metadata = {
            {"command_line", "n3dmm compare"}, {"n3dmm_version", N3DMM_VERSION},
            {"spiral_order", spiralOrderName(method.spiralOrder)}, length.metadata(kAutoencoderLengthKey),
            {kComparisonSettingsKey, rowSettings}};
        if (!units.empty()) metadata.emplace_back("units", units);
        auto save = [&] {
          std::vector<std::pair<std::string, std::string>> fileMetadata = metadata;
          if (trainer.finished()) fileMetadata.emplace_back("stop_reason", trainer.stopReason());
          auto [checkpoint, evaluation] = exportModel(trainer, dataset, pcaOfLatent(), 8, fileMetadata);
          saveCheckpoint(modelPath, checkpoint);
          return evaluation;
        };
        ProgressBar bar(stdout);
        const TrainingOutcome outcome = trainInStretches(
            trainer, saveEvery, interrupted, [&](const TrainingProgress& progress) { bar.update(progress); },
            [&] {
              save();
              bar.note("saved " + modelPath.string() + " at epoch " + std::to_string(trainer.schedule().epoch));
            });
        bar.finish();
        if (outcome == TrainingOutcome::Cancelled) {
          save();
          std::printf("interrupted: %s keeps the finished rows and %s the run so far (run the same command to "
                      "continue)\n", csvPath.c_str(), modelPath.c_str());
          return 130;
        }
        if (outcome == TrainingOutcome::NonFinite) throw std::runtime_error(method.name + ": " + trainer.lastError());
        const ModelEvaluation evaluation = save();
        row.meanError = evaluation.network.mean;
        row.medianError = evaluation.network.median;
        row.seconds = trainer.schedule().secondsTrained;
        row.epochs = static_cast<int>(trainer.schedule().epoch);
        std::printf("%-34s d=%-3d stopped after %d epochs: %s\n", method.name.c_str(), latent, row.epochs,
                    trainer.stopReason().c_str());
      }
      std::printf("%-34s d=%-3d test error %.4f %s (median %.4f)\n", method.name.c_str(), latent, row.meanError,
                  units.c_str(), row.medianError);
      rows.push_back(row);
      writeReport();
    }
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  writeReport();
  std::printf("wrote %s, %s and %s\n", csvPath.c_str(), (out / "results.md").c_str(), (out / "error_vs_latent.png").c_str());
  return 0;
}

}  // namespace n3dmm::cli
