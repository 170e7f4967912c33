#pragma once
// The .n3dmm container: a versioned, checksummed binary file of named, typed sections.
//
// Layout, all integers little-endian:
//   header (40 bytes): magic "N3DMM\x1a\n\0" (8), u32 format version, u32 flags (0), u64 section count,
//                      u64 payload byte count, u64 FNV-1a 64 checksum of the payload
//   payload: per section: u32 name length, name (UTF-8, unique), u8 kind, u32 rank, u64 dims[rank],
//            u64 byte count, zero padding up to the next multiple of 8 from the file start, the bytes.
// Bytes and text sections have rank 1 with dims[0] equal to the byte count; arrays are row-major and
// their byte count is the product of the dims times the element size.
#include <torch/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace n3dmm {

constexpr uint32_t kArchiveFormatVersion = 1;
constexpr size_t kArchiveHeaderSize = 40;
constexpr uint32_t kArchiveMaxRank = 16;
constexpr size_t kArchiveMaxNameLength = 4096;

enum class SectionKind : uint8_t { Bytes = 0, Text = 1, Float32 = 2, Float64 = 3, Int32 = 4, Int64 = 5 };

// "bytes", "text", "float32 array", ... for messages.
const char* sectionKindName(SectionKind kind);

using Shape = std::vector<uint64_t>;
// In an expected shape: any extent is accepted in this position.
constexpr uint64_t kAnyExtent = ~uint64_t{0};

// "(5, 3)", "(*, 3)" for messages.
std::string shapeText(const Shape& shape);

// FNV-1a 64 of the bytes. Every step is a bijection of the running hash, so any single changed byte
// changes the result (the file size check catches truncation). Exposed for tests and fuzz harnesses.
uint64_t archiveChecksum(const char* data, size_t size);

// Strict UTF-8 (no overlong forms, surrogates or code points past U+10FFFF): what section names must be.
bool isValidUtf8(const std::string& text);

class ArchiveWriter {
 public:
  // Each add* throws std::invalid_argument for an empty, over-long, non-UTF-8 or repeated name, or data
  // whose size disagrees with the shape.
  void addText(const std::string& name, const std::string& text);
  void addBytes(const std::string& name, const std::string& bytes);
  void addFloats(const std::string& name, const Shape& shape, const std::vector<float>& data);
  void addDoubles(const std::string& name, const Shape& shape, const std::vector<double>& data);
  void addInt32s(const std::string& name, const Shape& shape, const std::vector<int32_t>& data);
  void addInt64s(const std::string& name, const Shape& shape, const std::vector<int64_t>& data);
  // float32, float64, int32 or int64 on any device; stored contiguous with its shape.
  void addTensor(const std::string& name, const torch::Tensor& tensor);

  size_t sectionCount() const { return sectionCount_; }

  // The complete file content.
  std::string toBytes() const;
  // Writes the file through writeFileAtomically: an existing file is replaced whole or left untouched.
  void save(const std::filesystem::path& path) const;

 private:
  void addSection(const std::string& name, SectionKind kind, const Shape& shape, const void* data,
                  size_t size);
  std::string header() const;

  std::string payload_;
  uint64_t sectionCount_ = 0;
  std::unordered_set<std::string> names_;
};

class ArchiveReader {
 public:
  // Reads the whole file once and parses it; throws std::runtime_error naming the file and what is wrong.
  static ArchiveReader open(const std::filesystem::path& path);
  // Parses file content already in memory; sourceName names it in messages. Checks magic, version,
  // flags, sizes and checksum, then every section with bounds checks before anything is allocated
  // from a size field. Never crashes, hangs or allocates more than the input's size on any input.
  static ArchiveReader fromBytes(std::string bytes, std::string sourceName);

  const std::string& sourceName() const { return sourceName_; }
  bool has(const std::string& name) const { return index_.count(name) != 0; }
  size_t sectionCount() const { return sections_.size(); }
  std::vector<std::string> sectionNames() const;  // in file order
  SectionKind kind(const std::string& name) const;
  Shape shape(const std::string& name) const;

  // Copies of a section's content. Throw std::runtime_error naming the file and the section when it is
  // missing, of another kind, or (when expectedShape is given) of another shape.
  std::string text(const std::string& name) const;
  std::string bytes(const std::string& name) const;
  std::vector<float> floats(const std::string& name, const std::optional<Shape>& expectedShape = {}) const;
  std::vector<double> doubles(const std::string& name, const std::optional<Shape>& expectedShape = {}) const;
  std::vector<int32_t> int32s(const std::string& name, const std::optional<Shape>& expectedShape = {}) const;
  std::vector<int64_t> int64s(const std::string& name, const std::optional<Shape>& expectedShape = {}) const;
  // Any numeric array as an owning CPU tensor of its dtype and shape.
  torch::Tensor tensor(const std::string& name, const std::optional<Shape>& expectedShape = {}) const;

 private:
  struct Section {
    std::string name;
    SectionKind kind = SectionKind::Bytes;
    Shape shape;
    size_t offset = 0;  // of the section's bytes in bytes_
    size_t size = 0;
  };

  ArchiveReader() = default;
  void parse();
  const Section& section(const std::string& name) const;
  const Section& checkedSection(const std::string& name, SectionKind expected,
                                const std::optional<Shape>& expectedShape) const;
  template <typename T>
  std::vector<T> array(const std::string& name, SectionKind kind,
                       const std::optional<Shape>& expectedShape) const;

  std::string bytes_;
  std::string sourceName_;
  std::vector<Section> sections_;
  std::unordered_map<std::string, size_t> index_;
};

}  // namespace n3dmm
