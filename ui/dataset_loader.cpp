#include "ui/dataset_loader.h"

#include <stdexcept>
#include <utility>

namespace n3dmm {
namespace {

// Thrown from the progress report of a cancelled load, to unwind the reading.
struct LoadCancelled {};

}  // namespace

DatasetLoader::DatasetLoader(LoadFunction load) : load_(std::move(load)) {}

DatasetLoader::~DatasetLoader() {
  if (!thread_.joinable()) return;
  cancel();
  thread_.join();
}

void DatasetLoader::start(const DatasetSource& source) {
  if (busy()) throw std::logic_error("a dataset is already being opened");
  source_ = source;
  cancelled_.store(false);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    finished_ = false;
    fraction_ = 0;
    reading_.clear();
    result_.reset();
    error_ = nullptr;
  }
  thread_ = std::thread([this] { run(); });
}

void DatasetLoader::run() {
  const DatasetProgress progress = [this](double fraction, const std::string& reading) {
    if (cancelled_.load()) throw LoadCancelled{};
    const std::lock_guard<std::mutex> lock(mutex_);
    fraction_ = fraction;
    reading_ = reading;
  };
  std::optional<Dataset> dataset;
  std::exception_ptr error;
  try {
    dataset = load_(source_, progress);
    if (cancelled_.load()) dataset.reset();
  } catch (const LoadCancelled&) {
    dataset.reset();
  } catch (...) {
    error = std::current_exception();
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    result_ = std::move(dataset);
    error_ = error;
    finished_ = true;
  }
  ended_.notify_all();
}

void DatasetLoader::waitUntilEnded() const {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!thread_.joinable()) return;
  ended_.wait(lock, [this] { return finished_; });
}

double DatasetLoader::fraction() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return fraction_;
}

std::string DatasetLoader::reading() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return reading_;
}

std::optional<Dataset> DatasetLoader::take() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!thread_.joinable() || !finished_) return std::nullopt;
  }
  thread_.join();
  const std::lock_guard<std::mutex> lock(mutex_);
  std::optional<Dataset> dataset = std::move(result_);
  result_.reset();
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  return dataset;
}

}  // namespace n3dmm
