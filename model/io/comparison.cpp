#include "model/io/comparison.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

namespace n3dmm {
namespace {

constexpr const char* kHeader =
    "method,latent,parameters,epochs,seed,test_error_mean,test_error_median,train_seconds,length";
// Files of version 0.1 have no length column: their networks trained for a fixed number of epochs.
constexpr const char* kHeaderWithoutLength =
    "method,latent,parameters,epochs,seed,test_error_mean,test_error_median,train_seconds";

// Distinct on white and for the common colour-vision deficiencies (Okabe and Ito).
constexpr std::array<std::array<uint8_t, 3>, 8> kPalette = {{{0, 114, 178},
                                                             {213, 94, 0},
                                                             {0, 158, 115},
                                                             {204, 121, 167},
                                                             {230, 159, 0},
                                                             {86, 180, 233},
                                                             {120, 120, 120},
                                                             {0, 0, 0}}};

std::string formatted(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

std::vector<int> latentSizesOf(const std::vector<ComparisonRow>& rows) {
  std::set<int> sizes;
  for (const ComparisonRow& row : rows) sizes.insert(row.latentSize);
  return {sizes.begin(), sizes.end()};
}

}  // namespace

SeedSummary summariseSeeds(const std::vector<ComparisonRow>& rows, const std::string& method, int latent) {
  SeedSummary summary;
  double sum = 0;
  for (const ComparisonRow& row : rows) {
    if (row.method != method || row.latentSize != latent) continue;
    summary.lowestError = summary.seeds == 0 ? row.meanError : std::min(summary.lowestError, row.meanError);
    summary.highestError = std::max(summary.highestError, row.meanError);
    summary.parameters = row.parameters;
    sum += row.meanError;
    ++summary.seeds;
  }
  if (summary.seeds > 0) summary.meanError = sum / summary.seeds;
  return summary;
}

std::vector<ComparisonMethod> comparisonMethods(const std::vector<std::string>& operators,
                                                const std::vector<SpiralOrder>& orders) {
  std::vector<ComparisonMethod> methods;
  std::set<std::string> seen;
  for (const std::string& name : operators) {
    if (name != "spiral" && name != "cheb") {
      throw std::invalid_argument("--operators: unknown operator '" + name + "' (expected spiral or cheb)");
    }
    if (!seen.insert(name).second) throw std::invalid_argument("--operators: '" + name + "' is listed twice");
    methods.push_back({name, name, SpiralOrder::Fixed});
  }
  std::set<SpiralOrder> seenOrders;
  for (SpiralOrder order : orders) {
    if (!seenOrders.insert(order).second) {
      throw std::invalid_argument("--spiral-orders: '" + spiralOrderName(order) + "' is listed twice");
    }
    if (order == SpiralOrder::Fixed && seen.count("spiral")) continue;  // the spiral method already is fixed
    methods.push_back({order == SpiralOrder::Fixed ? "spiral" : "spiral " + spiralOrderName(order), "spiral", order});
    seen.insert(methods.back().name);
  }
  if (methods.empty()) throw std::invalid_argument("compare: no method to train (give --operators or --spiral-orders)");
  methods.push_back({"PCA", "", SpiralOrder::Fixed});
  return methods;
}

std::string comparisonCsv(const std::vector<ComparisonRow>& rows) {
  std::ostringstream out;
  out << kHeader << "\n";
  for (const ComparisonRow& row : rows) {
    out << row.method << "," << row.latentSize << "," << row.parameters << "," << row.epochs << "," << row.seed << ","
        << formatted("%.6f", row.meanError) << "," << formatted("%.6f", row.medianError) << ","
        << formatted("%.1f", row.seconds) << "," << (row.untilConvergence ? "auto" : "fixed") << "\n";
  }
  return out.str();
}

std::vector<ComparisonRow> parseComparisonCsv(const std::string& text, const std::string& sourceName) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || (line != kHeader && line != kHeaderWithoutLength)) {
    throw std::runtime_error(sourceName + ": line 1: expected the header '" + std::string(kHeader) + "'");
  }
  const size_t fieldCount = line == kHeader ? 9 : 8;
  std::vector<ComparisonRow> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
    const auto fail = [&](const std::string& what) {
      return std::runtime_error(sourceName + ": line " + std::to_string(number) + ": " + what);
    };
    if (fields.size() != fieldCount) {
      throw fail("expected " + std::to_string(fieldCount) + " comma-separated fields, got " +
                 std::to_string(fields.size()));
    }
    bool untilConvergence = false;
    if (fieldCount == 9) {
      if (fields[8] != "auto" && fields[8] != "fixed") throw fail("length: expected auto or fixed, got '" + fields[8] + "'");
      untilConvergence = fields[8] == "auto";
    }
    ComparisonRow row;
    row.method = fields[0];
    if (row.method.empty()) throw fail("empty method");
    try {
      size_t used = 0;
      const auto whole = [&](const std::string& field) {
        const long long value = std::stoll(field, &used);
        if (used != field.size() || value < 0) throw std::invalid_argument(field);
        return value;
      };
      const auto real = [&](const std::string& field) {
        const double value = std::stod(field, &used);
        if (used != field.size() || !(value >= 0)) throw std::invalid_argument(field);
        return value;
      };
      row.latentSize = static_cast<int>(whole(fields[1]));
      row.parameters = whole(fields[2]);
      row.epochs = static_cast<int>(whole(fields[3]));
      row.seed = static_cast<uint64_t>(whole(fields[4]));
      row.meanError = real(fields[5]);
      row.medianError = real(fields[6]);
      row.seconds = real(fields[7]);
    } catch (const std::exception&) {
      throw fail("expected non-negative numbers after the method, got '" + line + "'");
    }
    if (row.latentSize < 1) throw fail("latent size must be at least 1");
    row.untilConvergence = untilConvergence;
    rows.push_back(row);
  }
  return rows;
}

std::string comparisonMarkdown(const std::vector<ComparisonRow>& rows, const std::vector<ComparisonMethod>& methods,
                               const std::string& units, const std::string& settings) {
  const std::vector<int> latents = latentSizesOf(rows);
  const std::string unit = units.empty() ? "" : " " + units;
  bool several = false;
  for (const ComparisonRow& row : rows) several = several || summariseSeeds(rows, row.method, row.latentSize).seeds > 1;
  std::ostringstream out;
  out << "# Test error by latent size\n\n" << settings << "\n\n"
      << "Mean per-vertex euclidean error on the test split" << (units.empty() ? "" : " (" + units + ")")
      << (several ? "; a cell of several seeds gives their mean, then the lowest and highest seed's error in "
                    "square brackets"
                  : "")
      << "; parameters in brackets.\n\n| method |";
  for (int latent : latents) out << " d = " << latent << " |";
  out << "\n|---|";
  for (size_t i = 0; i < latents.size(); ++i) out << "---:|";
  out << "\n";
  for (const ComparisonMethod& method : methods) {
    out << "| " << method.name << " |";
    for (int latent : latents) {
      const SeedSummary cell = summariseSeeds(rows, method.name, latent);
      out << " ";
      if (cell.seeds == 0) out << "-";
      if (cell.seeds > 0) out << formatted("%.4f", cell.meanError) << unit;
      if (cell.seeds > 1) {
        out << " [" << formatted("%.4f", cell.lowestError) << ", " << formatted("%.4f", cell.highestError) << "; "
            << cell.seeds << " seeds]";
      }
      if (cell.seeds > 0) out << " (" << cell.parameters << ")";
      out << " |";
    }
    out << "\n";
  }
  return out.str();
}

LinePlot comparisonPlot(const std::vector<ComparisonRow>& rows, const std::vector<ComparisonMethod>& methods,
                        const std::string& units, const std::string& title) {
  LinePlot plot;
  plot.title = title;
  plot.xLabel = "latent size";
  plot.yLabel = "mean per-vertex error" + (units.empty() ? "" : " (" + units + ")");
  for (int latent : latentSizesOf(rows)) plot.xTicks.push_back(latent);
  for (size_t m = 0; m < methods.size(); ++m) {
    PlotSeries series;
    series.name = methods[m].name;
    series.colour = kPalette[m % kPalette.size()];
    for (int latent : latentSizesOf(rows)) {
      const SeedSummary cell = summariseSeeds(rows, methods[m].name, latent);
      if (cell.seeds > 0) series.points.emplace_back(latent, cell.meanError);
    }
    if (!series.points.empty()) plot.series.push_back(series);
  }
  return plot;
}

}  // namespace n3dmm
