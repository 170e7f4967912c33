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
#include "model/training/autoencoder_trainer.h"
#include "model/format/checkpoint.h"
#include "model/training/model_export.h"
#include "model/training/training_stretches.h"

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
  const bool resume = arguments.has("resume");
  const DistributedRun distributed = joinDistributedRun(arguments);
  setTorchThreads(arguments, distributed.launch);

  TrainingOptions options;
  options.batchSize = static_cast<int>(arguments.integer("batch", 1, 4096));
  options.learningRate = arguments.number("lr", 1e-8, 10.0);
  options.weightDecay = arguments.number("weight-decay", 0.0, 1.0);
  options.seed = static_cast<uint64_t>(arguments.integer("seed", 0, 1LL << 62));
  const double validationFraction = arguments.number("validation", 0.0, 0.5);
  const auto saveEvery = arguments.integer("save-every", 0, 100000);
  const auto sampleCount = static_cast<size_t>(arguments.integer("samples", 0, 1000));
  LatentGanOptions latentGan;
  latentGan.steps = static_cast<int>(arguments.integer("latent-gan-steps", 0, 10000000));

  std::optional<Checkpoint> previous;
  Architecture architecture;
  if (resume) {
    if (!std::filesystem::exists(out)) throw std::runtime_error(out.string() + ": nothing to resume (no such file)");
    previous = loadCheckpoint(out);
    if (!previous->autoencoder) throw std::runtime_error(out.string() + ": holds no autoencoder to resume");
    architecture = previous->autoencoder->architecture;
    options.seed = previous->autoencoder->training.seed;
  } else {
    architecture = Architecture::fromPreset(arguments.text("arch"), static_cast<int>(arguments.integer("latent", 1, 4096)));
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
    options.spiralOrder = parseSpiralOrder(arguments.text("spiral-order"));
  }
  const TrainingLength length = trainingLengthFrom(arguments, ConvergenceRule(), previous ? &previous->metadata : nullptr,
                                                   kAutoencoderLengthKey);
  options.epochs = length.epochs;
  options.convergence = length.rule;
  if (resume) {
    // The run continues with the orderings it started with.
    for (const auto& [key, value] : previous->metadata) {
      if (key == "spiral_order") options.spiralOrder = parseSpiralOrder(value);
    }
  }
  if (options.spiralOrder != SpiralOrder::Fixed && !architecture.usesSpirals()) {
    throw std::invalid_argument("--spiral-order " + spiralOrderName(options.spiralOrder) +
                                " needs spiral convolutions (the network uses " + architecture.convolution + ")");
  }

  Dataset dataset = loadDataset(datasetSourceFrom(arguments));
  if (validationFraction > 0 && dataset.train.count >= 2) splitValidation(dataset, validationFraction, options.seed);
  std::printf("dataset: %s; %zu train, %zu validation, %zu test meshes of %zu vertices\n",
              dataset.description.c_str(), dataset.train.count, dataset.validation.count, dataset.test.count,
              dataset.vertexCount());

  AutoencoderTrainer trainer(dataset, architecture, options);
  if (previous) {
    if (previous->templateMesh.triangles != dataset.templateMesh.triangles) {
      throw std::runtime_error(out.string() + ": was trained on a different template than " + dataset.description);
    }
    trainer.resumeFrom(previous->autoencoder->training);
    std::printf("resuming at epoch %lld, training %s\n", static_cast<long long>(trainer.schedule().epoch + 1),
                length.description().c_str());
  } else {
    std::printf("training %s\n", length.description().c_str());
  }
  std::printf("network: %s preset, %s convolutions, latent %d, %lld parameters, %s spiral order; %d threads\n",
              architecture.preset.c_str(), architecture.convolution.c_str(), architecture.latentSize,
              static_cast<long long>(parameterCount(*trainer.network())),
              spiralOrderName(options.spiralOrder).c_str(), torch::get_num_threads());

  const PcaModel pca = !distributed.isRoot()            ? PcaModel{}
                       : previous && previous->pca ? *previous->pca
                                                 : fitPcaBaseline(dataset, trainer.normalisation(), architecture.latentSize);
  std::vector<std::pair<std::string, std::string>> extra = {{"command_line", commandLineOf(words)},
                                                            {"n3dmm_version", N3DMM_VERSION},
                                                            {"spiral_order", spiralOrderName(options.spiralOrder)},
                                                            length.metadata(kAutoencoderLengthKey)};
  if (const std::string units = dataUnits(arguments); !units.empty()) extra.emplace_back("units", units);
  if (distributed.group) trainer.distribute(*distributed.group);
  // Rank 0 alone writes the file (and evaluates it); the others only train.
  // The latent GAN is trained only for the file of a finished run: interim saves and Ctrl+C stay quick.
  auto save = [&](bool withLatentGan) {
    if (!distributed.isRoot()) return ModelEvaluation{};
    std::vector<std::pair<std::string, std::string>> metadata = extra;
    if (trainer.finished()) metadata.emplace_back("stop_reason", trainer.stopReason());
    auto [checkpoint, evaluation] = exportModel(trainer, dataset, pca, sampleCount, metadata);
    if (withLatentGan && latentGan.steps > 0) {
      latentGan.seed = options.seed;
      std::printf("latent GAN: training %d generator steps on the %zu training codes\n", latentGan.steps,
                  dataset.train.count);
      const int total = latentGan.steps;
      const LatentGanReport report = addLatentGan(checkpoint, dataset, latentGan, [total](int step, double distance) {
        if (step % 2000 == 0 && step < total) {
          std::printf("latent GAN: step %d/%d, Wasserstein estimate %.3g\n", step, total, distance);
          std::fflush(stdout);
        }
        return !interrupted.load();
      });
      std::printf("latent GAN: %s%s\n", latentGanText(*checkpoint.autoencoder->latentGan, report).c_str(),
                  report.steps < total ? " (stopped early by Ctrl+C; the generator so far is kept)" : "");
    }
    saveCheckpoint(out, checkpoint);
    return evaluation;
  };

  interrupted.store(false);
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  ProgressBar bar(stdout);
  TrainingOutcome outcome = TrainingOutcome::Finished;
  try {
    outcome = trainInStretches(
        trainer, static_cast<int>(saveEvery), interrupted, [&](const TrainingProgress& progress) { bar.update(progress); },
        [&] {
          save(false);
          // Said after the file is complete: a run killed from here on loses only the epochs after this one
          // (and a test of that waits for this line).
          bar.note("saved " + out.string() + " at epoch " + std::to_string(trainer.schedule().epoch) + " (" +
                   std::to_string(trainer.schedule().globalStep) + " steps)");
        });
  } catch (const RankLost& lost) {
    throw std::runtime_error(withResumeHint(lost, out));
  }
  bar.finish();
  if (trainer.finished()) {
    std::printf("stopped after %lld epochs (%lld steps): %s\n", static_cast<long long>(trainer.schedule().epoch),
                static_cast<long long>(trainer.schedule().globalStep), trainer.stopReason().c_str());
  }
  // The handlers stay for the final save: Ctrl+C during its latent GAN ends that early, and the file is
  // still written whole (with the generator trained so far).
  const ModelEvaluation evaluation = save(outcome == TrainingOutcome::Finished);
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
