#pragma once
// `n3dmm compare`: the paper's comparison as data. Each method (spiral or Chebyshev networks, spiral
// ordering ablations, the PCA baseline) is trained at each latent size; the results become a CSV, a
// Markdown table and a plot of test error against latent size.
#include <cstdint>
#include <string>
#include <vector>

#include "model/io/line_plot.h"
#include "model/nn/spiral_order.h"

namespace n3dmm {

struct ComparisonMethod {
  std::string name;         // "spiral", "cheb", "spiral random-per-mesh", ..., "PCA"
  std::string convolution;  // spiral or cheb; empty for PCA
  SpiralOrder spiralOrder = SpiralOrder::Fixed;
  bool isPca() const { return convolution.empty(); }
};

// Every operator (spiral, cheb) with the fixed ordering, then spiral once per further ordering, then PCA.
// Throws std::invalid_argument for unknown or repeated operators or orders.
std::vector<ComparisonMethod> comparisonMethods(const std::vector<std::string>& operators,
                                                const std::vector<SpiralOrder>& orders);

struct ComparisonRow {
  std::string method;
  int latentSize = 0;
  int64_t parameters = 0;
  int epochs = 0;           // epochs trained; 0 for PCA
  uint64_t seed = 0;
  double meanError = 0;     // mean per-vertex euclidean error on the test split, data units
  double medianError = 0;
  double seconds = 0;       // training time
  bool untilConvergence = false;  // trained until convergence (else for a fixed number of epochs)
};

// method,latent,parameters,epochs,seed,test_error_mean,test_error_median,train_seconds,length (auto or
// fixed); one row per line. Files without the length column (version 0.1) read as fixed.
std::string comparisonCsv(const std::vector<ComparisonRow>& rows);
// Throws std::runtime_error "<sourceName>: line N: ..." for anything comparisonCsv would not write.
std::vector<ComparisonRow> parseComparisonCsv(const std::string& text, const std::string& sourceName);

// What the rows of one method at one latent size say over their seeds.
struct SeedSummary {
  double meanError = 0;  // mean over the seeds of each seed's mean test error
  double lowestError = 0, highestError = 0;
  int seeds = 0;
  int64_t parameters = 0;
};
// The summary of the rows of `method` at `latent`; seeds == 0 when there are none.
SeedSummary summariseSeeds(const std::vector<ComparisonRow>& rows, const std::string& method, int latent);

// A table with one row per method and one column per latent size (error and parameter count), in the
// methods' order; `settings` is printed above it. A cell of several seeds gives their mean and range.
std::string comparisonMarkdown(const std::vector<ComparisonRow>& rows, const std::vector<ComparisonMethod>& methods,
                               const std::string& units, const std::string& settings);
// Test error against latent size (log2 axis), one line per method through its cells' means over seeds.
LinePlot comparisonPlot(const std::vector<ComparisonRow>& rows, const std::vector<ComparisonMethod>& methods,
                        const std::string& units, const std::string& title);

}  // namespace n3dmm
