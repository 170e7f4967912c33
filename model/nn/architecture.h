#pragma once
// What a spiral autoencoder looks like: the hierarchy, the spirals and the filters of every layer.
#include <map>
#include <string>
#include <vector>

namespace n3dmm {

// Levels: level 0 is the template, level i+1 the template decimated by factors[0..i]. The encoder runs
// one spiral convolution (ELU) per level 0..L-1 then down-samples, then a fully connected layer to the
// latent code. The decoder mirrors it: a fully connected layer to the coarsest level with
// decoderFilters[0] channels, then per level (coarse to fine) an up-sampling and a spiral convolution
// (ELU) with decoderFilters[1..L] channels, then a final spiral convolution to 3 channels without
// activation on level 0 (the paper's extra final convolution).
struct Architecture {
  std::string preset = "simple";      // simple, large, dilated, coma or custom
  std::string convolution = "spiral"; // spiral, or cheb (COMA's spectral Chebyshev filters)
  int chebOrder = 6;                  // K: Chebyshev polynomials T_0..T_{K-1} of the scaled Laplacian
  std::vector<int> factors;           // decimation factor per level, e.g. 4,4,4,4
  std::vector<int> encoderFilters;    // output channels of the encoder convolution on levels 0..L-1
  std::vector<int> decoderFilters;    // L+1 values: the coarsest level's channels, then each convolution's
  std::vector<int> hops;              // spiral rings per level, L+1 values (levels 0..L)
  std::vector<int> dilation;          // spiral dilation per level, L+1 values
  int latentSize = 16;
  // Models imported from the reference PyTorch code: its decoder's first layer also writes the coarsest
  // level's dummy vertex, which up-sampling carries to the next level, so the first decoder convolution
  // reads those values (not zeros) in its padding slots. Spiral networks only.
  bool decoderDummyVertex = false;

  size_t levelCount() const { return factors.size() + 1; }

  // The paper's presets: simple ([16,16,16,32] / [32,32,16,16,16], 1-hop), large ([64,64,64,128] /
  // [128,64,64,64,64], 1-hop), dilated ([16,32,64,128] / [128,64,32,32,16], hops 2,2,1,1,1, dilation
  // 2,2,1,1,1), and coma (the simple filters, which are COMA's, with Chebyshev convolutions of order 6).
  // Throws std::invalid_argument naming the preset otherwise.
  static Architecture fromPreset(const std::string& name, int latentSize);

  // Throws std::invalid_argument with the field and the expectation when sizes disagree or values are out
  // of range (filters 1..4096, latent 1..4096, factors 1..64, hops 1..8, dilation 1..8).
  void validate() const;

  bool usesSpirals() const { return convolution == "spiral"; }

  // A line-based "key = v1,v2" text form, stable across versions (the checkpoint stores it; files
  // written before the convolution keys existed read as spiral).
  std::string toText() const;
  static Architecture fromText(const std::string& text);  // throws std::runtime_error naming the key
};

}  // namespace n3dmm
