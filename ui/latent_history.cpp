#include "ui/latent_history.h"

namespace n3dmm {

void LatentHistory::reset(const std::vector<float>& code) {
  states_.assign(1, code);
  position_ = 0;
}

void LatentHistory::record(const std::vector<float>& code) {
  if (code == states_[position_]) return;
  states_.resize(position_ + 1);
  states_.push_back(code);
  if (states_.size() > capacity_) states_.erase(states_.begin());
  position_ = states_.size() - 1;
}

const std::vector<float>& LatentHistory::undo() {
  if (canUndo()) --position_;
  return states_[position_];
}

const std::vector<float>& LatentHistory::redo() {
  if (canRedo()) ++position_;
  return states_[position_];
}

}  // namespace n3dmm
