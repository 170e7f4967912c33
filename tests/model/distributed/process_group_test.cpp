// The distributed launch read from each launcher's environment, batch shards, and the collectives of
// ranks joined in one process (threads as ranks on 127.0.0.1): gradients summed in several buckets, values
// from rank 0, and a dataset check that stops every rank.
#include "model/distributed/process_group.h"

#include <gtest/gtest.h>

#include <future>
#include <map>
#include <string>
#include <thread>

#include "tests/model/distributed/free_port.h"

namespace n3dmm {
namespace {

DistributedLaunch launchFrom(const std::map<std::string, std::string>& environment) {
  return distributedLaunchFromEnvironment([&](const char* name) -> const char* {
    const auto found = environment.find(name);
    return found == environment.end() ? nullptr : found->second.c_str();
  });
}

TEST(DistributedLaunch, NoLauncherIsOneProcess) {
  const DistributedLaunch launch = launchFrom({});
  EXPECT_FALSE(launch.distributed());
  EXPECT_EQ(launch.worldSize, 1);
  EXPECT_EQ(launch.launcher, "none");
}

TEST(DistributedLaunch, TorchrunsVariablesJoinItsAgentsStore) {
  const DistributedLaunch launch =
      launchFrom({{"RANK", "3"}, {"WORLD_SIZE", "4"}, {"LOCAL_RANK", "1"}, {"LOCAL_WORLD_SIZE", "2"},
                  {"MASTER_ADDR", "10.0.0.5"}, {"MASTER_PORT", "29400"}, {"TORCHELASTIC_RUN_ID", "none"},
                  {"TORCHELASTIC_USE_AGENT_STORE", "True"}, {"TORCHELASTIC_RESTART_COUNT", "2"}});
  EXPECT_TRUE(launch.distributed());
  EXPECT_EQ(launch.rank, 3);
  EXPECT_EQ(launch.worldSize, 4);
  EXPECT_EQ(launch.localRank, 1);
  EXPECT_EQ(launch.localWorldSize, 2);
  EXPECT_EQ(launch.masterAddress, "10.0.0.5");
  EXPECT_EQ(launch.masterPort, 29400);
  EXPECT_EQ(launch.launcher, "torchrun");
  EXPECT_TRUE(launch.agentHostsStore);
  EXPECT_EQ(launch.storePrefix, "/worker/attempt_2");
  EXPECT_EQ(launch.description(),
            "rank 3 of 4 (local 1 of 2), gloo, rendezvous 10.0.0.5:29400, launched by torchrun");
}

TEST(DistributedLaunch, VariablesSetByHandLetRankZeroHostTheStore) {
  const DistributedLaunch launch = launchFrom({{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_PORT", "29611"}});
  EXPECT_EQ(launch.launcher, "environment");
  EXPECT_FALSE(launch.agentHostsStore);
  EXPECT_EQ(launch.masterAddress, "127.0.0.1");
  EXPECT_EQ(launch.masterPort, 29611);
}

TEST(DistributedLaunch, SlurmsVariablesPutTheRendezvousOnTheFirstNode) {
  const DistributedLaunch launch =
      launchFrom({{"SLURM_PROCID", "5"}, {"SLURM_NTASKS", "8"}, {"SLURM_LOCALID", "1"},
                  {"SLURM_NTASKS_PER_NODE", "2(x4)"}, {"SLURM_JOB_NODELIST", "gpu[07-10]"}});
  EXPECT_EQ(launch.launcher, "slurm");
  EXPECT_EQ(launch.rank, 5);
  EXPECT_EQ(launch.worldSize, 8);
  EXPECT_EQ(launch.localRank, 1);
  EXPECT_EQ(launch.localWorldSize, 2);
  EXPECT_EQ(launch.masterAddress, "gpu07");
  EXPECT_EQ(launch.masterPort, 29500);
  // MASTER_ADDR and MASTER_PORT, when set, win over the node list.
  const DistributedLaunch chosen = launchFrom({{"SLURM_PROCID", "0"}, {"SLURM_NTASKS", "2"},
                                               {"SLURM_NODELIST", "a,b"}, {"MASTER_ADDR", "head"},
                                               {"MASTER_PORT", "4000"}});
  EXPECT_EQ(chosen.masterAddress, "head");
  EXPECT_EQ(chosen.masterPort, 4000);
}

TEST(DistributedLaunch, MalformedVariablesAreNamed) {
  const auto message = [](const std::map<std::string, std::string>& environment) {
    try {
      launchFrom(environment);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message({{"RANK", "1"}}), "RANK and WORLD_SIZE: set both or neither (RANK=1, WORLD_SIZE=)");
  EXPECT_EQ(message({{"RANK", "x"}, {"WORLD_SIZE", "2"}}), "RANK=x: expected an integer in [0, 1048576]");
  EXPECT_EQ(message({{"RANK", "2"}, {"WORLD_SIZE", "2"}}), "rank 2 is outside a world of 2");
  EXPECT_EQ(message({{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_PORT", "70000"}}),
            "MASTER_PORT=70000: expected an integer in [1, 65535]");
  EXPECT_EQ(message({{"SLURM_PROCID", "0"}, {"SLURM_NTASKS", "2"}}),
            "SLURM_JOB_NODELIST is unset: set MASTER_ADDR to rank 0's host");
}

TEST(FirstSlurmHost, TakesTheFirstHostOfRangesAndLists) {
  EXPECT_EQ(firstSlurmHost("node1"), "node1");
  EXPECT_EQ(firstSlurmHost("node1,node2"), "node1");
  EXPECT_EQ(firstSlurmHost("gpu[03-05,07],cpu1"), "gpu03");
  EXPECT_EQ(firstSlurmHost("rack[2,4]-n[1-3],x"), "rack2-n1");
  EXPECT_THROW(firstSlurmHost(""), std::invalid_argument);
  EXPECT_THROW(firstSlurmHost("gpu[03"), std::invalid_argument);
  EXPECT_THROW(firstSlurmHost("gpu[]"), std::invalid_argument);
  EXPECT_THROW(firstSlurmHost("gpu03]"), std::invalid_argument);
  EXPECT_THROW(firstSlurmHost(",gpu1"), std::invalid_argument);
}

TEST(BatchShard, ShardsCoverTheBatchInOrderWithSizesDifferingByAtMostOne) {
  for (int ranks = 1; ranks <= 5; ++ranks) {
    for (int64_t count = 0; count <= 11; ++count) {
      int64_t next = 100;
      for (int rank = 0; rank < ranks; ++rank) {
        const BatchShard shard = batchShard(100, 100 + count, rank, ranks);
        EXPECT_EQ(shard.begin, next);
        EXPECT_GE(shard.count(), count / ranks);
        EXPECT_LE(shard.count(), count / ranks + 1);
        next = shard.end;
      }
      EXPECT_EQ(next, 100 + count) << ranks << " ranks, " << count << " meshes";
    }
  }
}

TEST(BatchShard, WithAGranularityEachRankGetsWholeGroups) {
  const auto shards = [](int64_t count, int ranks, int64_t granularity) {
    std::vector<std::pair<int64_t, int64_t>> result;
    for (int rank = 0; rank < ranks; ++rank) {
      const BatchShard shard = batchShard(0, count, rank, ranks, granularity);
      result.emplace_back(shard.begin, shard.end);
    }
    return result;
  };
  using Shards = std::vector<std::pair<int64_t, int64_t>>;
  EXPECT_EQ(shards(16, 3, 4), (Shards{{0, 8}, {8, 12}, {12, 16}}));
  EXPECT_EQ(shards(10, 3, 4), (Shards{{0, 4}, {4, 8}, {8, 10}}));  // the last group is short
  EXPECT_EQ(shards(3, 2, 4), (Shards{{0, 3}, {3, 3}}));
  EXPECT_EQ(shards(16, 3, 1), (Shards{{0, 6}, {6, 11}, {11, 16}}));
}

// Runs body(rank, group) on `ranks` threads joined as one run; returns what each body returned.
template <typename Body>
auto onRanks(int ranks, Body body) {
  const int port = testing::freePort();
  std::vector<std::future<decltype(body(0, std::declval<ProcessGroup&>()))>> results;
  for (int rank = 0; rank < ranks; ++rank) {
    results.push_back(std::async(std::launch::async, [=] {
      DistributedLaunch launch;
      launch.rank = rank;
      launch.worldSize = ranks;
      launch.masterPort = port;
      launch.launcher = "environment";
      const std::unique_ptr<ProcessGroup> group = ProcessGroup::join(launch, std::chrono::seconds(60));
      return body(rank, *group);
    }));
  }
  std::vector<decltype(body(0, std::declval<ProcessGroup&>()))> values;
  for (auto& result : results) values.push_back(result.get());
  return values;
}

TEST(DataParallel, GradientsAreSummedInSeveralBucketsWithTheValues) {
  // Buckets of 64 bytes: the 5 + 7 + 20 + 1 floats go in buckets [5, 7], [20] and [1 + the 2 values + the
  // stop flag]. Only rank 1 asks to stop; every rank hears it.
  const auto sums = onRanks(3, [](int rank, ProcessGroup& group) {
    DataParallel parallel(&group, 64);
    std::vector<torch::Tensor> parameters;
    for (int64_t size : {5, 7, 20, 1}) {
      torch::Tensor parameter = torch::zeros({size}, torch::kFloat32).requires_grad_(true);
      if (size != 7 || rank != 1) {  // one rank has no gradient for one parameter: it counts as zeros
        parameter.mutable_grad() = torch::arange(size, torch::kFloat32) * static_cast<float>(rank + 1);
      }
      parameters.push_back(parameter);
    }
    std::vector<double> values{0.5 * rank, 1.0};
    EXPECT_TRUE(parallel.sumGradients(parameters, values, rank == 1, "a test step"));
    EXPECT_EQ(values, (std::vector<double>{1.5, 3.0}));
    std::vector<torch::Tensor> gradients;
    for (const auto& parameter : parameters) gradients.push_back(parameter.grad().clone());
    EXPECT_FALSE(parallel.sumGradients(parameters, values, false, "a step no rank stops"));
    return gradients;
  });
  for (const auto& gradients : sums) {
    ASSERT_EQ(gradients.size(), 4u);
    for (size_t p = 0; p < gradients.size(); ++p) {
      const int64_t size = gradients[p].numel();
      const float factor = size == 7 ? 1 + 3 : 1 + 2 + 3;
      EXPECT_TRUE(torch::equal(gradients[p], torch::arange(size, torch::kFloat32) * factor)) << gradients[p];
    }
  }
}

TEST(DataParallel, RankZerosParametersAndValuesReachEveryRank) {
  const auto seen = onRanks(2, [](int rank, ProcessGroup& group) {
    DataParallel parallel(&group);
    torch::Tensor parameter = torch::full({3}, static_cast<float>(rank + 7)).requires_grad_(true);
    parallel.broadcastParameters({parameter}, "the initial weights");
    return std::make_pair(parameter.detach().clone(), parallel.fromRoot(0.25 + rank, "a validation"));
  });
  for (const auto& [parameter, value] : seen) {
    EXPECT_TRUE(torch::equal(parameter, torch::full({3}, 7.0f)));
    EXPECT_EQ(value, 0.25);
  }
}

TEST(DataParallel, RanksWithOtherDataAllStopNamingTheFirstThatDiffers) {
  const auto messages = onRanks(3, [](int rank, ProcessGroup& group) {
    DataParallel parallel(&group);
    try {
      parallel.requireSameOnEveryRank({10, rank == 2 ? 99 : 42}, "training data");
    } catch (const std::runtime_error& error) {
      return std::string(error.what());
    }
    return std::string("(accepted)");
  });
  for (const std::string& message : messages) {
    EXPECT_EQ(message.rfind("rank 2 has other training data than rank 0: every rank must read the same files", 0), 0u)
        << message;
  }
  const auto same = onRanks(2, [](int, ProcessGroup& group) {
    DataParallel(&group).requireSameOnEveryRank({10, 42}, "training data");
    return true;
  });
  EXPECT_EQ(same, (std::vector<bool>{true, true}));
}

}  // namespace
}  // namespace n3dmm
