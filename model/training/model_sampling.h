#pragma once
// New meshes from a model file, by any of its generative routes: the GAN generator's prior, the Gaussian
// or the Gaussian mixture fitted to the autoencoder's training codes, or the PCA Gaussian (the linear
// 3DMM's way).
#include <cstdint>
#include <string>
#include <vector>

#include "model/training/checkpoint.h"

namespace n3dmm {

enum class SampleSource { Generator, AutoencoderGaussian, AutoencoderMixture, Pca };

// Every route, in the order tables list them.
inline constexpr SampleSource kSampleSources[] = {SampleSource::Generator, SampleSource::AutoencoderMixture,
                                                  SampleSource::AutoencoderGaussian, SampleSource::Pca};

// "gan", "autoencoder", "gmm", "pca" and back; parsing throws std::invalid_argument naming the accepted words.
SampleSource sampleSourceFromName(const std::string& name);
const char* sampleSourceName(SampleSource source);
// "GAN prior", "autoencoder's latent Gaussian mixture", ...: for sentences.
const char* sampleSourceDescription(SampleSource source);

// Whether the checkpoint holds what the source needs (a generator, an autoencoder, its mixture, a PCA
// basis).
bool canSample(const Checkpoint& checkpoint, SampleSource source);
// The default route: the GAN when there is one, else the autoencoder's mixture, else its Gaussian, else
// PCA.
SampleSource defaultSampleSource(const Checkpoint& checkpoint);

// count meshes (count * V * 3 floats, data units), deterministic in seed; truncation scales the standard
// normal draws. Throws std::runtime_error when the checkpoint lacks the source's part.
std::vector<float> drawSamples(const Checkpoint& checkpoint, SampleSource source, int64_t count,
                               uint64_t seed, double truncation = 1.0);

}  // namespace n3dmm
