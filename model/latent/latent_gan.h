#pragma once
// A latent WGAN-GP (Achlioptas et al. 2018's l-GAN): a small MLP generator trained against an MLP critic
// on the autoencoder's training codes; its codes are decoded by the autoencoder's decoder. Where a Gaussian
// or a mixture must put mass between clusters, a generator can learn curved, thin supports. The model file
// keeps the generator only: the critic serves training.
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace n3dmm {

struct LatentGan {
  // Layer i: weights[i] [out, in] and biases[i] [out], float32, ReLU after every layer but the last. The
  // first takes standard normal noise [noiseSize()]; the last gives the standardised code, so
  // code = codeMean + codeScale * output.
  std::vector<torch::Tensor> weights;
  std::vector<torch::Tensor> biases;
  torch::Tensor codeMean;   // [d] float32
  torch::Tensor codeScale;  // [d] float32, positive

  bool empty() const { return weights.empty(); }
  int64_t noiseSize() const { return weights.empty() ? 0 : weights.front().size(1); }
};

struct LatentGanOptions {
  // Measured on the ring of eight Gaussians (tests/model/latent/latent_gan_test.cpp): ReLU beat leaky ReLU,
  // and the critic learning 4x faster than the generator with Adam's beta1 0 (Heusel et al.'s two
  // time-scale rule) covered every mode soonest.
  int width = 128;          // hidden units per layer, both networks
  int hiddenLayers = 2;     // per network
  int steps = 12000;        // generator updates
  int criticSteps = 5;      // critic updates per generator update
  int batchSize = 64;
  double learningRate = 1e-4;        // generator's
  double criticLearningRate = 4e-4;
  double gradientPenalty = 10.0;
  uint64_t seed = 1;
};

struct LatentGanReport {
  int steps = 0;                  // generator updates done
  double wassersteinEstimate = 0;  // the critic's mean(real) - mean(fake) over the last 100 updates
  double seconds = 0;
};

// Trains on codes [N, d] (float32 or float64, N >= 2). progress(step, wassersteinEstimate) is called every
// 100 generator updates and may return false to stop early (the generator so far is returned). Throws
// std::invalid_argument for too few or non-finite codes or bad options. Deterministic in options.seed.
LatentGan trainLatentGan(const torch::Tensor& codes, const LatentGanOptions& options = {},
                         const std::function<bool(int, double)>& progress = {}, LatentGanReport* report = nullptr);

// [count, d] float32 codes, deterministic in seed: the generator applied to standard normals times truncation.
torch::Tensor latentGanSamples(const LatentGan& gan, int64_t count, uint64_t seed, double truncation = 1.0);

// What is wrong with a latent GAN for latent size d ("layer 1 takes 64 inputs, layer 0 gives 256"), or
// empty: the layers must chain, the last give d values, every value be finite and the scales positive.
std::string latentGanProblem(const LatentGan& gan, int64_t d);

// "2 x 128 ReLU MLP on 16-d noise, 3000 steps in 41 s, Wasserstein estimate 0.031".
std::string latentGanText(const LatentGan& gan, const LatentGanReport& report);

}  // namespace n3dmm
