#include "app/cli/distributed_run.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace n3dmm::cli {

std::vector<OptionSpec> distributedOptionSpecs() {
  return {{"dist-timeout", "SECONDS",
           "distributed runs: how long a rank waits for the others (at the start, in every exchange, and "
           "while rank 0 validates and saves) before it names the missing ranks and stops",
           "300"}};
}

DistributedRun joinDistributedRun(const Arguments& arguments) {
  DistributedRun run;
  run.launch = distributedLaunchFromEnvironment();
  if (!run.launch.distributed()) return run;
  const auto timeout = std::chrono::seconds(arguments.integer("dist-timeout", 1, 86400));
  run.group = ProcessGroup::join(run.launch, timeout);
  std::printf("distributed: %s\n", run.launch.description().c_str());
  if (!run.isRoot()) {
    // Rank 0 reports the run; the others say only where they stand and, on stderr, what went wrong.
    std::printf("rank %d: training; rank 0 reports the progress and writes the model file\n", run.launch.rank);
  }
  std::fflush(stdout);
  if (!run.isRoot() && !std::freopen("/dev/null", "w", stdout)) {
    throw std::runtime_error("could not silence rank's stdout");
  }
  return run;
}

std::string withResumeHint(const RankLost& lost, const std::filesystem::path& out) {
  const std::string what = lost.what();
  if (!std::filesystem::exists(out)) return what + "; nothing was saved yet";
  return what + "; " + out.string() + " holds the last save: start the ranks again with --resume to continue";
}

void setTorchThreads(const Arguments& arguments, const DistributedLaunch& launch) {
  const int threads = static_cast<int>(arguments.integer("threads", 0, 256));
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(threads > 0 ? threads : std::max(1, cores / launch.localWorldSize));
}

}  // namespace n3dmm::cli
