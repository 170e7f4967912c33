#include "model/inference/model_sampling.h"

#include <iterator>
#include <stdexcept>

#include "model/latent/latent_sampling.h"
#include "model/inference/mesh_generator.h"
#include "model/inference/morphable_model.h"

namespace n3dmm {

SampleSource sampleSourceFromName(const std::string& name) {
  if (name == "gan") return SampleSource::Generator;
  if (name == "autoencoder") return SampleSource::AutoencoderGaussian;
  if (name == "gmm") return SampleSource::AutoencoderMixture;
  if (name == "latent-gan") return SampleSource::LatentGan;
  if (name == "pca") return SampleSource::Pca;
  throw std::invalid_argument("sample source: expected " + sampleSourceChoices() + ", got '" + name + "'");
}

std::string sampleSourceChoices() {
  std::string text;
  const size_t count = std::size(kSampleSources);
  for (size_t i = 0; i < count; ++i) {
    if (i > 0) text += i + 1 == count ? " or " : ", ";
    text += sampleSourceName(kSampleSources[i]);
  }
  return text;
}

const char* sampleSourceName(SampleSource source) {
  switch (source) {
    case SampleSource::Generator:
      return "gan";
    case SampleSource::AutoencoderGaussian:
      return "autoencoder";
    case SampleSource::AutoencoderMixture:
      return "gmm";
    case SampleSource::LatentGan:
      return "latent-gan";
    case SampleSource::Pca:
      return "pca";
  }
  return "?";
}

const char* sampleSourceDescription(SampleSource source) {
  switch (source) {
    case SampleSource::Generator:
      return "GAN prior";
    case SampleSource::AutoencoderGaussian:
      return "autoencoder's latent Gaussian";
    case SampleSource::AutoencoderMixture:
      return "autoencoder's latent Gaussian mixture";
    case SampleSource::LatentGan:
      return "latent GAN on the autoencoder's codes";
    case SampleSource::Pca:
      return "PCA Gaussian";
  }
  return "?";
}

bool canSample(const Checkpoint& checkpoint, SampleSource source) {
  switch (source) {
    case SampleSource::Generator:
      return checkpoint.generator.has_value();
    case SampleSource::AutoencoderGaussian:
      return checkpoint.autoencoder.has_value();
    case SampleSource::AutoencoderMixture:
      return checkpoint.autoencoder && checkpoint.autoencoder->latentMixture;
    case SampleSource::LatentGan:
      return checkpoint.autoencoder && checkpoint.autoencoder->latentGan;
    case SampleSource::Pca:
      return checkpoint.pca.has_value();
  }
  return false;
}

SampleSource defaultSampleSource(const Checkpoint& checkpoint) {
  if (checkpoint.generator) return SampleSource::Generator;
  if (canSample(checkpoint, SampleSource::AutoencoderMixture)) return SampleSource::AutoencoderMixture;
  if (checkpoint.autoencoder) return SampleSource::AutoencoderGaussian;
  return SampleSource::Pca;
}

torch::Tensor latentCodes(const Checkpoint& checkpoint, SampleSource source, int64_t count, uint64_t seed,
                          double truncation) {
  switch (source) {
    case SampleSource::AutoencoderGaussian: {
      const LatentStatistics& statistics = checkpoint.autoencoder->latentStatistics;
      return gaussianSamples(statistics.mean, statistics.covariance, count, seed, truncation).contiguous();
    }
    case SampleSource::AutoencoderMixture:
      return mixtureSamples(*checkpoint.autoencoder->latentMixture, count, seed, truncation).contiguous();
    case SampleSource::LatentGan:
      return latentGanSamples(*checkpoint.autoencoder->latentGan, count, seed, truncation);
    case SampleSource::Generator:
    case SampleSource::Pca:
      break;
  }
  throw std::invalid_argument(std::string("latentCodes: the ") + sampleSourceDescription(source) +
                              " gives meshes, not codes for the autoencoder");
}

std::vector<float> drawSamples(const Checkpoint& checkpoint, SampleSource source, int64_t count,
                               uint64_t seed, double truncation) {
  if (!canSample(checkpoint, source)) {
    static const char* const kPart[] = {"generator", "autoencoder", "latent mixture", "latent GAN", "PCA basis"};
    throw std::runtime_error(std::string("this model file holds no ") + kPart[static_cast<int>(source)] +
                             " to sample from (--source " + sampleSourceName(source) + ")");
  }
  if (source == SampleSource::Generator) return MeshGenerator(checkpoint).sample(count, seed, truncation);
  if (source != SampleSource::Pca) {
    const torch::Tensor codes = latentCodes(checkpoint, source, count, seed, truncation);
    return MorphableModel(checkpoint).decode(codes.data_ptr<float>(), static_cast<size_t>(count));
  }
  const torch::Tensor normalised = pcaSamples(*checkpoint.pca, count, seed, truncation).contiguous();
  std::vector<float> positions(normalised.data_ptr<float>(),
                               normalised.data_ptr<float>() + normalised.numel());
  checkpoint.normalisation.denormalise(positions.data(), static_cast<size_t>(count));
  return positions;
}

}  // namespace n3dmm
