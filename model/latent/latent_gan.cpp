#include "model/latent/latent_gan.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <stdexcept>

#include "model/core/random.h"
#include "model/nn/cpu_parallel.h"
#include "model/latent/latent_sampling.h"

namespace n3dmm {
namespace {

constexpr int kProgressInterval = 100;

// An MLP with ReLU between its layers, its weights drawn from our own seeded stream (the PyTorch
// default's bound 1/sqrt(in)) so that training is reproducible without touching torch's global RNG.
struct Mlp {
  std::vector<torch::Tensor> weights;  // [out, in]
  std::vector<torch::Tensor> biases;   // [out]

  Mlp(const std::vector<int64_t>& sizes, Random& random) {
    for (size_t i = 0; i + 1 < sizes.size(); ++i) {
      const double bound = 1.0 / std::sqrt(static_cast<double>(sizes[i]));
      auto draw = [&](std::vector<int64_t> shape) {
        torch::Tensor values = torch::empty(shape, torch::kFloat32);
        float* data = values.data_ptr<float>();
        for (int64_t k = 0; k < values.numel(); ++k) data[k] = static_cast<float>(random.uniform(-bound, bound));
        return values.requires_grad_(true);
      };
      weights.push_back(draw({sizes[i + 1], sizes[i]}));
      biases.push_back(draw({sizes[i + 1]}));
    }
  }

  torch::Tensor forward(torch::Tensor x) const {
    for (size_t i = 0; i < weights.size(); ++i) {
      x = torch::linear(x, weights[i], biases[i]);
      if (i + 1 < weights.size()) x = torch::relu(x);
    }
    return x;
  }

  std::vector<torch::Tensor> parameters() const {
    std::vector<torch::Tensor> all = weights;
    all.insert(all.end(), biases.begin(), biases.end());
    return all;
  }
};

std::vector<int64_t> layerSizes(int64_t in, const LatentGanOptions& options, int64_t out) {
  std::vector<int64_t> sizes{in};
  for (int i = 0; i < options.hiddenLayers; ++i) sizes.push_back(options.width);
  sizes.push_back(out);
  return sizes;
}

torch::Tensor noise(int64_t count, int64_t size, Random& random) {
  return standardNormals(count, size, random.nextU64()).to(torch::kFloat32);
}

torch::Tensor realBatch(const torch::Tensor& codes, int64_t count, Random& random) {
  std::vector<int64_t> rows(static_cast<size_t>(count));
  for (int64_t& row : rows) row = static_cast<int64_t>(random.below(static_cast<uint64_t>(codes.size(0))));
  return codes.index_select(0, torch::tensor(rows, torch::kInt64));
}

torch::Tensor uniformColumn(int64_t count, Random& random) {
  torch::Tensor column = torch::empty({count, 1}, torch::kFloat32);
  float* values = column.data_ptr<float>();
  for (int64_t i = 0; i < count; ++i) values[i] = static_cast<float>(random.uniform());
  return column;
}

void checkOptions(const LatentGanOptions& options) {
  if (options.width < 1 || options.hiddenLayers < 0 || options.steps < 0 || options.criticSteps < 1 ||
      options.batchSize < 1 || !(options.learningRate > 0) || !(options.criticLearningRate > 0) ||
      !(options.gradientPenalty >= 0)) {
    throw std::invalid_argument(
        "latent GAN: expected width >= 1, hidden layers >= 0, steps >= 0, critic steps >= 1, batch >= 1, "
        "learning rates > 0 and gradient penalty >= 0");
  }
}

// Standardised codes: one learning rate suits every dimension, whatever the encoder's scale. Keeps the mean
// and scale in gan to map the generator's output back.
torch::Tensor standardisedCodes(const torch::Tensor& x64, LatentGan& gan) {
  const torch::Tensor mean = x64.mean(0);
  const torch::Tensor scale = x64.std(0).clamp_min(1e-6 * std::max(1.0, x64.std(0).max().item<double>()));
  gan.codeMean = mean.to(torch::kFloat32);
  gan.codeScale = scale.to(torch::kFloat32);
  return ((x64 - mean) / scale).to(torch::kFloat32);
}

// Adam with beta1 0, which trained the GAN best (see LatentGanOptions).
torch::optim::Adam adam(const Mlp& network, double learningRate) {
  return torch::optim::Adam(network.parameters(), torch::optim::AdamOptions(learningRate).betas({0.0, 0.9}));
}

// The critic's distance estimates of the last kProgressInterval generator updates, which progress and the
// report average.
struct RecentDistances {
  std::deque<double> values;

  void add(double value) {
    values.push_back(value);
    if (values.size() > kProgressInterval) values.pop_front();
  }

  double mean() const {
    double sum = 0;
    for (double value : values) sum += value;
    return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
  }
};

// One WGAN-GP critic update on a batch of real and generated codes; returns the critic's
// mean(real) - mean(fake) on it.
torch::Tensor criticUpdate(const Mlp& critic, torch::optim::Adam& optimiser, const Mlp& generator,
                           const torch::Tensor& real, const LatentGanOptions& options, Random& random) {
  const int64_t batch = options.batchSize;
  const torch::Tensor realCodes = realBatch(real, batch, random);
  torch::Tensor fakeCodes;
  {
    torch::NoGradGuard noGrad;
    fakeCodes = generator.forward(noise(batch, real.size(1), random));
  }
  // The gradient penalty holds the critic near 1-Lipschitz on points between real and fake codes.
  const torch::Tensor epsilon = uniformColumn(batch, random);
  const torch::Tensor between = (epsilon * realCodes + (1 - epsilon) * fakeCodes).requires_grad_(true);
  const torch::Tensor betweenScores = critic.forward(between);
  const torch::Tensor gradient =
      torch::autograd::grad({betweenScores.sum()}, {between}, {}, /*retain_graph=*/true,
                            /*create_graph=*/true)[0];
  const torch::Tensor penalty = (gradient.norm(2, 1) - 1).square().mean();
  const torch::Tensor distance = critic.forward(realCodes).mean() - critic.forward(fakeCodes).mean();
  const torch::Tensor loss = -distance + options.gradientPenalty * penalty;
  optimiser.zero_grad();
  loss.backward();
  optimiser.step();
  return distance;
}

void generatorUpdate(const Mlp& generator, torch::optim::Adam& optimiser, const Mlp& critic, int64_t batch,
                     int64_t d, Random& random) {
  const torch::Tensor generatorLoss = -critic.forward(generator.forward(noise(batch, d, random))).mean();
  optimiser.zero_grad();
  generatorLoss.backward();
  optimiser.step();
}

// Copies of the trained generator's layers that no longer track gradients.
void keepGenerator(const Mlp& generator, LatentGan& gan) {
  for (size_t i = 0; i < generator.weights.size(); ++i) {
    gan.weights.push_back(generator.weights[i].detach().clone());
    gan.biases.push_back(generator.biases[i].detach().clone());
  }
}

}  // namespace

LatentGan trainLatentGan(const torch::Tensor& codes, const LatentGanOptions& options,
                         const std::function<bool(int, double)>& progress, LatentGanReport* report) {
  checkOptions(options);
  // OpenBLAS's own threads fight torch's and other processes' for the cores: the ring test took 166 s
  // instead of 25 s in a loaded test suite with them.
  useSingleThreadedBlas();
  if (!codes.defined() || codes.dim() != 2 || codes.size(0) < 2 || codes.size(1) < 1) {
    throw std::invalid_argument("latent GAN: expected at least 2 codes of shape (N, d)");
  }
  const torch::Tensor x64 = codes.detach().to(torch::kCPU, torch::kFloat64).contiguous();
  if (!torch::isfinite(x64).all().item<bool>()) throw std::invalid_argument("latent GAN: a code is not finite");
  const auto started = std::chrono::steady_clock::now();
  const int64_t d = x64.size(1);

  LatentGan gan;
  const torch::Tensor real = standardisedCodes(x64, gan);

  Random random(options.seed * 0x9E3779B97F4A7C15ull + 0x5851F42D4C957F2Dull);
  const Mlp generator(layerSizes(d, options, d), random);
  const Mlp critic(layerSizes(d, options, 1), random);
  torch::optim::Adam generatorOptimiser = adam(generator, options.learningRate);
  torch::optim::Adam criticOptimiser = adam(critic, options.criticLearningRate);

  RecentDistances recentDistances;
  int step = 0;
  for (; step < options.steps; ++step) {
    for (int k = 0; k < options.criticSteps; ++k) {
      const torch::Tensor distance = criticUpdate(critic, criticOptimiser, generator, real, options, random);
      if (k + 1 == options.criticSteps) recentDistances.add(distance.item<double>());
    }
    generatorUpdate(generator, generatorOptimiser, critic, options.batchSize, d, random);
    if (progress && (step + 1) % kProgressInterval == 0) {
      if (!progress(step + 1, recentDistances.mean())) {
        ++step;
        break;
      }
    }
  }

  keepGenerator(generator, gan);
  if (report) {
    report->steps = step;
    report->wassersteinEstimate = recentDistances.mean();
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  }
  return gan;
}

torch::Tensor latentGanSamples(const LatentGan& gan, int64_t count, uint64_t seed, double truncation) {
  if (gan.empty()) throw std::invalid_argument("latent GAN: no generator layers");
  useSingleThreadedBlas();
  torch::NoGradGuard noGrad;
  torch::Tensor x = standardNormals(count, gan.noiseSize(), seed, truncation).to(torch::kFloat32);
  for (size_t i = 0; i < gan.weights.size(); ++i) {
    x = torch::linear(x, gan.weights[i], gan.biases[i]);
    if (i + 1 < gan.weights.size()) x = torch::relu(x);
  }
  return (gan.codeMean + gan.codeScale * x).contiguous();
}

std::string latentGanProblem(const LatentGan& gan, int64_t d) {
  if (gan.empty()) return "no generator layers";
  if (gan.weights.size() != gan.biases.size()) return "as many weights as biases expected";
  auto floatVector = [d](const torch::Tensor& t) {
    return t.defined() && t.scalar_type() == torch::kFloat32 && t.dim() == 1 && t.size(0) == d;
  };
  if (!floatVector(gan.codeMean) || !floatVector(gan.codeScale)) {
    return "code mean and scale: expected float32 of shape (" + std::to_string(d) + ")";
  }
  if (!torch::isfinite(gan.codeMean).all().item<bool>() || !(gan.codeScale > 0).all().item<bool>()) {
    return "code mean and scale: expected finite values and positive scales";
  }
  int64_t inputs = gan.noiseSize();
  for (size_t i = 0; i < gan.weights.size(); ++i) {
    const torch::Tensor& w = gan.weights[i];
    const torch::Tensor& b = gan.biases[i];
    const std::string layer = "layer " + std::to_string(i);
    if (!w.defined() || w.scalar_type() != torch::kFloat32 || w.dim() != 2 || w.size(0) < 1) {
      return layer + ": expected float32 weights of shape (out, in)";
    }
    if (w.size(1) != inputs) {
      return layer + " takes " + std::to_string(w.size(1)) + " inputs, the layer before gives " +
             std::to_string(inputs);
    }
    if (!b.defined() || b.scalar_type() != torch::kFloat32 || b.dim() != 1 || b.size(0) != w.size(0)) {
      return layer + ": expected float32 biases of shape (" + std::to_string(w.size(0)) + ")";
    }
    if (!torch::isfinite(w).all().item<bool>() || !torch::isfinite(b).all().item<bool>()) {
      return layer + ": a value is not finite";
    }
    inputs = w.size(0);
  }
  if (inputs != d) {
    return "the last layer gives " + std::to_string(inputs) + " values, the latent size is " + std::to_string(d);
  }
  return {};
}

std::string latentGanText(const LatentGan& gan, const LatentGanReport& report) {
  char text[160];
  const int64_t hidden = static_cast<int64_t>(gan.weights.size()) - 1;
  std::snprintf(text, sizeof text,
                "%lld x %lld ReLU MLP on %lld-d noise, %d steps in %.0f s, Wasserstein estimate %.3g",
                static_cast<long long>(hidden), static_cast<long long>(hidden > 0 ? gan.weights[0].size(0) : 0),
                static_cast<long long>(gan.noiseSize()), report.steps, report.seconds, report.wassersteinEstimate);
  return text;
}

}  // namespace n3dmm
