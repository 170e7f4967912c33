#include "model/distributed/process_group.h"

// Debian's LibTorch is built with Gloo; its c10d header declares the process group only under this macro.
#define USE_C10D_GLOO 1
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>

namespace n3dmm {
namespace {

// How long a failing rank waits for the others to say they failed too, before naming the silent ones.
constexpr auto kFailureReportGrace = std::chrono::seconds(5);
const std::string kFailedKey = "n3dmm/failed/";

int integerVariable(const std::function<const char*(const char*)>& variable, const char* name, int fallback,
                    int low, int high) {
  const char* text = variable(name);
  if (!text || !*text) return fallback;
  size_t used = 0;
  int value = 0;
  try {
    value = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || text[used] != '\0' || value < low || value > high) {
    throw std::invalid_argument(std::string(name) + "=" + text + ": expected an integer in [" + std::to_string(low) +
                                ", " + std::to_string(high) + "]");
  }
  return value;
}

std::string textVariable(const std::function<const char*(const char*)>& variable, const char* name,
                         const std::string& fallback) {
  const char* text = variable(name);
  return text && *text ? std::string(text) : fallback;
}

}  // namespace

std::string DistributedLaunch::description() const {
  std::ostringstream text;
  text << "rank " << rank << " of " << worldSize << " (local " << localRank << " of " << localWorldSize
       << "), gloo, rendezvous " << masterAddress << ":" << masterPort << ", launched by " << launcher;
  return text.str();
}

std::string firstSlurmHost(const std::string& nodeList) {
  // Hosts are separated by commas outside brackets; each bracket holds ranges of a part of the name, whose
  // first value the first host has: "rack[2,4]-n[1-3]" -> "rack2-n1".
  const auto malformed = [&](const std::string& why) {
    return std::invalid_argument("SLURM_JOB_NODELIST=" + nodeList + ": " + why +
                                 " (expected hosts such as node[01-04],gpu7)");
  };
  std::string host;
  for (size_t i = 0; i < nodeList.size() && nodeList[i] != ','; ++i) {
    if (nodeList[i] == ']') throw malformed("a ']' without its '['");
    if (nodeList[i] != '[') {
      host += nodeList[i];
      continue;
    }
    const size_t close = nodeList.find(']', i);
    if (close == std::string::npos) throw malformed("a '[' without its ']'");
    const std::string ranges = nodeList.substr(i + 1, close - i - 1);
    const std::string first = ranges.substr(0, ranges.find_first_of(",-"));
    if (first.empty() || ranges.find('[') != std::string::npos) throw malformed("an empty or nested bracket");
    host += first;
    i = close;
  }
  if (host.empty()) throw malformed("no first host");
  return host;
}

DistributedLaunch distributedLaunchFromEnvironment(const std::function<const char*(const char*)>& variable) {
  DistributedLaunch launch;
  constexpr int kMaxRanks = 1 << 20;
  if (variable("RANK") || variable("WORLD_SIZE")) {
    if (!variable("RANK") || !variable("WORLD_SIZE")) {
      throw std::invalid_argument("RANK and WORLD_SIZE: set both or neither (RANK=" +
                                  textVariable(variable, "RANK", "") +
                                  ", WORLD_SIZE=" + textVariable(variable, "WORLD_SIZE", "") + ")");
    }
    launch.worldSize = integerVariable(variable, "WORLD_SIZE", 1, 1, kMaxRanks);
    launch.rank = integerVariable(variable, "RANK", 0, 0, kMaxRanks);
    launch.localRank = integerVariable(variable, "LOCAL_RANK", 0, 0, kMaxRanks);
    launch.localWorldSize = integerVariable(variable, "LOCAL_WORLD_SIZE", 1, 1, kMaxRanks);
    launch.agentHostsStore = textVariable(variable, "TORCHELASTIC_USE_AGENT_STORE", "") == "True";
    launch.launcher = variable("TORCHELASTIC_RUN_ID") ? "torchrun" : "environment";
    if (launch.agentHostsStore) {
      launch.storePrefix = "/worker/attempt_" + textVariable(variable, "TORCHELASTIC_RESTART_COUNT", "0");
    }
  } else if (variable("SLURM_PROCID") && variable("SLURM_NTASKS")) {
    launch.launcher = "slurm";
    launch.worldSize = integerVariable(variable, "SLURM_NTASKS", 1, 1, kMaxRanks);
    launch.rank = integerVariable(variable, "SLURM_PROCID", 0, 0, kMaxRanks);
    launch.localRank = integerVariable(variable, "SLURM_LOCALID", 0, 0, kMaxRanks);
    // "2(x3),1" on uneven nodes: the leading count is this layout's common case and only shares cores.
    const std::string perNode = textVariable(variable, "SLURM_NTASKS_PER_NODE", "1");
    launch.localWorldSize = std::max(1, std::atoi(perNode.c_str()));
    const std::string nodes =
        textVariable(variable, "SLURM_JOB_NODELIST", textVariable(variable, "SLURM_NODELIST", ""));
    if (!variable("MASTER_ADDR")) {
      if (nodes.empty()) throw std::invalid_argument("SLURM_JOB_NODELIST is unset: set MASTER_ADDR to rank 0's host");
      launch.masterAddress = firstSlurmHost(nodes);
    }
  } else {
    return launch;
  }
  launch.masterAddress = textVariable(variable, "MASTER_ADDR", launch.masterAddress);
  launch.masterPort = integerVariable(variable, "MASTER_PORT", launch.masterPort, 1, 65535);
  if (launch.rank >= launch.worldSize) {
    throw std::invalid_argument("rank " + std::to_string(launch.rank) + " is outside a world of " +
                                std::to_string(launch.worldSize));
  }
  return launch;
}

struct ProcessGroup::Engine {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> gloo;
};

std::unique_ptr<ProcessGroup> ProcessGroup::join(const DistributedLaunch& launch,
                                                 std::chrono::milliseconds timeout) {
  auto engine = std::make_unique<Engine>();
  const std::string where = launch.masterAddress + ":" + std::to_string(launch.masterPort);
  try {
    c10d::TCPStoreOptions storeOptions;
    storeOptions.port = static_cast<std::uint16_t>(launch.masterPort);
    storeOptions.isServer = launch.rank == 0 && !launch.agentHostsStore;
    storeOptions.numWorkers = launch.agentHostsStore ? c10::nullopt : c10::optional<size_t>(launch.worldSize);
    storeOptions.timeout = timeout;
    c10::intrusive_ptr<c10d::Store> store = c10::make_intrusive<c10d::TCPStore>(launch.masterAddress, storeOptions);
    if (!launch.storePrefix.empty()) store = c10::make_intrusive<c10d::PrefixStore>(launch.storePrefix, store);
    engine->store = store;
    auto options = c10d::ProcessGroupGloo::Options::create(timeout);
    // Each rank listens on the interface its hostname resolves to, as torch.distributed does by default;
    // on one machine (the rendezvous on loopback) the loopback itself.
    const bool local = launch.masterAddress == "127.0.0.1" || launch.masterAddress == "localhost";
    options->devices.push_back(local ? c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1")
                                     : c10d::ProcessGroupGloo::createDefaultDevice());
    engine->gloo = c10::make_intrusive<c10d::ProcessGroupGloo>(store, launch.rank, launch.worldSize, options);
  } catch (const std::exception& error) {
    throw std::runtime_error("rank " + std::to_string(launch.rank) + " of " + std::to_string(launch.worldSize) +
                             ": could not join the rendezvous at " + where + " within " +
                             std::to_string(timeout.count() / 1000) + " s: " + error.what());
  }
  return std::unique_ptr<ProcessGroup>(new ProcessGroup(launch, std::move(engine)));
}

ProcessGroup::ProcessGroup(const DistributedLaunch& launch, std::unique_ptr<Engine> engine)
    : launch_(launch), engine_(std::move(engine)) {}

ProcessGroup::~ProcessGroup() = default;

void ProcessGroup::requireConnected(const std::string& what) const {
  if (!engine_->gloo) {
    throw RankLost("rank " + std::to_string(rank()) + " of " + std::to_string(size()) +
                   " cannot take part in " + what + ": it left the group after an earlier failure");
  }
}

void ProcessGroup::fail(const std::string& what, const std::exception& error) {
  // Each failing rank says so in the store; the ranks that stay silent are the ones that died or hang.
  std::string lost;
  try {
    engine_->store->set(kFailedKey + std::to_string(rank()), std::vector<uint8_t>{1});
    // Closing this rank's connections ends the collectives the others may still wait in on it, so that
    // they too fail and report now rather than after the timeout.
    engine_->gloo.reset();
    // One grace period for all of them: the silent ranks' waits must not add up.
    const auto deadline = std::chrono::steady_clock::now() + kFailureReportGrace;
    std::vector<int> silent;
    for (int other = 0; other < size(); ++other) {
      if (other == rank()) continue;
      const std::string key = kFailedKey + std::to_string(other);
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      try {
        if (left.count() > 0) {
          engine_->store->wait({key}, left);
        } else if (!engine_->store->check({key})) {
          silent.push_back(other);
        }
      } catch (const c10::Error&) {  // the wait timed out; a lost store throws std::exception and ends the search
        silent.push_back(other);
      }
    }
    if (silent.empty()) {
      lost = "every other rank failed too";
    } else {
      lost = silent.size() == 1 ? "lost rank " : "lost ranks ";
      for (size_t i = 0; i < silent.size(); ++i) lost += (i ? ", " : "") + std::to_string(silent[i]);
      lost += " (it died or stopped answering)";
    }
  } catch (const std::exception&) {
    lost = launch_.agentHostsStore ? "lost the rendezvous store of torchrun's agent"
                                   : "lost rank 0 (it hosts the rendezvous at " + launch_.masterAddress + ":" +
                                         std::to_string(launch_.masterPort) + ")";
  }
  throw RankLost("rank " + std::to_string(rank()) + " of " + std::to_string(size()) + " " + lost + " during " +
                 what + ": " + error.what());
}

void ProcessGroup::allReduceSum(const std::vector<torch::Tensor>& tensors, const std::string& what) {
  requireConnected(what);
  try {
    std::vector<c10::intrusive_ptr<c10d::Work>> pending;
    for (const torch::Tensor& tensor : tensors) {
      std::vector<at::Tensor> one{tensor};
      pending.push_back(engine_->gloo->allreduce(one));
      allReducedBytes_ += 2 * (size() - 1) * tensor.numel() * static_cast<int64_t>(tensor.element_size()) / size();
    }
    for (auto& work : pending) work->wait();
  } catch (const std::exception& error) {
    fail(what, error);
  }
}

void ProcessGroup::allReduceMax(torch::Tensor& tensor, const std::string& what) {
  requireConnected(what);
  try {
    std::vector<at::Tensor> one{tensor};
    c10d::AllreduceOptions options;
    options.reduceOp = c10d::ReduceOp::MAX;
    engine_->gloo->allreduce(one, options)->wait();
  } catch (const std::exception& error) {
    fail(what, error);
  }
}

void ProcessGroup::broadcastFromRoot(torch::Tensor& tensor, const std::string& what) {
  requireConnected(what);
  try {
    std::vector<at::Tensor> one{tensor};
    engine_->gloo->broadcast(one)->wait();
  } catch (const std::exception& error) {
    fail(what, error);
  }
}

BatchShard batchShard(int64_t begin, int64_t end, int rank, int ranks, int64_t granularity) {
  const int64_t groups = (end - begin + granularity - 1) / granularity;
  const int64_t base = groups / ranks, extra = groups % ranks;
  const int64_t first = rank * base + std::min<int64_t>(rank, extra);
  BatchShard shard;
  shard.begin = std::min(end, begin + first * granularity);
  shard.end = std::min(end, shard.begin + (base + (rank < extra ? 1 : 0)) * granularity);
  return shard;
}

double batchShare(const BatchShard& shard, int64_t globalCount) {
  return static_cast<double>(shard.count()) / static_cast<double>(globalCount);
}

BatchShard DataParallel::shard(int64_t begin, int64_t end, int64_t granularity) const {
  if (!group_) return BatchShard{begin, end};
  return batchShard(begin, end, group_->rank(), group_->size(), granularity);
}

void DataParallel::broadcastParameters(const std::vector<torch::Tensor>& parameters, const std::string& what) {
  if (!group_) return;
  torch::NoGradGuard noGrad;
  for (const torch::Tensor& parameter : parameters) {
    torch::Tensor copy = parameter.detach().contiguous().clone();
    group_->broadcastFromRoot(copy, what);
    parameter.copy_(copy);
  }
}

bool DataParallel::sumGradients(const std::vector<torch::Tensor>& parameters, std::vector<double>& values,
                                bool stopRequested, const std::string& what) {
  if (!group_) return false;
  // Pack the gradients into buckets in parameter order, the values and the stop flag at the end of the
  // last one.
  std::vector<std::pair<size_t, size_t>> bucketRanges;  // parameters [first, last) per bucket
  std::vector<int64_t> bucketSizes;
  const int64_t capacity = bucketBytes_ / static_cast<int64_t>(sizeof(float));
  for (size_t first = 0; first < parameters.size() || bucketRanges.empty();) {
    size_t last = first;
    int64_t size = 0;
    while (last < parameters.size() && (size == 0 || size + parameters[last].numel() <= capacity)) {
      size += parameters[last++].numel();
    }
    bucketRanges.emplace_back(first, last);
    bucketSizes.push_back(size);
    first = last;
  }
  bucketSizes.back() += static_cast<int64_t>(values.size()) + 1;
  buckets_.resize(bucketSizes.size());
  for (size_t b = 0; b < bucketSizes.size(); ++b) {
    if (!buckets_[b].defined() || buckets_[b].numel() != bucketSizes[b]) {
      buckets_[b] = torch::empty({bucketSizes[b]}, torch::kFloat32);
    }
    float* data = buckets_[b].data_ptr<float>();
    for (size_t p = bucketRanges[b].first; p < bucketRanges[b].second; ++p) {
      const torch::Tensor& gradient = parameters[p].grad();
      const int64_t n = parameters[p].numel();
      if (gradient.defined()) {
        const torch::Tensor flat = gradient.contiguous();
        std::copy_n(flat.data_ptr<float>(), n, data);
      } else {
        std::fill_n(data, n, 0.0f);
      }
      data += n;
    }
    if (b + 1 == bucketSizes.size()) {
      for (double value : values) *data++ = static_cast<float>(value);
      *data = stopRequested ? 1.0f : 0.0f;
    }
  }
  group_->allReduceSum(buckets_, what);
  torch::NoGradGuard noGrad;
  bool stopAgreed = false;
  for (size_t b = 0; b < bucketSizes.size(); ++b) {
    const float* data = buckets_[b].data_ptr<float>();
    for (size_t p = bucketRanges[b].first; p < bucketRanges[b].second; ++p) {
      const torch::Tensor& parameter = parameters[p];
      if (!parameter.grad().defined()) parameter.mutable_grad() = torch::zeros_like(parameter);
      torch::Tensor gradient = parameter.mutable_grad();
      gradient.copy_(torch::from_blob(const_cast<float*>(data), gradient.sizes(), torch::kFloat32));
      data += parameter.numel();
    }
    if (b + 1 == bucketSizes.size()) {
      for (double& value : values) value = *data++;
      stopAgreed = *data > 0;
    }
  }
  return stopAgreed;
}

double DataParallel::fromRoot(double value, const std::string& what) {
  if (!group_) return value;
  torch::Tensor tensor = torch::full({1}, value, torch::kFloat64);
  group_->broadcastFromRoot(tensor, what);
  return tensor.item<double>();
}

void DataParallel::requireSameOnEveryRank(const std::vector<int64_t>& fingerprint, const std::string& what) {
  if (!group_) return;
  torch::Tensor mine = torch::tensor(fingerprint, torch::kInt64);
  torch::Tensor root = mine.clone();
  group_->broadcastFromRoot(root, "the check of " + what);
  torch::Tensor differs = torch::full({1}, torch::equal(mine, root) ? int64_t{-1} : int64_t{group_->rank()},
                                      torch::kInt64);
  group_->allReduceMax(differs, "the check of " + what);
  if (differs.item<int64_t>() >= 0) {
    throw std::runtime_error("rank " + std::to_string(differs.item<int64_t>()) + " has other " + what +
                             " than rank 0: every rank must read the same files (a shared folder, or the same "
                             "copy on every machine)");
  }
}

}  // namespace n3dmm
