#pragma once
// Undo and redo of latent edits: one entry per finished edit (a slider released, a reset, a sample
// loaded), not one per frame of a drag.
#include <cstddef>
#include <vector>

namespace n3dmm {

class LatentHistory {
 public:
  explicit LatentHistory(size_t capacity = 256) : capacity_(capacity) {}

  // Starts a new history whose only state is code.
  void reset(const std::vector<float>& code);
  // Records code as the newest state unless it equals the current one; drops the redo branch.
  void record(const std::vector<float>& code);

  bool canUndo() const { return position_ > 0; }
  bool canRedo() const { return position_ + 1 < states_.size(); }
  // The state before (after) the current one; the current state when there is none.
  const std::vector<float>& undo();
  const std::vector<float>& redo();
  const std::vector<float>& current() const { return states_.at(position_); }
  size_t size() const { return states_.size(); }

 private:
  size_t capacity_;
  std::vector<std::vector<float>> states_{{}};
  size_t position_ = 0;
};

}  // namespace n3dmm
