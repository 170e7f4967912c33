// Model section: what is loaded, and the ways to load another (file browser, recent files; drag and drop
// arrives through the app).
#include <imgui.h>

#include "ui/explorer_ui.h"

namespace n3dmm {

void ExplorerUi::drawModelSection() {
  if (ImGui::Button("Open model...")) openBrowser(BrowsePurpose::OpenModel);
  items_.note("model/open");
  ImGui::SameLine();
  if (ImGui::BeginCombo("##recent", "Recent", ImGuiComboFlags_NoPreview)) {
    if (settings_.recentModels.empty()) ImGui::TextDisabled("no recent files");
    for (size_t i = 0; i < settings_.recentModels.size(); ++i) {
      const std::string path = settings_.recentModels[i];
      if (ImGui::Selectable(path.c_str())) openModel(path);
    }
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  ImGui::TextDisabled("(or drop a file on the window)");
  if (!explorer_.hasModel()) {
    ImGui::TextWrapped("No model loaded.");
    return;
  }
  // A fixed label column: stretched columns would resize as wrapped values settle, frame after frame.
  if (ImGui::BeginTable("summary", 2, ImGuiTableFlags_RowBg)) {
    ImGui::TableSetupColumn("label", ImGuiTableColumnFlags_WidthFixed, ImGui::CalcTextSize("test error").x);
    ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch);
    for (const auto& [label, value] : explorer_.modelSummary()) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextDisabled("%s", label.c_str());
      ImGui::TableNextColumn();
      ImGui::TextWrapped("%s", value.c_str());
      if (ImGui::IsItemHovered() && value.size() > 40) ImGui::SetTooltip("%s", value.c_str());
    }
    ImGui::EndTable();
  }
}

}  // namespace n3dmm
