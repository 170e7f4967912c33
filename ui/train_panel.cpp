// Train section: choose data, model and schedule, start / pause / resume / stop a run in the background,
// and watch it: progress with ETA, loss curves (optionally log scale), the network's test error beside
// PCA's, and the viewer following the run's snapshots. All state lives in TrainingSession.
#include <imgui.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "model/core/duration_text.h"
#include "model/training/convergence.h"
#include "model/training/gan_trainer.h"
#include "ui/explorer_ui.h"

namespace n3dmm {
namespace {

constexpr const char* kPresets[] = {"simple", "large", "dilated", "coma"};
constexpr float kFieldWidth = 110;

struct Series {
  const char* name;
  const std::vector<CurvePoint>* points;
  ImU32 colour;
};

// One or more series in one frame with a shared y range: ImGui's PlotLines draws one, so the others are
// drawn over it with a transparent frame. Log scale plots log10 of the values (non-positive ones dropped).
void drawCurves(const char* id, const std::vector<Series>& series, bool logScale, float height) {
  std::vector<std::vector<float>> values(series.size());
  float low = FLT_MAX, high = -FLT_MAX;
  for (size_t s = 0; s < series.size(); ++s) {
    for (const CurvePoint& point : *series[s].points) {
      if (logScale && point.y <= 0) continue;
      const float y = static_cast<float>(logScale ? std::log10(point.y) : point.y);
      values[s].push_back(y);
      low = std::min(low, y);
      high = std::max(high, y);
    }
  }
  if (low > high) {
    ImGui::TextDisabled("%s: no points yet", series.front().name);
    return;
  }
  if (high - low < 1e-6f) high = low + 1e-6f;
  const float width = ImGui::GetContentRegionAvail().x;
  const ImVec2 origin = ImGui::GetCursorPos();
  const ImVec2 frame = ImGui::GetCursorScreenPos();
  double firstX = DBL_MAX, lastX = -DBL_MAX;
  for (size_t s = 0; s < series.size(); ++s) {
    if (values[s].empty()) continue;
    firstX = std::min(firstX, series[s].points->front().x);
    lastX = std::max(lastX, series[s].points->back().x);
    ImGui::SetCursorPos(origin);
    ImGui::PushStyleColor(ImGuiCol_PlotLines, series[s].colour);
    if (s > 0) ImGui::PushStyleColor(ImGuiCol_FrameBg, IM_COL32(0, 0, 0, 0));
    ImGui::PushID(static_cast<int>(s));
    ImGui::PlotLines(id, values[s].data(), static_cast<int>(values[s].size()), 0, nullptr, low, high,
                     ImVec2(width, height));
    ImGui::PopID();
    ImGui::PopStyleColor(s > 0 ? 2 : 1);
  }
  // The y axis's ends inside the frame, and a marker where a series has one point (PlotLines draws none).
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImU32 tick = ImGui::GetColorU32(ImGuiCol_TextDisabled);
  const float inset = ImGui::GetStyle().FramePadding.y;
  const auto label = [&](float value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", logScale ? std::pow(10.0, static_cast<double>(value)) : value);
    return std::string(text);
  };
  draw->AddText(ImVec2(frame.x + 4, frame.y + inset), tick, label(high).c_str());
  const std::string lowText = label(low);
  draw->AddText(ImVec2(frame.x + 4, frame.y + height - inset - ImGui::GetTextLineHeight()), tick, lowText.c_str());
  for (size_t s = 0; s < series.size(); ++s) {
    if (values[s].size() != 1) continue;
    const float y = frame.y + inset + (1.0f - (values[s][0] - low) / (high - low)) * (height - 2 * inset);
    draw->AddCircleFilled(ImVec2(frame.x + 0.5f * width, std::clamp(y, frame.y + 4, frame.y + height - 4)), 4.0f,
                          series[s].colour);
  }
  std::string legend;
  for (size_t s = 0; s < series.size(); ++s) {
    const std::vector<CurvePoint>& points = *series[s].points;
    char entry[96];
    if (points.empty()) {
      std::snprintf(entry, sizeof entry, "%s%s -", s ? "   " : "", series[s].name);
    } else {
      std::snprintf(entry, sizeof entry, "%s%s %.4g", s ? "   " : "", series[s].name, points.back().y);
    }
    legend += entry;
  }
  ImGui::TextDisabled("%s%s   (epoch %.4g .. %.4g)", legend.c_str(), logScale ? "   (log scale)" : "", firstX, lastX);
}

// Default synthetic heads, or a dataset folder chosen in the file browser (asked for through browse).
void drawDataChoice(TrainingForm& form, ItemLocator& items, std::optional<BrowsePurpose>& browse) {
  if (ImGui::RadioButton("default dataset", form.generateDefaultDataset)) form.generateDefaultDataset = true;
  items.note("train/data/default");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip(
        "synthetic heads, 16 subjects x 12 expressions x 30 frames, interpolation protocol (every 10th frame "
        "tested), generated in memory");
  ImGui::SameLine();
  if (ImGui::RadioButton("dataset folder", !form.generateDefaultDataset)) form.generateDefaultDataset = false;
  items.note("train/data/folder");
  if (!form.generateDefaultDataset) {
    ImGui::TextWrapped("%s", form.datasetFolder.empty() ? "(none chosen)" : form.datasetFolder.c_str());
    if (ImGui::Button("Choose folder...")) browse = BrowsePurpose::TrainingData;
    items.note("train/data/choose");
  }
}

// The kind of model, its preset and its latent size.
void drawNetworkChoice(TrainingForm& form, ItemLocator& items) {
  int kind = form.kind == ModelKind::Gan ? 1 : 0;
  ImGui::SetNextItemWidth(140);
  if (ImGui::Combo("model", &kind, "autoencoder\0GAN (WGAN-GP)\0")) {
    const ModelKind chosen = kind == 1 ? ModelKind::Gan : ModelKind::Autoencoder;
    if (chosen != form.kind) form.learningRate = static_cast<float>(defaultLearningRate(chosen));
    form.kind = chosen;
  }
  items.note("train/kind");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  if (ImGui::BeginCombo("preset", form.preset.c_str())) {
    for (const char* preset : kPresets) {
      if (ImGui::Selectable(preset, form.preset == preset)) form.preset = preset;
    }
    ImGui::EndCombo();
  }
  ImGui::SetNextItemWidth(kFieldWidth);
  ImGui::InputInt("latent size", &form.latentSize);
  form.latentSize = std::clamp(form.latentSize, 1, 1024);
}

// How long and how the run trains, and where it saves.
void drawSchedule(TrainingForm& form, ItemLocator& items) {
  ImGui::Checkbox("until convergence", &form.untilConvergence);
  items.note("train/until-convergence");
  if (ImGui::IsItemHovered()) {
    const ConvergenceRule rule = form.kind == ModelKind::Gan ? ganConvergenceRule() : ConvergenceRule();
    ImGui::SetTooltip("train until the validation %s has not improved for %lld steps%s; at least %lld steps, at "
                      "most %lld",
                      form.kind == ModelKind::Gan ? "1-NN accuracy" : "error",
                      static_cast<long long>(rule.patienceSteps),
                      rule.maxReductions > 0 ? " after halving the learning rate on each plateau" : "",
                      static_cast<long long>(rule.minSteps), static_cast<long long>(rule.maxSteps));
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(form.untilConvergence);
  ImGui::SetNextItemWidth(kFieldWidth);
  ImGui::InputInt("epochs", &form.epochs);
  form.epochs = std::clamp(form.epochs, 1, 100000);
  items.note("train/epochs");
  ImGui::EndDisabled();
  ImGui::SetNextItemWidth(kFieldWidth);
  ImGui::InputInt("batch", &form.batchSize);
  form.batchSize = std::clamp(form.batchSize, 1, 4096);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(kFieldWidth);
  ImGui::InputFloat("learning rate", &form.learningRate, 0, 0, "%.1e");
  ImGui::SetNextItemWidth(kFieldWidth);
  ImGui::InputInt("seed", &form.seed);
  form.seed = std::max(0, form.seed);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(kFieldWidth);
  ImGui::InputInt("save every", &form.saveEveryEpochs);
  form.saveEveryEpochs = std::max(0, form.saveEveryEpochs);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("epochs between checkpoints (0: only at the end and on stop)");
  ImGui::SetNextItemWidth(kFieldWidth);
  ImGui::InputInt("threads", &form.threads);
  form.threads = std::clamp(form.threads, 0, 256);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("the run's threads (0: all cores); it runs at a lower priority");
  if (form.kind == ModelKind::Gan) {
    ImGui::Checkbox("beside the open model's autoencoder", &form.besideOpenModel);
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("the file holds both, and the viewer samples the generator through the autoencoder");
    }
  }
  char output[1024];
  std::snprintf(output, sizeof output, "%s", form.output.c_str());
  ImGui::SetNextItemWidth(-FLT_MIN);
  const std::string hint = "model file (empty: " + TrainingSession::defaultRunFolder().string() + "/...)";
  if (ImGui::InputTextWithHint("##output", hint.c_str(), output, sizeof output)) form.output = output;
  items.note("train/output");
}

void drawForm(TrainingForm& form, bool active, ItemLocator& items, std::optional<BrowsePurpose>& browse) {
  ImGui::BeginDisabled(active);
  drawDataChoice(form, items, browse);
  drawNetworkChoice(form, items);
  drawSchedule(form, items);
  ImGui::EndDisabled();
}

void drawControls(TrainingSession& session, const Explorer& explorer, ItemLocator& items, std::string& error) {
  const TrainerState state = session.state();
  if (!session.active()) {
    if (ImGui::Button("Start training")) {
      try {
        session.start(explorer);
      } catch (const std::exception& failure) {
        error = std::string("Could not start training:\n") + failure.what();
      }
    }
    items.note("train/start");
    return;
  }
  const bool stopping = state == TrainerState::Saving;
  ImGui::BeginDisabled(stopping || state == TrainerState::Preparing);
  if (state == TrainerState::Paused) {
    if (ImGui::Button("Resume")) session.resume();
    items.note("train/resume");
  } else {
    if (ImGui::Button("Pause")) session.pause();
    items.note("train/pause");
  }
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(stopping);
  if (ImGui::Button("Stop and save")) session.stop();
  items.note("train/stop");
  ImGui::EndDisabled();
}

// Returns true when the user asks to open the model the run saved.
bool drawStatus(TrainingSession& session, Explorer& explorer, ItemLocator& items) {
  const TrainerState state = session.state();
  const std::optional<TrainingEvent>& latest = session.latestEvent();
  char overlay[160];
  if (latest) {
    const TrainingProgress& progress = latest->progress;
    std::snprintf(overlay, sizeof overlay, "%s: epoch %d / %s%d, step %lld / %lld", trainerStateName(state),
                  std::min(progress.epoch + 1, progress.epochs), progress.epochsEstimated ? ">= " : "",
                  progress.epochs, static_cast<long long>(progress.stepInEpoch),
                  static_cast<long long>(progress.stepsPerEpoch));
  } else {
    std::snprintf(overlay, sizeof overlay, "%s%s", trainerStateName(state),
                  state == TrainerState::Preparing ? ": data, hierarchy, spirals, PCA..." : "");
  }
  ImGui::ProgressBar(static_cast<float>(session.progressFraction()), ImVec2(-FLT_MIN, 0), overlay);
  items.note("train/progress");
  if (latest && !isFinal(state)) {
    ImGui::TextDisabled("%.0f meshes/s, ETA %s, %d thread%s", latest->progress.meshesPerSecond,
                        durationText(latest->progress.etaSeconds).c_str(), session.trainerThreads(),
                        session.trainerThreads() == 1 ? "" : "s");
  }
  if (!session.message().empty()) {
    if (state == TrainerState::Failed) {
      ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(190, 40, 40, 255));
      ImGui::TextWrapped("%s", session.message().c_str());
      ImGui::PopStyleColor();
    } else {
      ImGui::TextWrapped("%s", session.message().c_str());
    }
  }
  bool openFinished = false;
  if (!session.finishedModel().empty()) {
    openFinished = ImGui::Button("Open the saved model");
    items.note("train/open-finished");
  }

  const std::shared_ptr<const TrainingSnapshot>& snapshot = session.latestSnapshot();
  bool follow = session.following();
  if (ImGui::Checkbox("viewer follows the run", &follow)) session.setFollowing(follow, explorer);
  items.note("train/follow");
  if (snapshot && !snapshot->model) {
    ImGui::TextDisabled("(a GAN alone has no encoder to show; store it beside an autoencoder)");
  }
  if (snapshot && snapshot->networkTestError >= 0) {
    const std::string units = explorer.units();
    ImGui::Text("test error: network %.3f %s, PCA %.3f %s", snapshot->networkTestError, units.c_str(),
                snapshot->pcaTestError, units.c_str());
    ImGui::TextDisabled("(epoch %lld, %zu test meshes)", static_cast<long long>(snapshot->epoch),
                        snapshot->testMeshesMeasured);
  }
  return openFinished;
}

void drawPlots(const TrainingSession& session, bool& logScale) {
  const TrainingCurves& curves = session.curves();
  ImGui::Checkbox("log scale", &logScale);
  const ImU32 blue = IM_COL32(60, 120, 220, 255), orange = IM_COL32(230, 130, 30, 255),
              green = IM_COL32(40, 160, 80, 255);
  const float height = 70;
  if (session.runningRequest().kind == ModelKind::Gan) {
    drawCurves("##estimate", {{"Wasserstein estimate", &curves.trainLoss, blue}}, false, height);
    drawCurves("##gan-losses",
               {{"critic loss", &curves.criticLoss, orange}, {"generator loss", &curves.generatorLoss, green}}, false,
               height);
    drawCurves("##nna", {{"validation 1-NN accuracy (0.5 best)", &curves.validation, blue}}, false, height);
    const std::optional<TrainingEvent>& latest = session.latestEvent();
    if (latest && latest->sampleMetrics.coverage > 0) {
      const SampleMetrics& metrics = latest->sampleMetrics;
      ImGui::TextDisabled("last validation: MMD %.3f, COV %.3f, 1-NN %.3f", metrics.minimumMatchingDistance,
                          metrics.coverage, metrics.nearestNeighbourAccuracy);
    }
    return;
  }
  drawCurves("##train", {{"train L1 loss", &curves.trainLoss, blue}}, logScale, height);
  drawCurves("##validation", {{"validation error", &curves.validation, blue}}, logScale, height);
  drawCurves("##test", {{"network test error", &curves.networkTestError, blue}, {"PCA", &curves.pcaTestError, orange}},
             logScale, height);
}

}  // namespace

void ExplorerUi::drawTrainSection() {
  std::optional<BrowsePurpose> browse;
  drawForm(training_.form(), training_.active(), items_, browse);
  if (browse) openBrowser(*browse);
  drawControls(training_, explorer_, items_, error_);
  if (!training_.started()) return;
  if (drawStatus(training_, explorer_, items_)) openModel(training_.finishedModel());
  drawPlots(training_, lossLogScale_);
}

}  // namespace n3dmm
