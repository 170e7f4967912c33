#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "model/core/installed_files.h"
#include "model/data/dataset.h"
#include "model/format/checkpoint.h"
#include "model/training/model_export.h"
#include "model/interop/neural3dmm_import.h"

extern char** environ;

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kImportOptions = joinedOptions(datasetOptionSpecs(), {}, {
    {"out", "M.n3dmm", "model file to write", ""},
    {"run", "NAME", "the run to import when PATH holds several, as listed (e.g. latent_16 or "
                    "spirals_autoencoder/latent_16)", ""},
    {"reference-vertices", "I,...", "the spirals' reference vertex per connected component of the template, as the "
                                    "training run had them (the reference notebook's reference_points: 3567,4051,4597 "
                                    "for COMA's template, 414 for DFAUST's)", ""},
    {"units", "NAME", "unit of the data's coordinates (the reference's DFAUST data is in metres)", ""},
    {"python", "PATH", "Python 3 with torch, numpy and scipy (Debian's python3-torch)", "/usr/bin/python3"},
    {"samples", "N", "with a dataset: test meshes stored in the model file for the explorer", "32"},
});

std::filesystem::path readerScript() {
  return installedDataFile("neural3dmm_reader.py",
                           std::filesystem::path(N3DMM_SOURCE_DIR) / "tools" / "neural3dmm" / "neural3dmm_reader.py");
}

// A scratch folder removed on every way out.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "n3dmm-import-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("cannot create a scratch folder in " + pattern);
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code error;
    std::filesystem::remove_all(path_, error);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Runs the reader with stdout and stderr into a log; throws with the reader's last line on failure.
void runReader(const std::string& python, const std::vector<std::string>& arguments, const std::filesystem::path& log) {
  std::vector<std::string> words = {python, readerScript().string()};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t child = 0;
  const int spawned = posix_spawn(&child, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    throw std::runtime_error("cannot run " + python + " (" + std::strerror(spawned) +
                             "): install Debian's python3-torch, python3-numpy and python3-scipy or give --python");
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  std::ifstream file(log);
  std::string line, last;
  while (std::getline(file, line)) {
    if (!line.empty()) last = line;
  }
  if (last.find("ModuleNotFoundError") != std::string::npos) {
    last += " (install Debian's python3-torch, python3-numpy and python3-scipy, or give --python)";
  }
  throw std::runtime_error(last.empty() ? "the Neural3DMM reader failed" : last);
}

// What the reader read from where (its manifest's run, root and sources), so a user sees which run of a
// folder and which of its files made the model.
void printReaderSources(const std::filesystem::path& manifestPath) {
  std::ifstream file(manifestPath);
  const nlohmann::json manifest = nlohmann::json::parse(file, nullptr, false);
  if (manifest.is_discarded() || !manifest.contains("sources")) return;  // the import reports a bad manifest
  std::printf("run %s (dataset root %s), epoch %d\n", manifest.value("run", std::string("?")).c_str(),
              manifest.value("root", std::string("?")).c_str(), manifest.value("epoch", -1));
  for (const nlohmann::json& source : manifest["sources"]) {
    if (source.is_array() && source.size() == 2 && source[0].is_string() && source[1].is_string()) {
      std::printf("  read %-10s %s\n", source[0].get<std::string>().c_str(), source[1].get<std::string>().c_str());
    }
  }
}

}  // namespace

int runImportNeural3dmm(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "import-neural3dmm PATH",
                       "Converts a training run of the reference PyTorch code (gbouritsas/Neural3DMM) into a model file that\n"
                       "decodes what the reference decodes. PATH is the dataset root (ROOT, holding template/ and results/),\n"
                       "a run folder (ROOT/results/spirals_autoencoder/latent_16) or its checkpoint file. The files are found\n"
                       "where the reference keeps them: checkpoints/checkpoint.pth.tar and checkpoints/_params.json in the run,\n"
                       "ROOT/template/template.obj, ROOT/template/COMA_downsample/downsampling_matrices.pkl and\n"
                       "ROOT/preprocessed/mean.npy and std.npy (else the shallowest file of that name under ROOT). Nothing in\n"
                       "them can run code: only the classes the reference's files hold are unpickled.",
                       kImportOptions)) {
    return 0;
  }
  if (words.empty() || words[0].rfind("--", 0) == 0) {
    throw UsageError("n3dmm import-neural3dmm: expected the dataset root, a run folder or a checkpoint first "
                     "(n3dmm import-neural3dmm PATH --out M.n3dmm)");
  }
  const std::filesystem::path results = words[0];
  const Arguments arguments("import-neural3dmm", kImportOptions, std::vector<std::string>(words.begin() + 1, words.end()));
  const std::filesystem::path out = arguments.requiredText("out");
  if (!std::filesystem::exists(results)) throw std::runtime_error(results.string() + ": no such file or folder");

  const ScratchFolder scratch;
  std::vector<std::string> readerArguments = {results.string(), (scratch.path() / "arrays").string()};
  if (arguments.has("reference-vertices")) {
    arguments.integerList("reference-vertices", 0, 1 << 30);  // refuses malformed lists here, not in Python
    readerArguments.insert(readerArguments.end(), {"--reference-vertices", arguments.text("reference-vertices")});
  }
  if (arguments.has("run")) readerArguments.insert(readerArguments.end(), {"--run", arguments.text("run")});
  runReader(arguments.text("python"), readerArguments, scratch.path() / "reader.log");
  printReaderSources(scratch.path() / "arrays" / "manifest.json");
  Checkpoint checkpoint = checkpointFromNeural3dmmArrays(scratch.path() / "arrays", arguments.text("units"));
  // With the run's data (the reference's preprocessed train.npy / test.npy and template): latent statistics,
  // the PCA baseline, test errors and sample meshes, as a model trained here has them.
  std::optional<ModelEvaluation> evaluation;
  if (arguments.has("data") || arguments.has("train")) {
    const Dataset dataset = loadDataset(datasetSourceFrom(arguments));
    if (dataset.templateMesh.triangles != checkpoint.templateMesh.triangles) {
      throw std::runtime_error(dataset.description + ": its template differs from the results folder's template.obj");
    }
    const auto sampleCount = static_cast<size_t>(arguments.integer("samples", 0, 1000));
    addTrainingDataStatistics(checkpoint, dataset, sampleCount);
    checkpoint.pca = fitPcaBaseline(dataset, checkpoint.normalisation, checkpoint.autoencoder->architecture.latentSize);
    evaluation = evaluateModel(checkpoint, dataset.test);
    setMetadata(checkpoint.metadata, "dataset", dataset.description);
    setMetadata(checkpoint.metadata, "test_error_network", metadataNumber(evaluation->network.mean));
    setMetadata(checkpoint.metadata, "test_error_pca", metadataNumber(evaluation->pca.mean));
  }
  std::string commandLine = "n3dmm import-neural3dmm";
  for (const std::string& word : words) commandLine += " " + word;
  checkpoint.metadata.emplace_back("command_line", commandLine);
  checkpoint.metadata.emplace_back("n3dmm_version", N3DMM_VERSION);
  saveCheckpoint(out, checkpoint);
  const Architecture& architecture = checkpoint.autoencoder->architecture;
  std::printf("imported %zu levels (%zu vertices), latent %d, filters", architecture.levelCount(),
              checkpoint.templateMesh.vertexCount(), architecture.latentSize);
  for (int f : architecture.encoderFilters) std::printf(" %d", f);
  std::printf(" / spiral lengths");
  for (const SpiralSet& set : checkpoint.spirals) std::printf(" %d", set.length);
  std::printf("\n");
  if (evaluation) {
    std::printf("test error (mean per-vertex euclidean, data units): network %.6f (median %.6f), PCA %.6f (median %.6f)\n",
                evaluation->network.mean, evaluation->network.median, evaluation->pca.mean, evaluation->pca.median);
  }
  std::printf("saved %s\n", out.c_str());
  return 0;
}

}  // namespace n3dmm::cli
