// Dataset section: the model file's own test meshes, and the train/test meshes of an opened dataset of the
// same topology; pick one to show its ground truth and reconstructions and load its code, or hand it to
// the interpolation and analogy.
#include <imgui.h>

#include <string>

#include "ui/item_locator.h"
#include "ui/latent_operations.h"
#include "ui/sample_library.h"

namespace n3dmm {
namespace {

// Buttons that make the selected mesh an end of the interpolation or a term of the analogy.
void drawHandOver(const SampleRef& selected, LatentOperations& operations, ItemLocator& items) {
  if (ImGui::Button("Interpolate from")) operations.interpolation().from = selected;
  items.note("dataset/interpolation-from");
  ImGui::SameLine();
  if (ImGui::Button("Interpolate to")) operations.interpolation().to = selected;
  items.note("dataset/interpolation-to");
  ImGui::SameLine();
  ImGui::TextDisabled("analogy:");
  AnalogyState& analogy = operations.analogy();
  for (int slot = 0; slot < 3; ++slot) {
    ImGui::SameLine();
    const char* names[] = {"A", "B", "C"};
    std::optional<SampleRef>* target[] = {&analogy.a, &analogy.b, &analogy.c};
    if (ImGui::Button(names[slot])) *target[slot] = selected;
    items.note(std::string("dataset/analogy-") + names[slot]);
  }
}

}  // namespace

void SampleLibrary::buildUI(ItemLocator& items, LatentOperations& operations, std::optional<BrowsePurpose>& browse,
                            std::string& error) {
  if (ImGui::Button("Open dataset...")) browse = BrowsePurpose::OpenDataset;
  items.note("dataset/open");
  ImGui::SameLine();
  ImGui::TextWrapped("%s", hasDataset() ? datasetName_.c_str() : "no dataset open");

  SampleSplit& split = shownSplit_;
  if (count(split) == 0) split = SampleSplit::Bundled;
  for (SampleSplit option : {SampleSplit::Bundled, SampleSplit::Train, SampleSplit::Test, SampleSplit::Generated}) {
    if (option != SampleSplit::Bundled && count(option) == 0) continue;
    if (option != SampleSplit::Bundled) ImGui::SameLine();
    const std::string text = std::string(option == SampleSplit::Bundled ? "model file" : splitName(option)) + " (" +
                             std::to_string(count(option)) + ")";
    if (ImGui::RadioButton(text.c_str(), split == option)) split = option;
    items.note(std::string("dataset/split/") + splitName(option));
  }

  ImGui::BeginChild("samples", ImVec2(0, 160), true);
  ImGuiListClipper clipper;
  clipper.Begin(static_cast<int>(count(split)));
  while (clipper.Step()) {
    for (int row = clipper.DisplayStart; row < clipper.DisplayEnd; ++row) {
      const SampleRef sample{split, static_cast<size_t>(row)};
      const std::string text = std::to_string(row) + "  " + label(sample);
      if (ImGui::Selectable(text.c_str(), selected_ && *selected_ == sample)) {
        try {
          select(sample);
        } catch (const std::exception& failure) {
          error = std::string("Could not show that mesh:\n") + failure.what();
        }
      }
      items.note("dataset/sample/" + std::to_string(row));
    }
  }
  ImGui::EndChild();

  if (!selected_) {
    ImGui::TextDisabled("Pick a mesh to compare it with its reconstructions.");
    return;
  }
  ImGui::Text("selected: %s", label(*selected_).c_str());
  drawHandOver(*selected_, operations, items);
  const auto values = attributes(*selected_);
  if (!values.empty() && ImGui::TreeNode("attributes")) {
    for (const auto& [name, value] : values) ImGui::Text("%-22s %8.3f", name.c_str(), value);
    ImGui::TreePop();
  }
}

}  // namespace n3dmm
