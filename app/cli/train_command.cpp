#include <cctype>
#include <csignal>
#include <fstream>
#include <thread>
#include <cstdio>
#include <iostream>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "app/cli/distributed_run.h"
#include "app/cli/progress_bar.h"
#include "app/cli/training_length.h"
#include "model/data/dataset.h"
#include "model/format/checkpoint.h"
#include "model/training/training_runs.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kTrainOptions = joinedOptions(datasetOptionSpecs(), trainingLengthOptionSpecs(ConvergenceRule(), "one pass over the training split each"), joinedOptions(distributedOptionSpecs(), {}, {
    {"out", "M.n3dmm", "model file to write", ""},
    {"arch", "NAME", "architecture preset: simple, large, dilated or coma (COMA's Chebyshev network)", "simple"},
    {"operator", "NAME", "convolution: spiral or cheb (default: the preset's)", ""},
    {"cheb-order", "K", "Chebyshev polynomial order of cheb convolutions (default: the preset's, 6)", ""},
    {"spiral-order", "NAME", "training-time spiral orderings: fixed, random-per-mesh, random-per-epoch or "
                             "random-per-mesh-and-epoch (the paper's table 2 ablation)", "fixed"},
    {"latent", "D", "latent size", "16"},
    {"encoder-filters", "F,...", "custom encoder filters, one per level (overrides the preset's)", ""},
    {"decoder-filters", "F,...", "custom decoder filters, one more than levels (overrides the preset's)", ""},
    {"batch", "B", "batch size", "16"},
    {"lr", "RATE", "initial learning rate (auto: halved on each plateau; fixed epochs: x0.99 after each)", "1e-3"},
    {"weight-decay", "W", "Adam weight decay", "5e-5"},
    {"validation", "FRACTION", "share of the training split held out for validation", "0.05"},
    {"seed", "S", "seed for initialisation, validation split and shuffling", "1"},
    {"threads", "N", "CPU threads (0: all cores)", "0"},
    {"save-every", "K", "also save the model every K epochs (0: only at the end)", "10"},
    {"samples", "N", "test meshes stored in the model file for the explorer", "32"},
    {"latent-gan-steps", "N", "generator updates of the latent GAN trained on the codes once training ends "
                              "(0: none)", "12000"},
    {"resume", "", "continue the run saved in --out (optimiser and schedule included)", ""},
    {"units", "NAME", "unit of the data's coordinates, shown beside errors (default: the data folder's units.txt)", ""},
}));

std::atomic<bool> interrupted{false};
void onInterrupt(int) { interrupted.store(true); }

std::string commandLineOf(const std::vector<std::string>& words) {
  std::string text = "n3dmm train";
  for (const auto& word : words) text += " " + word;
  return text;
}

// A new run's network: the preset, or custom filters, and the convolution asked for.
Architecture architectureFrom(const Arguments& arguments) {
  Architecture architecture =
      Architecture::fromPreset(arguments.text("arch"), static_cast<int>(arguments.integer("latent", 1, 4096)));
  if (arguments.has("encoder-filters")) {
    architecture.preset = "custom";
    architecture.encoderFilters = arguments.integerList("encoder-filters", 1, 4096);
  }
  if (arguments.has("decoder-filters")) {
    architecture.preset = "custom";
    architecture.decoderFilters = arguments.integerList("decoder-filters", 1, 4096);
  }
  if (arguments.has("operator")) architecture.convolution = arguments.text("operator");
  if (arguments.has("cheb-order")) architecture.chebOrder = static_cast<int>(arguments.integer("cheb-order", 1, 20));
  architecture.validate();
  return architecture;
}

// The file --resume continues: it must hold an autoencoder.
Checkpoint resumedFile(const std::filesystem::path& out) {
  Checkpoint previous = fileToResume(out);
  if (!previous.autoencoder) throw std::runtime_error(out.string() + ": holds no autoencoder to resume");
  return previous;
}

// The run the arguments ask for. previous: the file --resume continues, whose architecture, seed and
// orderings the run keeps (and its length, unless given again).
AutoencoderRunOptions runOptionsFrom(const Arguments& arguments, const std::vector<std::string>& words,
                                     const Checkpoint* previous, TrainingLength& length) {
  AutoencoderRunOptions options;
  options.output = arguments.requiredText("out");
  TrainingOptions& training = options.training;
  training.batchSize = static_cast<int>(arguments.integer("batch", 1, 4096));
  training.learningRate = arguments.number("lr", 1e-8, 10.0);
  training.weightDecay = arguments.number("weight-decay", 0.0, 1.0);
  training.seed = static_cast<uint64_t>(arguments.integer("seed", 0, 1LL << 62));
  options.saveEveryEpochs = static_cast<int>(arguments.integer("save-every", 0, 100000));
  options.sampleCount = static_cast<size_t>(arguments.integer("samples", 0, 1000));
  options.latentGan.steps = static_cast<int>(arguments.integer("latent-gan-steps", 0, 10000000));
  if (previous) {
    options.architecture = previous->autoencoder->architecture;
    training.seed = previous->autoencoder->training.seed;
  } else {
    options.architecture = architectureFrom(arguments);
    training.spiralOrder = parseSpiralOrder(arguments.text("spiral-order"));
  }
  length = trainingLengthFrom(arguments, ConvergenceRule(), previous ? &previous->metadata : nullptr,
                              kAutoencoderLengthKey);
  training.epochs = length.epochs;
  training.convergence = length.rule;
  if (previous) {
    // The run continues with the orderings it started with.
    for (const auto& [key, value] : previous->metadata) {
      if (key == "spiral_order") training.spiralOrder = parseSpiralOrder(value);
    }
  }
  if (training.spiralOrder != SpiralOrder::Fixed && !options.architecture.usesSpirals()) {
    throw std::invalid_argument("--spiral-order " + spiralOrderName(training.spiralOrder) +
                                " needs spiral convolutions (the network uses " +
                                options.architecture.convolution + ")");
  }
  options.metadata = {{"command_line", commandLineOf(words)},
                      {"n3dmm_version", N3DMM_VERSION},
                      {"spiral_order", spiralOrderName(training.spiralOrder)},
                      length.metadata(kAutoencoderLengthKey)};
  if (const std::string units = dataUnits(arguments); !units.empty()) options.metadata.emplace_back("units", units);
  return options;
}

void printRunHeader(AutoencoderRun& run, const TrainingLength& length, bool resumed) {
  if (resumed) {
    std::printf("resuming at epoch %lld, training %s\n", static_cast<long long>(run.trainer().schedule().epoch + 1),
                length.description().c_str());
  } else {
    std::printf("training %s\n", length.description().c_str());
  }
  const Architecture& architecture = run.options().architecture;
  std::printf("network: %s preset, %s convolutions, latent %d, %lld parameters, %s spiral order; %d threads\n",
              architecture.preset.c_str(), architecture.convolution.c_str(), architecture.latentSize,
              static_cast<long long>(parameterCount(*run.trainer().network())),
              spiralOrderName(run.options().training.spiralOrder).c_str(), torch::get_num_threads());
}

// The final save of a finished run, with the latent GAN trained on the codes (Ctrl+C ends that early and
// keeps the generator so far; the file is still written whole).
ModelEvaluation saveFinishedRun(AutoencoderRun& run) {
  const int total = run.options().latentGan.steps;
  if (total > 0 && run.writesFiles()) {
    std::printf("latent GAN: training %d generator steps on the %zu training codes\n", total,
                run.dataset().train.count);
  }
  const AutoencoderRun::Saved saved = run.save(true, [total](int step, double distance) {
    if (step % 2000 == 0 && step < total) {
      std::printf("latent GAN: step %d/%d, Wasserstein estimate %.3g\n", step, total, distance);
      std::fflush(stdout);
    }
    return !interrupted.load();
  });
  if (!saved.latentGanSummary.empty()) {
    std::printf("latent GAN: %s%s\n", saved.latentGanSummary.c_str(),
                saved.latentGanReport.steps < total ? " (stopped early by Ctrl+C; the generator so far is kept)" : "");
  }
  return saved.evaluation;
}

// Trains in stretches with a save after each; Ctrl+C and SIGTERM stop between steps.
TrainingOutcome trainWithSaves(AutoencoderRun& run) {
  const std::filesystem::path& out = run.options().output;
  ProgressBar bar(stdout);
  TrainingOutcome outcome = TrainingOutcome::Finished;
  try {
    outcome = run.train(
        interrupted, [&](const TrainingProgress& progress) { bar.update(progress); },
        [&] {
          run.save();
          // Said after the file is complete: a run killed from here on loses only the epochs after this one
          // (and a test of that waits for this line).
          bar.note("saved " + out.string() + " at epoch " + std::to_string(run.trainer().schedule().epoch) + " (" +
                   std::to_string(run.trainer().schedule().globalStep) + " steps)");
        });
  } catch (const RankLost& lost) {
    throw std::runtime_error(withResumeHint(lost, out));
  }
  bar.finish();
  return outcome;
}

}  // namespace

int runTrain(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "train",
                       "Trains a spiral autoencoder (and the PCA baseline) and writes a self-contained model file.\n"
                       "Ctrl+C stops between steps and saves; --resume continues exactly where it stopped.\n"
                       "Data-parallel across processes and machines when started by torchrun, srun or with\n"
                       "RANK, WORLD_SIZE, MASTER_ADDR and MASTER_PORT set (docs/distributed.md).",
                       kTrainOptions)) {
    return 0;
  }
  const Arguments arguments("train", kTrainOptions, words);
  const std::filesystem::path out = arguments.requiredText("out");
  requireOutputFile(out);
  const DistributedRun distributed = joinDistributedRun(arguments);
  setTorchThreads(arguments, distributed.launch);
  const double validationFraction = arguments.number("validation", 0.0, 0.5);
  const std::optional<Checkpoint> previous =
      arguments.has("resume") ? std::optional(resumedFile(out)) : std::nullopt;
  TrainingLength length;
  AutoencoderRunOptions options = runOptionsFrom(arguments, words, previous ? &*previous : nullptr, length);

  Dataset dataset = loadDataset(datasetSourceFrom(arguments));
  if (validationFraction > 0 && dataset.train.count >= 2) {
    splitValidation(dataset, validationFraction, options.training.seed);
  }
  std::printf("dataset: %s; %zu train, %zu validation, %zu test meshes of %zu vertices\n",
              dataset.description.c_str(), dataset.train.count, dataset.validation.count, dataset.test.count,
              dataset.vertexCount());
  if (previous && previous->templateMesh.triangles != dataset.templateMesh.triangles) {
    throw std::runtime_error(out.string() + ": was trained on a different template than " + dataset.description);
  }
  std::optional<PcaModel> pca;
  if (previous && previous->pca) pca = *previous->pca;
  AutoencoderRun run(std::make_shared<const Dataset>(std::move(dataset)), std::move(options), previous ? &previous->autoencoder->training : nullptr,
                     std::move(pca), distributed.group.get());
  printRunHeader(run, length, previous.has_value());

  interrupted.store(false);
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  const TrainingOutcome outcome = trainWithSaves(run);
  const AutoencoderTrainer& trainer = run.trainer();
  if (trainer.finished()) {
    std::printf("stopped after %lld epochs (%lld steps): %s\n", static_cast<long long>(trainer.schedule().epoch),
                static_cast<long long>(trainer.schedule().globalStep), trainer.stopReason().c_str());
  }
  // The handlers stay for the final save: Ctrl+C during its latent GAN ends that early.
  const ModelEvaluation evaluation =
      outcome == TrainingOutcome::Finished ? saveFinishedRun(run) : run.save().evaluation;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::printf("test error (mean per-vertex euclidean, data units): network %.4f (median %.4f), PCA %.4f (median %.4f)\n",
              evaluation.network.mean, evaluation.network.median, evaluation.pca.mean, evaluation.pca.median);
  if (outcome == TrainingOutcome::Cancelled) {
    std::printf("interrupted: saved %s at epoch %lld (continue with --resume)\n", out.c_str(),
                static_cast<long long>(trainer.schedule().epoch + 1));
    return 130;
  }
  if (outcome == TrainingOutcome::NonFinite) {
    std::fprintf(stderr, "n3dmm train: %s; saved %s\n", trainer.lastError().c_str(), out.c_str());
    return 1;
  }
  std::printf("saved %s\n", out.c_str());
  return 0;
}

}  // namespace n3dmm::cli
