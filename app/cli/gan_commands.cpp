// The GAN commands: train-gan, sample (from any generative route of a model file) and sample-metrics.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "app/cli/distributed_run.h"
#include "app/cli/progress_bar.h"
#include "app/cli/training_length.h"
#include "model/core/atomic_file.h"
#include "model/core/random.h"
#include "model/data/dataset.h"
#include "model/geometry/mesh_io.h"
#include "model/format/checkpoint.h"
#include "model/training/model_export.h"
#include "model/inference/model_sampling.h"
#include "model/metrics/sample_metrics.h"
#include "model/training/training_runs.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kTrainGanOptions = joinedOptions(
    datasetOptionSpecs(), trainingLengthOptionSpecs(ganConvergenceRule(), "one critic pass over the training split each"),
    joinedOptions(distributedOptionSpecs(), {}, {
        {"out", "G.n3dmm", "model file to write", ""},
        {"beside", "M.n3dmm",
         "store the generator beside this file's autoencoder (same template and hierarchy)", ""},
        {"warm-start", "",
         "start the generator from the --beside autoencoder's decoder and latent Gaussian (its "
         "architecture and latent size)",
         ""},
        {"arch", "NAME", "architecture preset for both networks: simple, large or dilated", "simple"},
        {"latent", "D", "latent size of the generator", "16"},
        {"batch", "B", "batch size", "16"},
        {"critic-steps", "N", "critic updates per generator update", "5"},
        {"critic-warmup", "N", "critic-only steps before the first generator step", "0"},
        {"gp", "LAMBDA", "gradient penalty weight", "10"},
        {"critic-input", "VIEW",
         "what the critic sees: data (deformations in data units over one global scale) or normalised "
         "(per-coordinate standardised, as the generator outputs)",
         "data"},
        {"minibatch-std", "G",
         "the critic also reads the minibatch standard deviation over groups of G meshes (Karras et al.), so "
         "that it tells a batch of too alike meshes (0: off)",
         "0"},
        {"pack", "M",
         "the critic judges packs of M meshes side by side (PacGAN), so that it tells a generator of too alike "
         "meshes; the batch must be a multiple of M (1: off)",
         "1"},
        {"generator-average", "DECAY",
         "the generator the file keeps and validates is the running average of the trained one's weights, "
         "with this decay per generator step (0: the trained weights)",
         "0"},
        {"lr", "RATE", "Adam learning rate of the critic (and of the generator without --g-lr)", "1e-4"},
        {"g-lr", "RATE", "Adam learning rate of the generator (default: --lr)", ""},
        {"beta1", "B1", "Adam beta1", "0"},
        {"beta2", "B2", "Adam beta2", "0.9"},
        {"validation", "FRACTION", "share of the training split held out for validation", "0.05"},
        {"validation-samples", "N",
         "generated meshes scored against as many validation meshes after each epoch", "128"},
        {"seed", "S", "seed for initialisation, validation split, shuffling and codes", "1"},
        {"threads", "N", "CPU threads (0: all cores)", "0"},
        {"save-every", "K", "also save the model every K epochs (0: only at the end)", "5"},
        {"samples", "N", "test meshes stored in the model file for the explorer (without --beside)", "32"},
        {"keep", "WHICH", "generator the file carries: last (epoch) or best (validation epoch)", "last"},
        {"resume", "",
         "continue the run saved in --out (optimisers, schedule and the options above but --epochs)", ""},
    }));

const std::vector<OptionSpec> kSampleOptions = {
    {"model", "M.n3dmm", "model file", ""},
    {"count", "K", "meshes to write", "16"},
    {"out", "DIR", "output folder (created if missing): sample-000.obj, ...", ""},
    {"source", "NAME",
     "gan, latent-gan (a GAN on the training codes), gmm (their Gaussian mixture), autoencoder (their "
     "Gaussian) or pca; default: the first of gan and gmm the file has",
     ""},
    {"seed", "S", "random seed", "1"},
    {"truncation", "T", "scale of the standard normal draws", "1"},
};

const std::vector<OptionSpec> kSampleMetricsOptions =
    joinedOptions({{"model", "M.n3dmm", "model file", ""}}, datasetOptionSpecs(),
                  {{"count", "K", "samples per method (default: as many as test meshes)", ""},
                   {"seed", "S", "random seed", "1"},
                   {"draws", "R",
                    "score each route over R independent draws (seeds S, S + 1, ...) and report their mean "
                    "and range: with few test meshes one draw's coverage varies more than routes differ",
                    "1"},
                   {"truncation", "T", "scale of the standard normal draws", "1"},
                   {"threads", "N", "CPU threads (0: all cores)", "0"},
                   {"json", "", "print JSON instead of a table", ""},
                   {"csv", "F.csv",
                    "also write the table as CSV: method,samples,mmd,cov,nna (means), with --draws > 1 also "
                    "draws and each metric's lowest and highest draw",
                    ""},
                   {"markdown", "F.md", "also write the table as Markdown", ""}});

constexpr int64_t kSampleChunk = 256;

std::atomic<bool> interrupted{false};
void onInterrupt(int) {
  interrupted.store(true);
}

std::string commandLineOf(const std::vector<std::string>& words) {
  std::string text = "n3dmm train-gan";
  for (const auto& word : words) text += " " + word;
  return text;
}

// The text as the inside of a JSON string.
std::string jsonEscaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += escape;
    } else {
      out += c;
    }
  }
  return out;
}

torch::Tensor meshesTensor(const std::vector<float>& positions, int64_t count, size_t vertexCount) {
  return torch::from_blob(const_cast<float*>(positions.data()),
                          {count, static_cast<int64_t>(vertexCount), 3});
}

// The GAN's own options: batch, critic schedule, penalty, critic input, Adam, validation and seed.
GanOptions ganOptionsFrom(const Arguments& arguments) {
  GanOptions options;
  options.batchSize = static_cast<int>(arguments.integer("batch", 1, 4096));
  options.criticSteps = static_cast<int>(arguments.integer("critic-steps", 1, 100));
  options.criticWarmupSteps = static_cast<int>(arguments.integer("critic-warmup", 0, 1000000));
  options.gradientPenalty = arguments.number("gp", 0.0, 1e6);
  const std::string criticInput = arguments.text("critic-input");
  if (criticInput != "data" && criticInput != "normalised") {
    throw UsageError("n3dmm train-gan: --critic-input: expected data or normalised, got '" + criticInput + "'");
  }
  options.criticInDataUnits = criticInput == "data";
  options.minibatchGroup = static_cast<int>(arguments.integer("minibatch-std", 0, 4096));
  options.packing = static_cast<int>(arguments.integer("pack", 1, 4096));
  if (options.batchSize % options.packing != 0) {
    throw UsageError("n3dmm train-gan: --pack: " + std::to_string(options.packing) + " does not divide the batch size " +
                     std::to_string(options.batchSize) + " (batches are whole packs)");
  }
  options.generatorAverage = arguments.number("generator-average", 0.0, 0.999999);
  options.learningRate = arguments.number("lr", 1e-8, 10.0);
  if (arguments.has("g-lr")) options.generatorLearningRate = arguments.number("g-lr", 1e-8, 10.0);
  options.validationSamples = static_cast<int>(arguments.integer("validation-samples", 2, 5000));
  options.beta1 = arguments.number("beta1", 0.0, 0.999);
  options.beta2 = arguments.number("beta2", 0.0, 0.9999);
  options.seed = static_cast<uint64_t>(arguments.integer("seed", 0, 1LL << 62));
  return options;
}

// The file --resume continues: it must hold a generator.
Checkpoint resumedGanFile(const std::filesystem::path& out) {
  Checkpoint file = fileToResume(out);
  if (!file.generator) throw std::runtime_error(out.string() + ": holds no generator to resume");
  return file;
}

// The run the arguments ask for. resumed: the file --resume continues (its architecture, seed and, unless
// given again, length).
GanRunOptions ganRunOptionsFrom(const Arguments& arguments, const std::vector<std::string>& words,
                                const Checkpoint* resumed, TrainingLength& length) {
  GanRunOptions options;
  options.output = arguments.requiredText("out");
  options.training = ganOptionsFrom(arguments);
  options.saveEveryEpochs = static_cast<int>(arguments.integer("save-every", 0, 100000));
  options.sampleCount = static_cast<size_t>(arguments.integer("samples", 0, 1000));
  const std::string keep = arguments.text("keep");
  if (keep != "best" && keep != "last")
    throw UsageError("n3dmm train-gan: --keep: expected best or last, got '" + keep + "'");
  options.keepBestEpoch = keep == "best";
  options.warmStart = arguments.has("warm-start");
  if (resumed) {
    options.architecture = resumed->generator->architecture;
    options.training.seed = resumed->generator->training.seed;
  } else {
    options.architecture = Architecture::fromPreset(arguments.text("arch"),
                                                    static_cast<int>(arguments.integer("latent", 1, 4096)));
    options.architecture.validate();
  }
  length = trainingLengthFrom(arguments, ganConvergenceRule(), resumed ? &resumed->metadata : nullptr, kGanLengthKey);
  options.training.epochs = length.epochs;
  options.training.convergence = length.rule;
  options.metadata = {{"gan_command_line", commandLineOf(words)}, {"n3dmm_version", N3DMM_VERSION},
                      length.metadata(kGanLengthKey)};
  return options;
}

// The header's note of the critic's optional views: ", minibatch std over 4, packs of 2", or nothing.
std::string criticExtras(const GanOptions& options) {
  std::string extras;
  if (options.minibatchGroup > 0) extras += ", minibatch std over " + std::to_string(options.minibatchGroup);
  if (options.packing > 1) extras += ", packs of " + std::to_string(options.packing);
  return extras;
}

// The header's note of which generator is validated and kept.
std::string keptGeneratorText(const GanOptions& options) {
  if (options.generatorAverage <= 0) return "the trained generator";
  std::ostringstream text;
  text << "the running average of the generator (decay " << options.generatorAverage << " per step)";
  return text.str();
}

void printGanRunHeader(GanRun& run, const TrainingLength& length, bool resumed) {
  if (resumed) {
    std::printf("resuming at epoch %lld (the run's own batch, critic steps, warm-up, penalty and "
                "learning rates)\n",
                static_cast<long long>(run.trainer().schedule().epoch + 1));
  }
  std::printf("training %s\n", length.description().c_str());
  const GanOptions& options = run.options().training;
  const Architecture& architecture = run.options().architecture;
  std::printf(
      "generator %lld and critic %lld parameters (%s preset, latent %d%s); batch %d, %d critic steps per "
      "generator step after %d critic-only steps, gradient penalty %g, critic input in %s%s, Adam %g "
      "(generator %g), betas %g, %g; %d threads\n",
      static_cast<long long>(parameterCount(*run.trainer().generator())),
      static_cast<long long>(parameterCount(*run.trainer().critic())), architecture.preset.c_str(),
      architecture.latentSize, run.options().warmStart ? ", generator from the autoencoder" : "", options.batchSize,
      options.criticSteps, options.criticWarmupSteps, options.gradientPenalty,
      options.criticInDataUnits ? "data units" : "normalised units",
      criticExtras(options).c_str(),
      options.learningRate,
      options.generatorLearningRate > 0 ? options.generatorLearningRate : options.learningRate, options.beta1,
      options.beta2, torch::get_num_threads());
  const Dataset& dataset = run.dataset();
  std::printf(
      "loss: the critic's Wasserstein estimate (%s; rises while the critic learns, then falls as the "
      "generator catches up); validation: 1-NN accuracy of %d samples against as many validation meshes "
      "(0.5 is ideal) of %s; the file keeps the %s epoch's\n",
      options.criticInDataUnits ? "data units over the rms of the per-coordinate std" : "normalised units",
      std::min<int>(options.validationSamples,
                    static_cast<int>(dataset.validation.count > 0 ? dataset.validation.count
                                                                  : dataset.train.count)),
      keptGeneratorText(options).c_str(), run.options().keepBestEpoch ? "best" : "last");
}

void printSampleMetrics(const char* label, const SampleMetrics& metrics) {
  std::printf("%s MMD %.4f  COV %.3f  1-NNA %.3f\n", label, metrics.minimumMatchingDistance, metrics.coverage,
              metrics.nearestNeighbourAccuracy);
  std::fflush(stdout);
}

// Trains in stretches with a save after each, printing each epoch's validation metrics; Ctrl+C and
// SIGTERM stop between steps.
TrainingOutcome trainGanWithSaves(GanRun& run) {
  ProgressBar bar(stdout);
  TrainingOutcome outcome = TrainingOutcome::Finished;
  try {
    outcome = run.train(
        interrupted,
        [&](const TrainingProgress& progress) {
          bar.update(progress);
          if (progress.epochFinished) printSampleMetrics("  validation", run.trainer().lastValidation());
        },
        [&] { run.save(); });
  } catch (const RankLost& lost) {
    throw std::runtime_error(withResumeHint(lost, run.options().output));
  }
  bar.finish();
  return outcome;
}

}  // namespace

int runTrainGan(const std::vector<std::string>& words) {
  if (printHelpIfAsked(
          words, "train-gan",
          "Trains the spiral mesh WGAN-GP (generator: the decoder, critic: the encoder with one output)\n"
          "and writes its generator to a model file, alone or beside an autoencoder (--beside).\n"
          "Ctrl+C stops between steps and saves; --resume continues exactly where it stopped.\n"
          "Data-parallel across processes and machines when started by torchrun, srun or with\n"
          "RANK, WORLD_SIZE, MASTER_ADDR and MASTER_PORT set (docs/distributed.md).",
          kTrainGanOptions)) {
    return 0;
  }
  const Arguments arguments("train-gan", kTrainGanOptions, words);
  const std::filesystem::path out = arguments.requiredText("out");
  requireOutputFile(out);
  const bool resume = arguments.has("resume");
  if (resume && arguments.has("beside"))
    throw UsageError("n3dmm train-gan: --resume continues --out; drop --beside");
  if (arguments.has("warm-start") && !arguments.has("beside"))
    throw UsageError("n3dmm train-gan: --warm-start needs --beside");
  const DistributedRun distributed = joinDistributedRun(arguments);
  setTorchThreads(arguments, distributed.launch);
  const double validationFraction = arguments.number("validation", 0.0, 0.5);
  // base: the file whose structure (and other parts) the generator joins; with --resume, --out itself.
  std::optional<Checkpoint> base = resume ? std::optional(resumedGanFile(out)) : std::nullopt;
  TrainingLength length;
  GanRunOptions options = ganRunOptionsFrom(arguments, words, resume ? &*base : nullptr, length);

  Dataset dataset = loadDataset(datasetSourceFrom(arguments));
  if (resume) requireSameTopology(*base, dataset, out.string());
  if (arguments.has("beside")) base = besideCheckpoint(arguments.text("beside"), dataset);
  if (validationFraction > 0 && dataset.train.count >= 2)
    splitValidation(dataset, validationFraction, options.training.seed);
  std::printf("dataset: %s; %zu train, %zu validation, %zu test meshes of %zu vertices\n",
              dataset.description.c_str(), dataset.train.count, dataset.validation.count, dataset.test.count,
              dataset.vertexCount());
  const TrainingState resumed = resume ? base->generator->training : TrainingState{};
  GanRun run(std::make_shared<const Dataset>(std::move(dataset)), std::move(options), std::move(base), resume ? &resumed : nullptr,
             distributed.group.get());
  printGanRunHeader(run, length, resume);

  if (run.trainer().schedule().epoch == 0 && run.writesFiles()) {
    // Where the generator starts (the autoencoder's Gaussian sampling with --warm-start): the figures the
    // epochs' validation lines compare with.
    const Dataset& data = run.dataset();
    printSampleMetrics("start: validation", run.trainer().sampleQuality(data.validation.count > 0 ? data.validation
                                                                                                   : data.train));
  }
  interrupted.store(false);
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  const TrainingOutcome outcome = trainGanWithSaves(run);
  const TrainingState& schedule = run.trainer().schedule();
  if (run.trainer().finished()) {
    std::printf("stopped after %lld epochs (%lld critic steps): %s\n", static_cast<long long>(schedule.epoch),
                static_cast<long long>(schedule.globalStep), run.trainer().stopReason().c_str());
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);

  run.save();
  std::printf("best validation 1-NNA %.4f at epoch %lld; %.0f s of training\n", schedule.bestValidationError,
              static_cast<long long>(schedule.bestEpoch + 1), schedule.secondsTrained);
  if (outcome == TrainingOutcome::Cancelled) {
    std::printf("interrupted: saved %s at epoch %lld (continue with --resume)\n", out.c_str(),
                static_cast<long long>(schedule.epoch + 1));
    return 130;
  }
  if (outcome == TrainingOutcome::NonFinite) {
    std::fprintf(stderr, "n3dmm train-gan: %s; saved %s\n", run.trainer().lastError().c_str(), out.c_str());
    return 1;
  }
  std::printf("saved %s\n", out.c_str());
  return 0;
}

int runSample(const std::vector<std::string>& words) {
  if (printHelpIfAsked(
          words, "sample",
          "Writes new meshes drawn from a model file: from the mesh GAN, from the latent GAN, Gaussian\n"
          "mixture or Gaussian fitted to the autoencoder's training codes, or from the PCA Gaussian (the\n"
          "3DMM way).",
          kSampleOptions)) {
    return 0;
  }
  const Arguments arguments("sample", kSampleOptions, words);
  const std::string modelPath = arguments.requiredText("model");
  const std::filesystem::path out = arguments.requiredText("out");
  const int64_t count = arguments.integer("count", 1, 100000);
  const auto seed = static_cast<uint64_t>(arguments.integer("seed", 0, 1LL << 62));
  const double truncation = arguments.number("truncation", 1e-6, 100.0);
  SampleSource source = SampleSource::Generator;
  if (arguments.has("source")) {
    try {
      source = sampleSourceFromName(arguments.text("source"));
    } catch (const std::invalid_argument&) {
      throw UsageError("n3dmm sample: --source: expected " + sampleSourceChoices() + ", got '" +
                       arguments.text("source") + "'");
    }
  }
  Checkpoint checkpoint = loadCheckpoint(modelPath);
  if (!arguments.has("source")) source = defaultSampleSource(checkpoint);
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) throw std::runtime_error(out.string() + ": cannot create folder: " + error.message());

  const size_t v = checkpoint.templateMesh.vertexCount();
  const size_t digits = std::max<size_t>(3, std::to_string(count - 1).size());
  Mesh mesh;
  mesh.triangles = checkpoint.templateMesh.triangles;
  // Chunks bound the memory for large counts; each chunk's seed depends only on the seed and its index.
  for (int64_t first = 0; first < count; first += kSampleChunk) {
    const int64_t n = std::min(kSampleChunk, count - first);
    Random chunkSeed(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(first / kSampleChunk));
    const std::vector<float> positions = drawSamples(checkpoint, source, n, chunkSeed.nextU64(), truncation);
    for (int64_t i = 0; i < n; ++i) {
      const float* begin = positions.data() + static_cast<size_t>(i) * v * 3;
      mesh.positions.assign(begin, begin + v * 3);
      const std::string number = std::to_string(first + i);
      const std::string padding(number.size() < digits ? digits - number.size() : 0, '0');
      writeMesh(out / ("sample-" + padding + number + ".obj"), mesh);
    }
  }
  std::printf("wrote %lld meshes from the %s (truncation %g) to %s\n", static_cast<long long>(count),
              sampleSourceDescription(source),
              truncation, out.c_str());
  return 0;
}

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point from) {
  return std::chrono::duration<double>(Clock::now() - from).count();
}

// One generative route's samples scored against the test split: the mean over the draws, and each metric's
// lowest and highest draw.
struct RouteScore {
  RouteScore(std::string routeName, int64_t sampleCount) : name(std::move(routeName)), samples(sampleCount) {}

  std::string name;
  int64_t samples = 0;
  int64_t draws = 0;
  SampleMetrics metrics, low, high;
  double seconds = 0;

  void add(const SampleMetrics& draw, double drawSeconds) {
    const auto fold = [&](double SampleMetrics::*field) {
      low.*field = draws == 0 ? draw.*field : std::min(low.*field, draw.*field);
      high.*field = draws == 0 ? draw.*field : std::max(high.*field, draw.*field);
      metrics.*field = (metrics.*field * static_cast<double>(draws) + draw.*field) / static_cast<double>(draws + 1);
    };
    fold(&SampleMetrics::minimumMatchingDistance);
    fold(&SampleMetrics::coverage);
    fold(&SampleMetrics::nearestNeighbourAccuracy);
    ++draws;
    seconds += drawSeconds;
  }
};

// Every route the file has, then real training meshes as "samples" (what an ideal model would score with
// this many; the draw of seed S takes every (N / count)-th mesh from mesh S - 1 on), each against the test meshes, over
// `draws` draws (seeds seed, seed + 1, ...); referenceSeconds: the test x test distances' time.
std::vector<RouteScore> scoreRoutes(const Checkpoint& checkpoint, const Dataset& dataset, int64_t count,
                                    uint64_t seed, int64_t draws, double truncation, double& referenceSeconds) {
  const size_t v = dataset.vertexCount();
  const torch::Tensor references =
      meshesTensor(dataset.test.positions, static_cast<int64_t>(dataset.test.count), v);
  const auto referencesStarted = Clock::now();
  const torch::Tensor referenceDistances = meshDistances(references, references);
  referenceSeconds = secondsSince(referencesStarted);
  std::vector<RouteScore> rows;
  auto score = [&](RouteScore& row, const std::vector<float>& positions) {
    const torch::Tensor samples = meshesTensor(positions, row.samples, v);
    const auto started = Clock::now();
    row.add(sampleMetricsFromDistances(meshDistances(samples, references), meshDistances(samples, samples),
                                       referenceDistances),
            secondsSince(started));
  };
  for (const SampleSource source : kSampleSources) {
    if (!canSample(checkpoint, source)) continue;
    RouteScore row(sampleSourceName(source), count);
    for (int64_t draw = 0; draw < draws; ++draw) {
      score(row, drawSamples(checkpoint, source, count, seed + static_cast<uint64_t>(draw), truncation));
    }
    rows.push_back(row);
  }
  const auto trainCount = static_cast<int64_t>(dataset.train.count);
  RouteScore train("train split", std::min(count, trainCount));
  // Seed S's draw starts at mesh S - 1, so that a run of several draws scores what runs of their seeds do.
  const auto offset = [&](int64_t draw) {
    return (static_cast<int64_t>(seed % static_cast<uint64_t>(trainCount)) + draw + trainCount - 1) % trainCount;
  };
  for (int64_t draw = 0; draw < draws; ++draw) {
    std::vector<float> meshes;
    for (int64_t k = 0; k < train.samples; ++k) {
      const int64_t index = (k * trainCount / train.samples + offset(draw)) % trainCount;
      const float* mesh = dataset.train.mesh(static_cast<size_t>(index), v);
      meshes.insert(meshes.end(), mesh, mesh + v * 3);
    }
    score(train, meshes);
  }
  rows.push_back(train);
  return rows;
}

// The --csv and --markdown files, each written whole or not at all (before anything is printed, so that a
// table the user asked for is never lost to a later printing error). Each has its own row format over the
// same fields: name, samples, MMD, COV, 1-NNA (means over the draws), then with several draws their ranges.
void writeScoreTables(const Arguments& arguments, const std::vector<RouteScore>& rows,
                      const std::string& markdownHeading) {
  const bool several = !rows.empty() && rows.front().draws > 1;  // then each metric's range follows
  const auto writeTable = [&](const std::string& option, const std::string& preamble, const char* rowFormat) {
    if (!arguments.has(option)) return;
    writeFileAtomically(arguments.text(option), [&](std::ostream& out) {
      out << preamble;
      char line[400];
      for (const RouteScore& row : rows) {
        std::snprintf(line, sizeof line, rowFormat, row.name.c_str(), static_cast<long long>(row.samples),
                      row.metrics.minimumMatchingDistance, row.metrics.coverage, row.metrics.nearestNeighbourAccuracy);
        out << line;
        if (several && option == "csv") {
          std::snprintf(line, sizeof line, ",%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f", static_cast<long long>(row.draws),
                        row.low.minimumMatchingDistance, row.high.minimumMatchingDistance, row.low.coverage,
                        row.high.coverage, row.low.nearestNeighbourAccuracy, row.high.nearestNeighbourAccuracy);
          out << line;
        }
        if (several && option == "markdown") {
          std::snprintf(line, sizeof line, " %.4f-%.4f | %.3f-%.3f | %.3f-%.3f |", row.low.minimumMatchingDistance,
                        row.high.minimumMatchingDistance, row.low.coverage, row.high.coverage,
                        row.low.nearestNeighbourAccuracy, row.high.nearestNeighbourAccuracy);
          out << line;
        }
        out << "\n";
      }
    });
  };
  writeTable("csv",
             std::string("method,samples,mmd,cov,nna") +
                 (several ? ",draws,mmd_low,mmd_high,cov_low,cov_high,nna_low,nna_high" : "") + "\n",
             "%s,%lld,%.6f,%.6f,%.6f");
  writeTable("markdown",
             markdownHeading + "\n\n" +
                 "| route | samples | MMD (lower is better) | COV (higher is better) | 1-NNA (0.5 is ideal) |" +
                 (several ? " MMD range | COV range | 1-NNA range |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n"
                          : "\n| --- | ---: | ---: | ---: | ---: |\n"),
             "| %s | %lld | %.4f | %.3f | %.3f |");
}

void printScoresJson(const std::string& modelPath, int64_t testCount, int64_t count, double truncation,
                     double referenceSeconds, const std::vector<RouteScore>& rows) {
  std::printf("{\n  \"model\": \"%s\",\n  \"test_meshes\": %lld,\n  \"samples\": %lld,\n  \"truncation\": %g,\n",
              jsonEscaped(modelPath).c_str(), static_cast<long long>(testCount), static_cast<long long>(count),
              truncation);
  std::printf("  \"reference_distance_seconds\": %.3f,\n  \"methods\": {\n", referenceSeconds);
  for (size_t i = 0; i < rows.size(); ++i) {
    const RouteScore& row = rows[i];
    std::printf("    \"%s\": {\"mmd\": %.6f, \"cov\": %.6f, \"nna\": %.6f, \"draws\": %lld, \"mmd_range\": [%.6f, %.6f], "
                "\"cov_range\": [%.6f, %.6f], \"nna_range\": [%.6f, %.6f], \"seconds\": %.3f}%s\n",
                row.name.c_str(), row.metrics.minimumMatchingDistance, row.metrics.coverage,
                row.metrics.nearestNeighbourAccuracy, static_cast<long long>(row.draws), row.low.minimumMatchingDistance,
                row.high.minimumMatchingDistance, row.low.coverage, row.high.coverage, row.low.nearestNeighbourAccuracy,
                row.high.nearestNeighbourAccuracy, row.seconds, i + 1 < rows.size() ? "," : "");
  }
  std::printf("  }\n}\n");
}

void printScoresTable(const std::vector<RouteScore>& rows, double referenceSeconds) {
  const bool several = !rows.empty() && rows.front().draws > 1;
  std::printf("method        MMD       COV     1-NNA   distances (s)   (mean per-vertex euclidean, data units%s)\n",
              several ? "; means over the draws, then each metric's lowest and highest draw" : "");
  for (const RouteScore& row : rows) {
    std::printf("%-12s %8.4f  %6.3f  %7.3f  %8.1f", row.name.c_str(), row.metrics.minimumMatchingDistance,
                row.metrics.coverage, row.metrics.nearestNeighbourAccuracy, row.seconds);
    if (several) {
      std::printf("   MMD %.4f-%.4f  COV %.3f-%.3f  1-NNA %.3f-%.3f", row.low.minimumMatchingDistance,
                  row.high.minimumMatchingDistance, row.low.coverage, row.high.coverage,
                  row.low.nearestNeighbourAccuracy, row.high.nearestNeighbourAccuracy);
    }
    std::printf("\n");
  }
  std::printf("test x test distances: %.1f s on %d threads\n", referenceSeconds, torch::get_num_threads());
}

}  // namespace

int runSampleMetrics(const std::vector<std::string>& words) {
  if (printHelpIfAsked(
          words, "sample-metrics",
          "Sample quality against the test split, per generative route of the model file: minimum\n"
          "matching distance (MMD, lower is better), coverage (COV, higher is better) and leave-one-out\n"
          "1-nearest-neighbour accuracy (1-NNA, 0.5 is ideal), with the mean per-vertex euclidean\n"
          "distance between meshes. The 'train split' row scores real training meshes the same way.",
          kSampleMetricsOptions)) {
    return 0;
  }
  const Arguments arguments("sample-metrics", kSampleMetricsOptions, words);
  const std::string modelPath = arguments.requiredText("model");
  const auto seed = static_cast<uint64_t>(arguments.integer("seed", 0, 1LL << 62));
  const int64_t draws = arguments.integer("draws", 1, 1000);
  const double truncation = arguments.number("truncation", 1e-6, 100.0);
  setTorchThreads(arguments);
  const Checkpoint checkpoint = loadCheckpoint(modelPath);
  const Dataset dataset = loadDataset(datasetSourceFrom(arguments));
  requireSameTopology(checkpoint, dataset, modelPath);
  const int64_t count = arguments.has("count")
                            ? arguments.integer("count", 1, 5000)
                            : std::min<int64_t>(5000, static_cast<int64_t>(dataset.test.count));
  const auto testCount = static_cast<int64_t>(dataset.test.count);
  double referenceSeconds = 0;
  const std::vector<RouteScore> rows =
      scoreRoutes(checkpoint, dataset, count, seed, draws, truncation, referenceSeconds);
  const std::string drawsText = draws > 1 ? "; means of " + std::to_string(draws) + " draws" : "";

  std::ostringstream heading;
  heading << "Samples of " << modelPath << " against " << testCount << " test meshes of " << dataset.description
          << " (truncation " << truncation << drawsText << "); distances are mean per-vertex euclidean, data units.";
  writeScoreTables(arguments, rows, heading.str());
  if (arguments.has("json")) {
    printScoresJson(modelPath, testCount, count, truncation, referenceSeconds, rows);
    return 0;
  }
  std::printf("model %s; %lld samples per method against %lld test meshes of %s (truncation %g%s)\n",
              modelPath.c_str(), static_cast<long long>(count), static_cast<long long>(testCount),
              dataset.description.c_str(), truncation, drawsText.c_str());
  printScoresTable(rows, referenceSeconds);
  return 0;
}

}  // namespace n3dmm::cli
