#pragma once
// Crash-safe file writing: content goes to a temporary file beside the target, is flushed to disk,
// then renamed over the target, so readers see either the complete old or the complete new file.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace n3dmm {

// Calls write(stream) on a temporary file next to path and renames it into place. Throws
// std::runtime_error naming the path if the directory is not writable, the disk is full or write()
// throws; the temporary file is removed and any existing file at path is left untouched. Temporary files
// of this path left by writers that were killed are removed first.
void writeFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

// The moments of an atomic write, for tests that kill a writer at a chosen one (tests/crash): the
// temporary file exists (empty), holds the whole content (synced, not yet renamed), has replaced the target.
enum class AtomicWriteStage { TemporaryCreated, TemporaryComplete, Replaced };
// Called at each stage of every writeFileAtomically in this process, on the writing thread (nullptr, the
// default: nothing). Set it before any write starts.
using AtomicWriteObserver = void (*)(const std::filesystem::path& path, AtomicWriteStage stage);
void setAtomicWriteObserver(AtomicWriteObserver observer);

// Reads a whole file into a string; throws std::runtime_error naming the path when it can't.
std::string readFileBytes(const std::filesystem::path& path);

}  // namespace n3dmm
