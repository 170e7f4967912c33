#include "model/training/model_sampling.h"

#include <stdexcept>

#include "model/training/latent_sampling.h"
#include "model/training/mesh_generator.h"
#include "model/training/morphable_model.h"

namespace n3dmm {

SampleSource sampleSourceFromName(const std::string& name) {
  if (name == "gan") return SampleSource::Generator;
  if (name == "autoencoder") return SampleSource::AutoencoderGaussian;
  if (name == "gmm") return SampleSource::AutoencoderMixture;
  if (name == "latent-gan") return SampleSource::LatentGan;
  if (name == "pca") return SampleSource::Pca;
  throw std::invalid_argument("sample source: expected gan, latent-gan, gmm, autoencoder or pca, got '" + name +
                              "'");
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

std::vector<float> drawSamples(const Checkpoint& checkpoint, SampleSource source, int64_t count,
                               uint64_t seed, double truncation) {
  if (!canSample(checkpoint, source)) {
    static const char* const kPart[] = {"generator", "autoencoder", "latent mixture", "latent GAN", "PCA basis"};
    throw std::runtime_error(std::string("this model file holds no ") + kPart[static_cast<int>(source)] +
                             " to sample from (--source " + sampleSourceName(source) + ")");
  }
  if (source == SampleSource::Generator) return MeshGenerator(checkpoint).sample(count, seed, truncation);
  if (source == SampleSource::AutoencoderGaussian) {
    const LatentStatistics& statistics = checkpoint.autoencoder->latentStatistics;
    const torch::Tensor codes =
        gaussianSamples(statistics.mean, statistics.covariance, count, seed, truncation).contiguous();
    MorphableModel model(checkpoint);
    return model.decode(codes.data_ptr<float>(), static_cast<size_t>(count));
  }
  if (source == SampleSource::AutoencoderMixture) {
    const torch::Tensor codes =
        mixtureSamples(*checkpoint.autoencoder->latentMixture, count, seed, truncation).contiguous();
    MorphableModel model(checkpoint);
    return model.decode(codes.data_ptr<float>(), static_cast<size_t>(count));
  }
  if (source == SampleSource::LatentGan) {
    const torch::Tensor codes = latentGanSamples(*checkpoint.autoencoder->latentGan, count, seed, truncation);
    MorphableModel model(checkpoint);
    return model.decode(codes.data_ptr<float>(), static_cast<size_t>(count));
  }
  const torch::Tensor normalised = pcaSamples(*checkpoint.pca, count, seed, truncation).contiguous();
  std::vector<float> positions(normalised.data_ptr<float>(),
                               normalised.data_ptr<float>() + normalised.numel());
  checkpoint.normalisation.denormalise(positions.data(), static_cast<size_t>(count));
  return positions;
}

}  // namespace n3dmm
