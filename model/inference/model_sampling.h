#pragma once
// New meshes from a model file, by any of its generative routes: the mesh GAN's generator, or codes for
// the autoencoder's decoder from the latent GAN, the Gaussian mixture or the Gaussian fitted to its
// training codes, or the PCA Gaussian (the linear 3DMM's way).
#include <cstdint>
#include <string>
#include <vector>

#include "model/format/checkpoint.h"

namespace n3dmm {

enum class SampleSource { Generator, AutoencoderGaussian, AutoencoderMixture, LatentGan, Pca };

// Every route, in the order tables list them.
inline constexpr SampleSource kSampleSources[] = {SampleSource::Generator, SampleSource::LatentGan,
                                                  SampleSource::AutoencoderMixture,
                                                  SampleSource::AutoencoderGaussian, SampleSource::Pca};

// "gan", "latent-gan", "gmm", "autoencoder", "pca" and back; parsing throws std::invalid_argument naming
// the accepted words.
SampleSource sampleSourceFromName(const std::string& name);
const char* sampleSourceName(SampleSource source);
// The names in table order, for messages: "gan, latent-gan, gmm, autoencoder or pca".
std::string sampleSourceChoices();
// "GAN prior", "autoencoder's latent Gaussian mixture", ...: for sentences.
const char* sampleSourceDescription(SampleSource source);

// Whether the checkpoint holds what the source needs (a generator, an autoencoder, its latent GAN or
// mixture, a PCA basis).
bool canSample(const Checkpoint& checkpoint, SampleSource source);
// The default route: the GAN when there is one, else the autoencoder's mixture, else its Gaussian, else
// PCA.
SampleSource defaultSampleSource(const Checkpoint& checkpoint);

// [count, d] float32 codes for the autoencoder's decoder from one of its latent routes (its Gaussian, its
// mixture or its latent GAN), deterministic in seed. The checkpoint must hold what the route needs (see
// canSample); throws std::invalid_argument for the routes that give meshes, not codes.
torch::Tensor latentCodes(const Checkpoint& checkpoint, SampleSource source, int64_t count, uint64_t seed,
                          double truncation = 1.0);

// count meshes (count * V * 3 floats, data units), deterministic in seed; truncation scales the standard
// normal draws. Throws std::runtime_error when the checkpoint lacks the source's part.
std::vector<float> drawSamples(const Checkpoint& checkpoint, SampleSource source, int64_t count,
                               uint64_t seed, double truncation = 1.0);

}  // namespace n3dmm
