#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "model/geometry/hierarchy_spirals.h"
#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/mesh_io.h"
#include "model/geometry/subdivision.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kHierarchyOptions = {
    {"template", "FILE", "template mesh (.obj, .ply or .off)", ""},
    {"factors", "F1,F2,...", "decimation factor per level", "4,4,4,4"},
    {"hops", "H[,H...]", "spiral rings per level (one value, or one per level including level 0)", "1"},
    {"dilation", "D[,D...]", "spiral dilation per level (one value, or one per level)", "1"},
    {"reference", "I[,J...]", "reference vertex per connected component (default: largest z of each)", ""},
    {"subdivide", "K", "subdivide the template K times first (midpoint, 4x the triangles each), for benchmarks", "0"},
    {"json", "", "print JSON instead of a table", ""},
};

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int runHierarchy(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "hierarchy",
                             "Builds the quadric-error hierarchy and the spirals of every level, and reports them.",
                             kHierarchyOptions)) return 0;
  const Arguments arguments("hierarchy", kHierarchyOptions, words);
  const std::string templatePath = arguments.requiredText("template");
  const std::vector<int> factors = arguments.integerList("factors", 1, 64);
  HierarchySpiralOptions spiralOptions;
  spiralOptions.hops = arguments.integerList("hops", 1, 16);
  spiralOptions.dilation = arguments.integerList("dilation", 1, 16);
  for (int reference : arguments.integerList("reference", 0, 1 << 30)) spiralOptions.references.push_back(reference);

  Mesh templateMesh = readMesh(templatePath);
  for (long long k = arguments.integer("subdivide", 0, 4); k > 0; --k) templateMesh = subdivideMidpoint(templateMesh);
  const auto hierarchyStart = std::chrono::steady_clock::now();
  const MeshHierarchy hierarchy = buildMeshHierarchy(templateMesh, factors);
  const double hierarchyMs = millisecondsSince(hierarchyStart);
  const auto spiralStart = std::chrono::steady_clock::now();
  const std::vector<SpiralSet> spirals = buildHierarchySpirals(hierarchy, spiralOptions);
  const double spiralMs = millisecondsSince(spiralStart);

  const bool json = arguments.has("json");
  std::ostringstream out;
  if (json) {
    out << "{\n  \"template\": \"" << templatePath << "\",\n  \"levels\": [\n";
  } else {
    out << "template " << templatePath << " (" << templateMesh.vertexCount() << " vertices)\n";
    out << "level  vertices     faces  components  hops  dilation   L  padded  truncated\n";
  }
  for (size_t level = 0; level < hierarchy.levels.size(); ++level) {
    const Mesh& mesh = hierarchy.levels[level].mesh;
    const SpiralSet& set = spirals[level];
    const int componentCount = connectedComponents(mesh.vertexCount(), mesh.triangles).count;
    const double vertices = static_cast<double>(mesh.vertexCount());
    const double padded = vertices > 0 ? 100.0 * static_cast<double>(set.paddedCount) / vertices : 0.0;
    const double truncated = vertices > 0 ? 100.0 * static_cast<double>(set.truncatedCount) / vertices : 0.0;
    const int hops = spiralOptions.hops.size() > 1 ? spiralOptions.hops[level] : (spiralOptions.hops.empty() ? 1 : spiralOptions.hops[0]);
    const int dilation = spiralOptions.dilation.size() > 1 ? spiralOptions.dilation[level]
                                                           : (spiralOptions.dilation.empty() ? 1 : spiralOptions.dilation[0]);
    char line[256];
    if (json) {
      std::snprintf(line, sizeof line,
                    "    {\"level\": %zu, \"vertices\": %zu, \"faces\": %zu, \"components\": %d, \"hops\": %d, "
                    "\"dilation\": %d, \"spiral_length\": %d, \"mean_natural_length\": %.3f, "
                    "\"padded_share\": %.4f, \"truncated_share\": %.4f}%s\n",
                    level, mesh.vertexCount(), mesh.triangleCount(), componentCount, hops, dilation, set.length,
                    set.meanNaturalLength, padded / 100.0, truncated / 100.0,
                    level + 1 < hierarchy.levels.size() ? "," : "");
    } else {
      std::snprintf(line, sizeof line, "%5zu  %8zu  %8zu  %10d  %4d  %8d  %2d  %5.1f%%  %8.1f%%\n", level,
                    mesh.vertexCount(), mesh.triangleCount(), componentCount, hops, dilation, set.length, padded,
                    truncated);
    }
    out << line;
  }
  char timing[256];
  if (json) {
    std::snprintf(timing, sizeof timing, "  ],\n  \"hierarchy_ms\": %.2f,\n  \"spirals_ms\": %.2f,\n  \"total_ms\": %.2f\n}\n",
                  hierarchyMs, spiralMs, hierarchyMs + spiralMs);
  } else {
    std::snprintf(timing, sizeof timing, "hierarchy %.1f ms, spirals %.1f ms, total %.1f ms\n", hierarchyMs, spiralMs,
                  hierarchyMs + spiralMs);
  }
  out << timing;
  std::cout << out.str();
  return 0;
}

}  // namespace n3dmm::cli
