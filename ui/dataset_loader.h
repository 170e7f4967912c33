#pragma once
// Reads a dataset on a thread of its own, so that the window keeps drawing (and shows how far it has got)
// while hundreds of MB of meshes come off the disk. The explorer adopts the result on the UI thread.
#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "model/data/dataset.h"

namespace n3dmm {

class DatasetLoader {
 public:
  using LoadFunction = std::function<Dataset(const DatasetSource&, const DatasetProgress&)>;

  // load: what reads the dataset (loadDataset; tests pass one they can hold at a chosen point).
  explicit DatasetLoader(LoadFunction load = loadDataset);
  ~DatasetLoader();  // cancels a running load and waits for its thread
  DatasetLoader(const DatasetLoader&) = delete;
  DatasetLoader& operator=(const DatasetLoader&) = delete;

  // What the next start() reads with (tests hold a load at a point of their choosing this way).
  void setLoadFunction(LoadFunction load) { load_ = std::move(load); }
  // Starts reading source in the background; throws std::logic_error while another load runs.
  void start(const DatasetSource& source);
  bool busy() const { return thread_.joinable(); }  // started and not yet taken
  // The source being read, and how far it has got (0 to 1, what it is reading).
  const DatasetSource& source() const { return source_; }
  double fraction() const;
  std::string reading() const;
  // Asks the load to stop at its next progress report; take() then returns nothing.
  void cancel() { cancelled_.store(true); }

  // Blocks until the running load has ended (at once when none runs): for scripted runs and tests.
  void waitUntilEnded() const;

  // Once the load has ended: its dataset, or its error rethrown (a cancelled load returns nothing); while it
  // runs, or when none was started, nothing. Clears the loader for the next start().
  std::optional<Dataset> take();

 private:
  void run();

  LoadFunction load_;
  DatasetSource source_;
  std::thread thread_;
  std::atomic<bool> cancelled_{false};
  mutable std::mutex mutex_;
  mutable std::condition_variable ended_;
  bool finished_ = false;
  double fraction_ = 0;
  std::string reading_;
  std::optional<Dataset> result_;
  std::exception_ptr error_;
};

}  // namespace n3dmm
