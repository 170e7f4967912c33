#pragma once
// Data-parallel training across processes and machines on PyTorch's own distributed engine: a c10d
// TCPStore for the rendezvous and c10d's Gloo process group for the collectives, as torchrun and DDP use
// them. Every rank trains the same network on its shard of each global batch; the gradients are summed
// across ranks in buckets before every optimiser step, so that every rank takes the same step as one
// process would on the whole batch.
#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace n3dmm {

// Where this process sits in a run, read from the launcher's environment.
struct DistributedLaunch {
  int rank = 0;
  int worldSize = 1;
  int localRank = 0;
  int localWorldSize = 1;          // ranks on this machine (to share its cores)
  std::string masterAddress = "127.0.0.1";
  int masterPort = 29500;
  std::string launcher = "none";   // "torchrun", "slurm", "environment" (RANK and WORLD_SIZE by hand) or "none"
  // torchrun's agent already hosts the TCPStore at the master address: every rank joins it as a client,
  // under the prefix of the agent's restart attempt.
  bool agentHostsStore = false;
  std::string storePrefix;

  bool distributed() const { return worldSize > 1; }
  // "rank 1 of 4 (local 1 of 2), gloo, rendezvous 10.0.0.5:29500, launched by slurm"
  std::string description() const;
};

// Reads RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR and MASTER_PORT (torchrun or by
// hand), else SLURM_PROCID, SLURM_NTASKS, SLURM_LOCALID, SLURM_NTASKS_PER_NODE and the first node of
// SLURM_JOB_NODELIST / SLURM_NODELIST (srun). Neither: one process. Throws std::invalid_argument naming the
// variable when one is malformed or the rank is outside the world.
DistributedLaunch distributedLaunchFromEnvironment(
    const std::function<const char*(const char*)>& variable = [](const char* name) { return std::getenv(name); });

// The first host of a Slurm node list: "gpu[03-05,07],cpu1" -> "gpu03". Throws std::invalid_argument on an
// empty or unbalanced list.
std::string firstSlurmHost(const std::string& nodeList);

// A collective failed: a peer died, hung past the timeout, or the rendezvous store is gone.
struct RankLost : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The ranks of one run, joined. Collectives throw std::runtime_error when a peer dies or stops answering
// within the timeout; the message names the ranks that were lost (see lostRanksMessage).
class ProcessGroup {
 public:
  // Joins the rendezvous (rank 0 hosts the TCPStore unless torchrun's agent does) and connects every pair
  // of ranks; waits at most `timeout` for the others to arrive, and every later collective as long.
  static std::unique_ptr<ProcessGroup> join(const DistributedLaunch& launch, std::chrono::milliseconds timeout);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const { return launch_.rank; }
  int size() const { return launch_.worldSize; }
  const DistributedLaunch& launch() const { return launch_; }

  // Sums each of the tensors (contiguous float32 or int64, any shapes) element-wise across ranks, in place.
  // `what` names the collective in errors ("the gradients of step 12").
  void allReduceSum(const std::vector<torch::Tensor>& tensors, const std::string& what);
  void allReduceMax(torch::Tensor& tensor, const std::string& what);
  // Overwrites tensor (contiguous) on every rank with rank 0's.
  void broadcastFromRoot(torch::Tensor& tensor, const std::string& what);
  // Bytes sent by this rank's all-reduces so far (ring all-reduce: about 2 (n-1)/n of the payload).
  int64_t allReducedBytes() const { return allReducedBytes_; }

 private:
  struct Engine;
  ProcessGroup(const DistributedLaunch& launch, std::unique_ptr<Engine> engine);
  [[noreturn]] void fail(const std::string& what, const std::exception& error);
  void requireConnected(const std::string& what) const;

  DistributedLaunch launch_;
  std::unique_ptr<Engine> engine_;
  int64_t allReducedBytes_ = 0;
};

// The shard of a global batch [begin, end) that rank `rank` of `ranks` trains on: contiguous, sizes
// differing by at most one, the lower ranks taking the larger ones.
struct BatchShard {
  int64_t begin = 0;
  int64_t end = 0;
  int64_t count() const { return end - begin; }
};
// Whole groups of `granularity` consecutive meshes go to one rank (a critic's minibatch statistic is per group).
BatchShard batchShard(int64_t begin, int64_t end, int rank, int ranks, int64_t granularity = 1);
// The shard's share of a global batch of globalCount meshes: the weight of its mean loss in the batch's
// (exactly 1 for one process, whose shard is the batch).
double batchShare(const BatchShard& shard, int64_t globalCount);

// What a trainer needs of the group: its shard of each batch, the gradients summed in buckets, a value
// agreed on by every rank. With no group (one process) every call is the identity.
class DataParallel {
 public:
  // kBucketBytes: DDP's default bucket cap; a model below it goes in one all-reduce.
  static constexpr int64_t kBucketBytes = 25 << 20;

  DataParallel() = default;
  explicit DataParallel(ProcessGroup* group, int64_t bucketBytes = kBucketBytes)
      : group_(group), bucketBytes_(bucketBytes) {}

  bool active() const { return group_ != nullptr; }
  bool isRoot() const { return !group_ || group_->rank() == 0; }
  ProcessGroup* group() const { return group_; }
  BatchShard shard(int64_t begin, int64_t end, int64_t granularity = 1) const;

  // Every rank's parameters become rank 0's (at the start of a run, as DDP does).
  void broadcastParameters(const std::vector<torch::Tensor>& parameters, const std::string& what);
  // Sums the parameters' gradients across ranks in buckets of at most bucketBytes (one parameter may
  // exceed it), together with `values` (each rank's share of the step's scalars, such as the loss), which
  // come back summed. Each rank's loss must already be weighted by its batchShare. A parameter without a
  // gradient counts as zeros. Returns whether any rank passed stopRequested (a stop asked of one rank
  // travels with the gradients, so that every rank stops after the same step); one process: false.
  bool sumGradients(const std::vector<torch::Tensor>& parameters, std::vector<double>& values, bool stopRequested,
                    const std::string& what);
  // Rank 0's value on every rank (validation scores: rank 0 validates).
  double fromRoot(double value, const std::string& what);
  // Throws on every rank when any rank's fingerprint (of its dataset) differs from rank 0's.
  void requireSameOnEveryRank(const std::vector<int64_t>& fingerprint, const std::string& what);

 private:
  ProcessGroup* group_ = nullptr;
  int64_t bucketBytes_ = kBucketBytes;
  std::vector<torch::Tensor> buckets_;  // flat float32 buffers, reused across steps
};

}  // namespace n3dmm
