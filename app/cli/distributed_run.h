#pragma once
// The distributed side of `n3dmm train` and `n3dmm train-gan`: the launcher's environment read, the ranks
// joined, each rank's share of the machine's cores. One process when no launcher set RANK/WORLD_SIZE or
// SLURM_PROCID/SLURM_NTASKS.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/cli/arguments.h"
#include "model/distributed/process_group.h"

namespace n3dmm::cli {

// --dist-timeout.
std::vector<OptionSpec> distributedOptionSpecs();

struct DistributedRun {
  DistributedLaunch launch;
  std::unique_ptr<ProcessGroup> group;  // null for one process

  bool isRoot() const { return launch.rank == 0; }
};

// Reads the environment and, for more than one rank, joins them (printing the header line with rank,
// world size and backend). Throws std::runtime_error when the rendezvous fails.
DistributedRun joinDistributedRun(const Arguments& arguments);

// A lost rank's message with what is left: the last save of `out` and how to continue it.
std::string withResumeHint(const RankLost& lost, const std::filesystem::path& out);

// --threads N as given, or (0) this machine's cores shared among its ranks (all of them for one process);
// set for LibTorch.
void setTorchThreads(const Arguments& arguments, const DistributedLaunch& launch = DistributedLaunch());

}  // namespace n3dmm::cli
