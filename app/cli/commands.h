#pragma once
// The n3dmm subcommands. Each takes the words after its name, prints its results to stdout and returns
// the exit status; library errors propagate as exceptions to main, which prints them in one line.
#include <string>
#include <vector>

namespace n3dmm { struct DatasetSource; }

namespace n3dmm::cli {

struct Command {
  std::string name;
  std::string summary;
  int (*run)(const std::vector<std::string>& words);
};

const std::vector<Command>& commands();

class Arguments;
struct OptionSpec;
// The options that name a dataset: --data, or --train, --test and --template; --test-every.
std::vector<OptionSpec> datasetOptionSpecs();
// The dataset named by --data or by --train, --test and --template (shared by every command that loads one).
n3dmm::DatasetSource datasetSourceFrom(const Arguments& arguments);
// The unit errors are measured in: --units, else the first line of the data folder's units.txt, else none.
std::string dataUnits(const Arguments& arguments);

int runSynth(const std::vector<std::string>& words);
int runDataset(const std::vector<std::string>& words);
int runHierarchy(const std::vector<std::string>& words);
int runTrain(const std::vector<std::string>& words);
int runEval(const std::vector<std::string>& words);
int runEncode(const std::vector<std::string>& words);
int runDecode(const std::vector<std::string>& words);
int runBench(const std::vector<std::string>& words);
int runTrainGan(const std::vector<std::string>& words);
int runSample(const std::vector<std::string>& words);
int runSampleMetrics(const std::vector<std::string>& words);
int runExport(const std::vector<std::string>& words);
int runExportWalk(const std::vector<std::string>& words);
int runCompare(const std::vector<std::string>& words);
int runImportNeural3dmm(const std::vector<std::string>& words);

}  // namespace n3dmm::cli
