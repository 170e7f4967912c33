// The .n3dmm loader on arbitrary bytes: the archive parser and the checkpoint decoder with its
// cross-checks. Inputs long enough for a header are also tried with the header's payload size and
// checksum made consistent, so that mutations reach the sections and the decoder instead of stopping at
// the checksum. Any exception is an accepted refusal; a crash, leak, hang or sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>

#include "model/format/archive.h"
#include "model/format/checkpoint.h"

namespace {

// The header: magic 8, version 4, flags 4, sections 8, payload size 8 (at 24), checksum 8 (at 32).
constexpr size_t kHeaderSize = n3dmm::kArchiveHeaderSize;

void decode(std::string bytes) {
  try {
    const n3dmm::Checkpoint checkpoint = n3dmm::decodeCheckpoint(n3dmm::ArchiveReader::fromBytes(std::move(bytes), "fuzz"));
    (void)checkpoint;
  } catch (const std::exception&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  decode(bytes);
  if (size >= kHeaderSize) {
    const uint64_t payload = size - kHeaderSize;
    const uint64_t checksum = n3dmm::archiveChecksum(bytes.data() + kHeaderSize, payload);
    std::memcpy(bytes.data() + 24, &payload, sizeof payload);
    std::memcpy(bytes.data() + 32, &checksum, sizeof checksum);
    decode(std::move(bytes));
  }
  return 0;
}
