// Dataset section: the model file's own test meshes, and the train/test meshes of an opened dataset of the
// same topology; pick one to show its ground truth and reconstructions and load its code, or hand it to
// the interpolation and analogy.
#include <imgui.h>

#include <string>

#include "ui/panels.h"

namespace n3dmm {

void drawDatasetPanel(PanelContext& context) {
  Explorer& explorer = context.explorer;
  if (!explorer.hasModel()) return;
  if (ImGui::Button("Open dataset...")) {
    openFileBrowser(context, BrowsePurpose::OpenDataset);
  }
  context.items.note("dataset/open");
  ImGui::SameLine();
  ImGui::TextWrapped("%s", explorer.hasDataset() ? explorer.datasetName().c_str() : "no dataset open");

  SampleSplit& split = context.state.shownSplit;
  if (explorer.sampleCount(split) == 0) split = SampleSplit::Bundled;
  for (SampleSplit option : {SampleSplit::Bundled, SampleSplit::Train, SampleSplit::Test, SampleSplit::Generated}) {
    if (option != SampleSplit::Bundled && explorer.sampleCount(option) == 0) continue;
    if (option != SampleSplit::Bundled) ImGui::SameLine();
    const std::string label = std::string(option == SampleSplit::Bundled ? "model file" : splitName(option)) + " (" +
                              std::to_string(explorer.sampleCount(option)) + ")";
    if (ImGui::RadioButton(label.c_str(), split == option)) split = option;
    context.items.note(std::string("dataset/split/") + splitName(option));
  }

  const size_t count = explorer.sampleCount(split);
  const auto& selected = explorer.selectedSample();
  ImGui::BeginChild("samples", ImVec2(0, 160), true);
  ImGuiListClipper clipper;
  clipper.Begin(static_cast<int>(count));
  while (clipper.Step()) {
    for (int row = clipper.DisplayStart; row < clipper.DisplayEnd; ++row) {
      const SampleRef sample{split, static_cast<size_t>(row)};
      const std::string label = std::to_string(row) + "  " + explorer.sampleLabel(sample);
      if (ImGui::Selectable(label.c_str(), selected && *selected == sample)) {
        try {
          explorer.selectSample(sample);
        } catch (const std::exception& error) {
          context.error = std::string("Could not show that mesh:\n") + error.what();
        }
      }
      context.items.note("dataset/sample/" + std::to_string(row));
    }
  }
  ImGui::EndChild();

  if (!selected) {
    ImGui::TextDisabled("Pick a mesh to compare it with its reconstructions.");
    return;
  }
  ImGui::Text("selected: %s", explorer.sampleLabel(*selected).c_str());
  if (ImGui::Button("Interpolate from")) explorer.interpolation().from = *selected;
  context.items.note("dataset/interpolation-from");
  ImGui::SameLine();
  if (ImGui::Button("Interpolate to")) explorer.interpolation().to = *selected;
  context.items.note("dataset/interpolation-to");
  ImGui::SameLine();
  ImGui::TextDisabled("analogy:");
  for (int slot = 0; slot < 3; ++slot) {
    ImGui::SameLine();
    const char* names[] = {"A", "B", "C"};
    std::optional<SampleRef>* target[] = {&explorer.analogy().a, &explorer.analogy().b, &explorer.analogy().c};
    if (ImGui::Button(names[slot])) *target[slot] = *selected;
    context.items.note(std::string("dataset/analogy-") + names[slot]);
  }
  const auto attributes = explorer.sampleAttributes(*selected);
  if (!attributes.empty() && ImGui::TreeNode("attributes")) {
    for (const auto& [name, value] : attributes) ImGui::Text("%-22s %8.3f", name.c_str(), value);
    ImGui::TreePop();
  }
}

}  // namespace n3dmm
