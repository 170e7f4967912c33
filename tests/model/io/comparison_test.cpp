#include "model/io/comparison.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace n3dmm {
namespace {

std::vector<ComparisonRow> someRows() {
  return {{"spiral", 8, 30000, 20, 1, 0.512345, 0.4, 100.5},
          {"cheb", 8, 25000, 20, 1, 0.701, 0.6, 150.0},
          {"PCA", 8, 121872, 0, 1, 0.9, 0.8, 0},
          {"spiral", 16, 31000, 20, 1, 0.3, 0.25, 101.0},
          {"PCA", 16, 243744, 0, 1, 0.7, 0.6, 0}};
}

TEST(Comparison, MethodsAreOperatorsThenOrderingsThenPca) {
  const std::vector<ComparisonMethod> methods =
      comparisonMethods({"spiral", "cheb"}, {SpiralOrder::Fixed, SpiralOrder::RandomPerEpoch});
  ASSERT_EQ(methods.size(), 4u);
  EXPECT_EQ(methods[0].name, "spiral");
  EXPECT_EQ(methods[1].name, "cheb");
  EXPECT_EQ(methods[1].convolution, "cheb");
  EXPECT_EQ(methods[2].name, "spiral random-per-epoch");
  EXPECT_EQ(methods[2].spiralOrder, SpiralOrder::RandomPerEpoch);
  EXPECT_TRUE(methods[3].isPca());
  // Orderings alone: the fixed one is the spiral method.
  const auto ablation = comparisonMethods({}, {SpiralOrder::Fixed, SpiralOrder::RandomPerMesh});
  ASSERT_EQ(ablation.size(), 3u);
  EXPECT_EQ(ablation[0].name, "spiral");
  EXPECT_EQ(ablation[1].name, "spiral random-per-mesh");
  EXPECT_THROW(comparisonMethods({"spectral"}, {}), std::invalid_argument);
  EXPECT_THROW(comparisonMethods({"cheb", "cheb"}, {}), std::invalid_argument);
  EXPECT_THROW(comparisonMethods({}, {}), std::invalid_argument);
}

TEST(Comparison, CsvRoundTripsAndBadLinesNameTheLine) {
  const std::vector<ComparisonRow> rows = someRows();
  const std::vector<ComparisonRow> back = parseComparisonCsv(comparisonCsv(rows), "results.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].method, rows[i].method);
    EXPECT_EQ(back[i].latentSize, rows[i].latentSize);
    EXPECT_EQ(back[i].parameters, rows[i].parameters);
    EXPECT_EQ(back[i].epochs, rows[i].epochs);
    EXPECT_NEAR(back[i].meanError, rows[i].meanError, 1e-6);
    EXPECT_NEAR(back[i].seconds, rows[i].seconds, 0.05);
  }
  std::string text = comparisonCsv(rows);
  text += "spiral,32,1,2\n";
  try {
    parseComparisonCsv(text, "results.csv");
    FAIL() << "accepted a short line";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("results.csv: line 7"), std::string::npos) << error.what();
  }
  EXPECT_THROW(parseComparisonCsv("method,latent\n", "results.csv"), std::runtime_error);
  EXPECT_THROW(parseComparisonCsv(comparisonCsv({}) + "spiral,x,1,1,1,0.1,0.1,1\n", "r"), std::runtime_error);
}

TEST(Comparison, MarkdownHasAColumnPerLatentAndARowPerMethod) {
  const auto methods = comparisonMethods({"spiral", "cheb"}, {});
  const std::string table = comparisonMarkdown(someRows(), methods, "mm", "Dataset X.");
  EXPECT_NE(table.find("| method | d = 8 | d = 16 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| spiral | 0.5123 mm (30000) | 0.3000 mm (31000) |"), std::string::npos) << table;
  EXPECT_NE(table.find("| cheb | 0.7010 mm (25000) | - |"), std::string::npos) << table;
  EXPECT_NE(table.find("| PCA | 0.9000 mm (121872) | 0.7000 mm (243744) |"), std::string::npos) << table;
  EXPECT_NE(table.find("Dataset X."), std::string::npos);
}

TEST(Comparison, CellsOfSeveralSeedsGiveTheirMeanAndRange) {
  std::vector<ComparisonRow> rows = someRows();
  rows.push_back({"spiral", 8, 30000, 25, 2, 0.612345, 0.5, 120.0});
  rows.push_back({"spiral", 8, 30000, 22, 3, 0.412345, 0.3, 110.0});
  const SeedSummary cell = summariseSeeds(rows, "spiral", 8);
  EXPECT_EQ(cell.seeds, 3);
  EXPECT_NEAR(cell.meanError, 0.512345, 1e-12);
  EXPECT_DOUBLE_EQ(cell.lowestError, 0.412345);
  EXPECT_DOUBLE_EQ(cell.highestError, 0.612345);
  EXPECT_EQ(cell.parameters, 30000);
  EXPECT_EQ(summariseSeeds(rows, "cheb", 16).seeds, 0);

  const auto methods = comparisonMethods({"spiral", "cheb"}, {});
  const std::string table = comparisonMarkdown(rows, methods, "mm", "Dataset X.");
  EXPECT_NE(table.find("| spiral | 0.5123 mm [0.4123, 0.6123; 3 seeds] (30000) | 0.3000 mm (31000) |"),
            std::string::npos) << table;
  EXPECT_NE(table.find("lowest and highest seed's error"), std::string::npos) << table;
  const LinePlot plot = comparisonPlot(rows, methods, "mm", "title");
  ASSERT_EQ(plot.series[0].points.size(), 2u);
  EXPECT_NEAR(plot.series[0].points[0].second, 0.512345, 1e-12);
  // One seed per cell: no range, no note.
  EXPECT_EQ(comparisonMarkdown(someRows(), methods, "mm", "X.").find("seed"), std::string::npos);
}

TEST(Comparison, PlotHasOneLinePerMethodWithItsPoints) {
  const auto methods = comparisonMethods({"spiral", "cheb"}, {});
  const LinePlot plot = comparisonPlot(someRows(), methods, "mm", "title");
  ASSERT_EQ(plot.series.size(), 3u);
  EXPECT_EQ(plot.series[0].name, "spiral");
  EXPECT_EQ(plot.series[0].points, (std::vector<std::pair<double, double>>{{8, 0.512345}, {16, 0.3}}));
  EXPECT_EQ(plot.series[1].points.size(), 1u);
  EXPECT_NE(plot.series[0].colour, plot.series[1].colour);
  EXPECT_EQ(plot.xTicks, (std::vector<double>{8, 16}));
  EXPECT_NE(plot.yLabel.find("mm"), std::string::npos);
}

}  // namespace
}  // namespace n3dmm
