#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "app/cli/distributed_run.h"
#include "app/cli/progress_bar.h"
#include "app/cli/training_length.h"
#include "model/core/atomic_file.h"
#include "model/data/dataset.h"
#include "model/format/checkpoint.h"
#include "model/io/comparison.h"
#include "model/inference/morphable_model.h"
#include "model/metrics/reconstruction_error.h"
#include "model/training/training_runs.h"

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
    {"seed", "S,...", "seeds: every configuration trains once per seed (initialisation, validation split, shuffling, "
                      "orderings); a cell of several seeds reports their mean and range", "1"},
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

// spiral-d8 for seed 1 (the default), spiral-d8-seed2 for seed 2.
std::string fileStem(const ComparisonMethod& method, int latent, uint64_t seed) {
  std::string stem = method.name;
  for (char& c : stem) {
    if (c == ' ') c = '-';
  }
  return stem + "-d" + std::to_string(latent) + (seed == 1 ? "" : "-seed" + std::to_string(seed));
}

// What the command line asks every row of the comparison to be.
struct CompareSetup {
  std::filesystem::path out;
  std::vector<int> latents;
  std::vector<ComparisonMethod> methods;
  std::string preset;
  TrainingLength length;
  TrainingOptions training;  // of every network (each method sets its spiral ordering, each seed its seed)
  std::vector<uint64_t> seeds;
  double validationFraction = 0.05;
  int saveEvery = 10;
  bool retrain = false;
  std::string units;
};

CompareSetup compareSetupFrom(const Arguments& arguments) {
  CompareSetup setup;
  setup.out = arguments.requiredText("out");
  setup.latents = arguments.integerList("latent", 1, 4096);
  std::vector<SpiralOrder> orders;
  for (const std::string& name : splitList(arguments.text("spiral-orders"))) orders.push_back(parseSpiralOrder(name));
  setup.methods = comparisonMethods(splitList(arguments.text("operators")), orders);
  setup.preset = arguments.text("arch");
  Architecture::fromPreset(setup.preset, setup.latents.front());  // refuses an unknown preset before any work
  if (setup.preset == "coma") {
    throw UsageError("n3dmm compare: --arch: coma is the simple preset with Chebyshev convolutions; give --arch "
                     "simple and the convolutions with --operators");
  }
  setup.length = trainingLengthFrom(arguments, ConvergenceRule(), nullptr, kAutoencoderLengthKey);
  TrainingOptions& training = setup.training;
  training.epochs = setup.length.epochs;
  training.convergence = setup.length.rule;
  training.batchSize = static_cast<int>(arguments.integer("batch", 1, 4096));
  training.learningRate = arguments.number("lr", 1e-8, 10.0);
  for (int seed : arguments.integerList("seed", 0, std::numeric_limits<int>::max())) {
    if (std::find(setup.seeds.begin(), setup.seeds.end(), seed) != setup.seeds.end()) {
      throw UsageError("n3dmm compare: --seed: " + std::to_string(seed) + " is listed twice");
    }
    setup.seeds.push_back(static_cast<uint64_t>(seed));
  }
  setup.validationFraction = arguments.number("validation", 0.0, 0.5);
  setup.saveEvery = static_cast<int>(arguments.integer("save-every", 0, 100000));
  setup.retrain = arguments.has("retrain");
  setup.units = dataUnits(arguments);
  return setup;
}

// The comparison's rows: those reported (reused or measured in this run) and those of other seeds or lengths
// that results.csv keeps.
struct ComparisonTable {
  std::vector<ComparisonRow> reported, kept;
  bool has(const std::string& method, int latent, uint64_t seed) const {
    for (const ComparisonRow& row : reported) {
      if (row.method == method && row.latentSize == latent && row.seed == seed) return true;
    }
    return false;
  }
};

// The rows of an existing results.csv: those of this comparison's length and seeds are reused and reported
// (none with --retrain); the others are kept in the file as they are.
ComparisonTable existingRows(const std::filesystem::path& csvPath, const CompareSetup& setup) {
  ComparisonTable existing;
  if (!std::filesystem::exists(csvPath)) return existing;
  std::ifstream file(csvPath, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  const TrainingOptions& training = setup.training;
  for (const ComparisonRow& row : parseComparisonCsv(text.str(), csvPath.string())) {
    const bool sameLength =
        training.epochs > 0 ? !row.untilConvergence && row.epochs == training.epochs : row.untilConvergence;
    const bool ofSeeds = std::find(setup.seeds.begin(), setup.seeds.end(), row.seed) != setup.seeds.end();
    const bool current = ofSeeds && (row.method == "PCA" || sameLength);
    if (!current) {
      existing.kept.push_back(row);
    } else if (!setup.retrain) {
      existing.reported.push_back(row);
    }
  }
  return existing;
}

// The report's settings paragraph for `seeds` ("seed 2", "seeds 1, 2"); for one seed, with the method and latent
// size, what a saved run must match to resume.
std::string comparisonSettings(const Dataset& dataset, const CompareSetup& setup, const std::string& seeds) {
  const TrainingOptions& training = setup.training;
  std::ostringstream settings;
  settings << "Dataset " << dataset.description << ": " << dataset.train.count << " training, "
           << dataset.validation.count << " validation, " << dataset.test.count
           << " test meshes. Every network: the " << setup.preset << " preset's filters, trained "
           << setup.length.description() << ", batch " << training.batchSize << ", Adam lr " << training.learningRate
           << (training.epochs > 0 ? " (x0.99 per epoch)" : " (halved on each plateau)") << ", " << seeds
           << "; the weights of the best validation epoch. Chebyshev networks use K = 6.";
  return settings.str();
}

std::string seedsText(const std::vector<uint64_t>& seeds) {
  std::string text = seeds.size() == 1 ? "seed " : "seeds ";
  for (size_t i = 0; i < seeds.size(); ++i) text += (i ? ", " : "") + std::to_string(seeds[i]);
  return text;
}

// Whether every method's cell at every latent size holds a row of each of `seeds` seeds.
bool everyCellHasEverySeed(const std::vector<ComparisonRow>& rows, size_t seeds) {
  for (const ComparisonRow& row : rows) {
    if (static_cast<size_t>(summariseSeeds(rows, row.method, row.latentSize).seeds) < seeds) return false;
  }
  return true;
}

void writeReport(const CompareSetup& setup, const ComparisonTable& table, const std::string& settings) {
  const auto writeText = [](const std::filesystem::path& path, const std::string& text) {
    writeFileAtomically(path, [&](std::ostream& stream) { stream << text; });
  };
  const std::vector<ComparisonRow>& rows = table.reported;
  std::vector<ComparisonRow> everyRow = table.kept;
  everyRow.insert(everyRow.end(), rows.begin(), rows.end());
  writeText(setup.out / "results.csv", comparisonCsv(everyRow));
  writeText(setup.out / "results.md", comparisonMarkdown(rows, setup.methods, setup.units, settings));
  std::string length = setup.training.epochs > 0 ? std::to_string(setup.training.epochs) + " epochs"
                                                 : std::string("trained until convergence");
  if (setup.seeds.size() > 1) {
    // A cell short of some seeds (a comparison grown by seeds at some sizes) averages the ones it has.
    length += everyCellHasEverySeed(rows, setup.seeds.size()) ? "; mean of " + seedsText(setup.seeds)
                                                               : "; " + seedsText(setup.seeds) + " where run";
  }
  const RgbImage plot =
      renderLinePlot(comparisonPlot(rows, setup.methods, setup.units, "Test error by latent size (" + length + ")"),
                     960, 600);
  savePng(setup.out / "error_vs_latent.png", plot);
}

void measurePca(ComparisonRow& row, const PcaModel& pca, const Normalisation& normalisation, const Dataset& dataset) {
  const std::vector<float> codes =
      pcaEncodeMeshes(pca, normalisation, dataset.test.positions.data(), dataset.test.count);
  const std::vector<float> reconstruction = pcaDecodeCodes(pca, normalisation, codes.data(), dataset.test.count);
  const ReconstructionErrors errors = reconstructionErrors(dataset.test.positions.data(), reconstruction.data(),
                                                           dataset.test.count, dataset.vertexCount());
  row.parameters = pca.components.numel();
  row.meanError = errors.mean;
  row.medianError = errors.median;
}

std::filesystem::path modelPathOf(const CompareSetup& setup, const ComparisonMethod& method, int latent) {
  return setup.out / "models" / (fileStem(method, latent, setup.training.seed) + ".n3dmm");
}

// The options of one network's run: its architecture, ordering, model file and metadata.
AutoencoderRunOptions networkRunOptions(const CompareSetup& setup, const ComparisonMethod& method, int latent,
                                        const std::string& rowSettings) {
  AutoencoderRunOptions options;
  options.architecture = Architecture::fromPreset(setup.preset, latent);
  options.architecture.convolution = method.convolution;
  if (method.convolution == "cheb" && setup.preset == "simple") options.architecture.preset = "coma";
  options.training = setup.training;
  options.training.spiralOrder = method.spiralOrder;
  options.output = modelPathOf(setup, method, latent);
  options.saveEveryEpochs = setup.saveEvery;
  options.sampleCount = 8;
  options.metadata = {{"command_line", "n3dmm compare"},
                      {"n3dmm_version", N3DMM_VERSION},
                      {"spiral_order", spiralOrderName(method.spiralOrder)},
                      setup.length.metadata(kAutoencoderLengthKey),
                      {kComparisonSettingsKey, rowSettings}};
  if (!setup.units.empty()) options.metadata.emplace_back("units", setup.units);
  return options;
}

// Trains (or resumes) one network and measures it into row; false when Ctrl+C stopped it (it is saved).
bool measureNetwork(ComparisonRow& row, const CompareSetup& setup, const ComparisonMethod& method, int latent,
                    const std::string& settings, const std::shared_ptr<const Dataset>& data, const PcaModel& pca) {
  const std::string rowSettings = settings + " Method " + method.name + ", latent size " + std::to_string(latent) + ".";
  AutoencoderRunOptions options = networkRunOptions(setup, method, latent, rowSettings);
  const std::filesystem::path modelPath = options.output;
  // Every row's run shares the one copy of the data.
  AutoencoderRun run(data, std::move(options), nullptr, pca);
  AutoencoderTrainer& trainer = run.trainer();
  row.parameters = parameterCount(*trainer.network());
  row.untilConvergence = setup.training.epochs == 0;
  const char* name = method.name.c_str();
  std::printf("%-34s d=%-3d %lld parameters\n", name, latent, static_cast<long long>(row.parameters));
  const std::optional<TrainingState> saved =
      setup.retrain ? std::nullopt : resumableRun(modelPath, rowSettings, *data);
  if (saved) {
    trainer.resumeFrom(*saved);
    std::printf("%-34s d=%-3d resuming %s at epoch %lld\n", name, latent, modelPath.c_str(),
                static_cast<long long>(trainer.schedule().epoch + 1));
  }
  ProgressBar bar(stdout);
  const TrainingOutcome outcome = run.train(
      interrupted, [&](const TrainingProgress& progress) { bar.update(progress); },
      [&] {
        run.save();
        bar.note("saved " + modelPath.string() + " at epoch " + std::to_string(trainer.schedule().epoch));
      });
  bar.finish();
  if (outcome == TrainingOutcome::Cancelled) {
    run.save();
    return false;
  }
  if (outcome == TrainingOutcome::NonFinite) throw std::runtime_error(method.name + ": " + trainer.lastError());
  const ModelEvaluation evaluation = run.save().evaluation;
  row.meanError = evaluation.network.mean;
  row.medianError = evaluation.network.median;
  row.seconds = trainer.schedule().secondsTrained;
  row.epochs = static_cast<int>(trainer.schedule().epoch);
  std::printf("%-34s d=%-3d stopped after %d epochs: %s\n", name, latent, row.epochs, trainer.stopReason().c_str());
  return true;
}

// Trains and measures every row of the seed in setup.training.seed that `table` lacks, on the loaded data split
// by that seed, and writes the report after each row; false when Ctrl+C stopped it (the row's run is saved).
bool compareSeed(const CompareSetup& setup, Dataset loaded, ComparisonTable& table) {
  const uint64_t seed = setup.training.seed;
  if (setup.validationFraction > 0 && loaded.train.count >= 2) splitValidation(loaded, setup.validationFraction, seed);
  const auto data = std::make_shared<const Dataset>(std::move(loaded));
  const Dataset& dataset = *data;
  const std::string settings = comparisonSettings(dataset, setup, seedsText({seed}));
  const std::string reportSettings = comparisonSettings(dataset, setup, seedsText(setup.seeds));
  const std::filesystem::path csvPath = setup.out / "results.csv";
  if (setup.seeds.size() > 1) std::printf("seed %llu\n", static_cast<unsigned long long>(seed));

  // Every network of the seed normalises by its training split the same way: PCA is fitted once per latent size,
  // on demand, and serves that size's row and every network's model file.
  const Normalisation normalisation = Normalisation::fit(dataset.train, dataset.vertexCount());
  for (int latent : setup.latents) {
    std::optional<PcaModel> pca;
    auto pcaOfLatent = [&]() -> const PcaModel& {
      if (!pca) pca = fitPcaBaseline(dataset, normalisation, latent);
      return *pca;
    };
    for (const ComparisonMethod& method : setup.methods) {
      if (table.has(method.name, latent, seed)) {
        std::printf("%-34s d=%-3d reused from %s\n", method.name.c_str(), latent, csvPath.c_str());
        continue;
      }
      ComparisonRow row;
      row.method = method.name;
      row.latentSize = latent;
      row.seed = seed;
      if (method.isPca()) {
        measurePca(row, pcaOfLatent(), normalisation, dataset);
      } else if (!measureNetwork(row, setup, method, latent, settings, data, pcaOfLatent())) {
        std::printf("interrupted: %s keeps the finished rows and %s the run so far (run the same command to "
                    "continue)\n", csvPath.c_str(), modelPathOf(setup, method, latent).c_str());
        return false;
      }
      std::printf("%-34s d=%-3d test error %.4f %s (median %.4f)\n", method.name.c_str(), latent, row.meanError,
                  setup.units.c_str(), row.medianError);
      table.reported.push_back(row);
      writeReport(setup, table, reportSettings);
    }
  }
  writeReport(setup, table, reportSettings);
  return true;
}

}  // namespace

int runCompare(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "compare",
                       "Trains every method at every latent size on one dataset and writes the comparison: a CSV, a\n"
                       "Markdown table and a plot of test error against latent size (the paper's figure), plus each\n"
                       "trained model. With several seeds every configuration trains once per seed and the report\n"
                       "gives each cell's mean and range. Rows of an existing results.csv with the same length and seed\n"
                       "are reused (rows of other seeds or lengths stay in the file), and a network stopped\n"
                       "mid-training resumes from its saved model (every --save-every epochs and on Ctrl+C), so an\n"
                       "interrupted comparison continues where it stopped.",
                       kCompareOptions)) {
    return 0;
  }
  const Arguments arguments("compare", kCompareOptions, words);
  CompareSetup setup = compareSetupFrom(arguments);
  setTorchThreads(arguments);

  Dataset loaded = loadDataset(datasetSourceFrom(arguments));
  if (loaded.test.count == 0) throw std::runtime_error(loaded.description + ": has no test meshes to compare on");
  std::filesystem::create_directories(setup.out / "models");
  const std::filesystem::path csvPath = setup.out / "results.csv";
  ComparisonTable table = existingRows(csvPath, setup);

  interrupted.store(false);
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  for (size_t i = 0; i < setup.seeds.size(); ++i) {
    setup.training.seed = setup.seeds[i];
    // The last seed takes the loaded data; the others split a copy of it.
    const bool finished =
        compareSeed(setup, i + 1 == setup.seeds.size() ? std::move(loaded) : Dataset(loaded), table);
    if (!finished) return 130;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::printf("wrote %s, %s and %s\n", csvPath.c_str(), (setup.out / "results.md").c_str(),
              (setup.out / "error_vs_latent.png").c_str());
  return 0;
}

}  // namespace n3dmm::cli
