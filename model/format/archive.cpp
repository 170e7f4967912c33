#include "model/format/archive.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <new>
#include <ostream>
#include <stdexcept>
#include <unordered_set>

#include "model/core/atomic_file.h"

// Integers and array elements are copied straight between memory and the file, which is only right on a
// little-endian host; every platform we build for is one.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "archive.cpp assumes a little-endian host");

namespace n3dmm {
namespace {

constexpr char kMagic[8] = {'N', '3', 'D', 'M', 'M', '\x1a', '\n', '\0'};
// The smallest possible section: name length, a one-byte name, kind, rank 0 and the byte count.
constexpr size_t kMinSectionSize = 4 + 1 + 1 + 4 + 8;
// Element counts beyond this are refused so that neither a product of extents nor a byte count (at most 8
// bytes an element) can overflow 64 bits anywhere.
constexpr uint64_t kMaxElementCount = uint64_t{1} << 60;

size_t elementSize(SectionKind kind) {
  switch (kind) {
    case SectionKind::Bytes:
    case SectionKind::Text:
      return 1;
    case SectionKind::Float32:
    case SectionKind::Int32:
      return 4;
    case SectionKind::Float64:
    case SectionKind::Int64:
      return 8;
  }
  return 0;
}

bool isArray(SectionKind kind) {
  return kind != SectionKind::Bytes && kind != SectionKind::Text;
}

torch::ScalarType scalarTypeOf(SectionKind kind) {
  switch (kind) {
    case SectionKind::Float32:
      return torch::kFloat;
    case SectionKind::Float64:
      return torch::kDouble;
    case SectionKind::Int32:
      return torch::kInt;
    default:
      return torch::kLong;
  }
}

// Rejects overlong forms, surrogates and code points past U+10FFFF, as the UTF-8 standard does.
bool isValidUtf8Bytes(const char* text, size_t size) {
  static const uint32_t minimumForLength[] = {0, 0, 0x80, 0x800, 0x10000};
  size_t i = 0;
  while (i < size) {
    const auto lead = static_cast<unsigned char>(text[i]);
    if (lead < 0x80) {
      ++i;
      continue;
    }
    size_t length = 0;
    uint32_t codePoint = 0;
    if ((lead & 0xE0) == 0xC0) {
      length = 2;
      codePoint = lead & 0x1Fu;
    } else if ((lead & 0xF0) == 0xE0) {
      length = 3;
      codePoint = lead & 0x0Fu;
    } else if ((lead & 0xF8) == 0xF0) {
      length = 4;
      codePoint = lead & 0x07u;
    } else {
      return false;
    }
    if (length > size - i) return false;
    for (size_t k = 1; k < length; ++k) {
      const auto continuation = static_cast<unsigned char>(text[i + k]);
      if ((continuation & 0xC0) != 0x80) return false;
      codePoint = (codePoint << 6) | (continuation & 0x3Fu);
    }
    if (codePoint < minimumForLength[length] || codePoint > 0x10FFFF ||
        (codePoint >= 0xD800 && codePoint <= 0xDFFF)) {
      return false;
    }
    i += length;
  }
  return true;
}

// The element count of a shape, or nullopt when it would exceed kMaxElementCount. Zero extents are skipped
// in the overflow test so that a [0, huge] shape is refused as well.
std::optional<uint64_t> elementCount(const Shape& shape) {
  uint64_t nonZeroProduct = 1;
  bool hasZero = false;
  for (uint64_t extent : shape) {
    if (extent == 0) {
      hasZero = true;
      continue;
    }
    if (extent > kMaxElementCount / nonZeroProduct) return std::nullopt;
    nonZeroProduct *= extent;
  }
  return hasZero ? 0 : nonZeroProduct;
}

template <typename T>
void append(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
T load(const char* at) {
  T value;
  std::memcpy(&value, at, sizeof(T));
  return value;
}

// One read into a buffer sized from fstat: about four times faster than readFileBytes' stream copies, which
// matters for a file the explorer opens at startup.
std::string readRegularFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path.string() + ": cannot open for reading: " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat info {};
  if (::fstat(fd, &info) != 0)
    throw std::runtime_error(path.string() + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(info.st_mode)) throw std::runtime_error(path.string() + ": not a regular file");
  std::string bytes;
  try {
    bytes.resize(static_cast<size_t>(info.st_size));
  } catch (const std::bad_alloc&) {
    throw std::runtime_error(path.string() + ": a file of " + std::to_string(info.st_size) +
                             " bytes is too large to load");
  }
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t got = ::read(fd, &bytes[done], bytes.size() - done);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw std::runtime_error(path.string() + ": read error: " + std::strerror(errno));
    if (got == 0) break;  // the file shrank meanwhile: what is there gets parsed (and refused as truncated)
    done += static_cast<size_t>(got);
  }
  bytes.resize(done);
  return bytes;
}

size_t paddingAfter(size_t fileOffset) {
  return (8 - fileOffset % 8) % 8;
}

// Reads the payload front to back; every read is checked against what is left.
class PayloadCursor {
 public:
  PayloadCursor(const std::string& source, const char* payload, size_t size)
      : source_(source), payload_(payload), size_(size) {}

  size_t remaining() const { return size_ - position_; }
  size_t fileOffset() const { return kArchiveHeaderSize + position_; }

  void need(uint64_t count, const std::string& where, const char* what) const {
    if (count > remaining()) {
      throw std::runtime_error(source_ + ": " + where + ": " + what + " needs " + std::to_string(count) +
                               " bytes but only " + std::to_string(remaining()) + " remain in the payload");
    }
  }

  template <typename T>
  T read(const std::string& where, const char* what) {
    need(sizeof(T), where, what);
    const T value = load<T>(payload_ + position_);
    position_ += sizeof(T);
    return value;
  }

  const char* take(uint64_t count, const std::string& where, const char* what) {
    need(count, where, what);
    const char* at = payload_ + position_;
    position_ += static_cast<size_t>(count);
    return at;
  }

 private:
  const std::string& source_;
  const char* payload_;
  size_t size_;
  size_t position_ = 0;
};

std::runtime_error parseError(const std::string& source, const std::string& message) {
  return std::runtime_error(source + ": " + message);
}

struct CheckedPayload {
  const char* data;
  size_t size;
  uint64_t sectionCount;
};

// Checks the header against the file (magic, version, flags, payload size and checksum) and the declared
// section count against what the payload can hold, so that nothing is reserved from an unchecked field.
CheckedPayload checkedPayload(const std::string& bytes, const std::string& source) {
  const size_t fileSize = bytes.size();
  if (fileSize == 0) throw parseError(source, "empty file, not an n3dmm checkpoint");
  // A short file that starts like the magic is a cut-off checkpoint, anything else a foreign file.
  if (std::memcmp(bytes.data(), kMagic, std::min(fileSize, sizeof(kMagic))) != 0) {
    throw parseError(source, "not an n3dmm checkpoint (bad magic)");
  }
  if (fileSize < kArchiveHeaderSize) {
    throw parseError(source, "truncated: the header needs " + std::to_string(kArchiveHeaderSize) +
                                 " bytes, the file has " + std::to_string(fileSize) + " (" +
                                 std::to_string(kArchiveHeaderSize - fileSize) + " bytes missing)");
  }
  const char* head = bytes.data();
  const auto version = load<uint32_t>(head + 8);
  const auto flags = load<uint32_t>(head + 12);
  const auto sectionCount = load<uint64_t>(head + 16);
  const auto payloadSize = load<uint64_t>(head + 24);
  const auto checksum = load<uint64_t>(head + 32);
  if (version == 0) throw parseError(source, "invalid format version 0");
  if (version > kArchiveFormatVersion) {
    throw parseError(source, "written by a newer n3dmm (format version " + std::to_string(version) +
                                 ", this build reads up to " + std::to_string(kArchiveFormatVersion) + ")");
  }
  if (flags != 0)
    throw parseError(source, "unsupported flags " + std::to_string(flags) + " (this build knows none)");
  const size_t available = fileSize - kArchiveHeaderSize;
  if (payloadSize > available) {
    throw parseError(source, "truncated: the header declares a payload of " + std::to_string(payloadSize) +
                                 " bytes, the file has " + std::to_string(available) + " after the header (" +
                                 std::to_string(payloadSize - available) + " bytes missing)");
  }
  if (payloadSize < available) {
    throw parseError(source, std::to_string(available - payloadSize) +
                                 " unexpected bytes after the declared payload of " +
                                 std::to_string(payloadSize) + " bytes");
  }
  const char* payload = head + kArchiveHeaderSize;
  if (archiveChecksum(payload, available) != checksum) {
    throw parseError(source, "checksum mismatch: the file is corrupt");
  }
  if (sectionCount > available / kMinSectionSize) {
    throw parseError(source, "the header declares " + std::to_string(sectionCount) +
                                 " sections, but a payload of " + std::to_string(available) +
                                 " bytes holds at most " + std::to_string(available / kMinSectionSize));
  }
  return {payload, available, sectionCount};
}

std::string readSectionName(PayloadCursor& cursor, const std::string& where, const std::string& source) {
  const auto nameLength = cursor.read<uint32_t>(where, "the name length");
  if (nameLength == 0 || nameLength > kArchiveMaxNameLength) {
    throw parseError(source, where + ": name length " + std::to_string(nameLength) + " is outside [1, " +
                                 std::to_string(kArchiveMaxNameLength) + "]");
  }
  const char* nameBytes = cursor.take(nameLength, where, "the name");
  if (!isValidUtf8Bytes(nameBytes, nameLength))
    throw parseError(source, where + ": the name is not valid UTF-8");
  return std::string(nameBytes, nameLength);
}

SectionKind readSectionKind(PayloadCursor& cursor, const std::string& where, const std::string& source) {
  const auto kindCode = cursor.read<uint8_t>(where, "the kind");
  if (kindCode > static_cast<uint8_t>(SectionKind::Int64)) {
    throw parseError(source, where + ": unknown kind " + std::to_string(kindCode) + " (expected 0 to 5)");
  }
  return static_cast<SectionKind>(kindCode);
}

// The rank and the extents; all extents are checked to be present before the first is read.
Shape readSectionShape(PayloadCursor& cursor, const std::string& where, const std::string& source) {
  const auto rank = cursor.read<uint32_t>(where, "the rank");
  if (rank > kArchiveMaxRank) {
    throw parseError(
        source, where + ": rank " + std::to_string(rank) + " exceeds " + std::to_string(kArchiveMaxRank));
  }
  cursor.need(uint64_t{rank} * 8, where, "the extents");
  Shape shape;
  for (uint32_t d = 0; d < rank; ++d) shape.push_back(cursor.read<uint64_t>(where, "an extent"));
  return shape;
}

// The padding that aligns a section's content to 8 bytes from the file start must be zeros.
void skipAlignmentPadding(PayloadCursor& cursor, const std::string& where, const std::string& source) {
  const size_t padding = paddingAfter(cursor.fileOffset());
  const char* paddingBytes = cursor.take(padding, where, "the alignment padding");
  for (size_t p = 0; p < padding; ++p) {
    if (paddingBytes[p] != '\0') throw parseError(source, where + ": non-zero alignment padding");
  }
}

// Bytes and text need the rank-1 shape of their byte count, arrays exactly the bytes their shape implies.
void checkContentSize(SectionKind kind, const Shape& shape, uint64_t byteCount, const std::string& where,
                      const std::string& source) {
  if (!isArray(kind)) {
    if (shape.size() != 1 || shape[0] != byteCount) {
      throw parseError(source, where + ": " + sectionKindName(kind) + " needs shape (" +
                                   std::to_string(byteCount) + ") for its " + std::to_string(byteCount) +
                                   " bytes, found " + shapeText(shape));
    }
    return;
  }
  const std::optional<uint64_t> count = elementCount(shape);
  if (!count) throw parseError(source, where + ": shape " + shapeText(shape) + " is too large");
  if (*count * elementSize(kind) != byteCount) {
    throw parseError(source, where + ": shape " + shapeText(shape) + " of " + sectionKindName(kind) +
                                 " needs " + std::to_string(*count * elementSize(kind)) + " bytes, found " +
                                 std::to_string(byteCount));
  }
}

}  // namespace

const char* sectionKindName(SectionKind kind) {
  switch (kind) {
    case SectionKind::Bytes:
      return "bytes";
    case SectionKind::Text:
      return "text";
    case SectionKind::Float32:
      return "float32 array";
    case SectionKind::Float64:
      return "float64 array";
    case SectionKind::Int32:
      return "int32 array";
    case SectionKind::Int64:
      return "int64 array";
  }
  return "unknown kind";
}

std::string shapeText(const Shape& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += shape[i] == kAnyExtent ? std::string("*") : std::to_string(shape[i]);
  }
  return text + ")";
}

bool isValidUtf8(const std::string& text) {
  return isValidUtf8Bytes(text.data(), text.size());
}

uint64_t archiveChecksum(const char* data, size_t size) {
  uint64_t hash = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 0x100000001b3ull;
  }
  return hash;
}

// -----------------------------------------------------------------------------------------------------------
// ArchiveWriter

void ArchiveWriter::addSection(const std::string& name, SectionKind kind, const Shape& shape,
                               const void* data, size_t size) {
  if (name.empty() || name.size() > kArchiveMaxNameLength) {
    throw std::invalid_argument("archive: section name must have 1 to " +
                                std::to_string(kArchiveMaxNameLength) + " bytes, got " +
                                std::to_string(name.size()));
  }
  if (!isValidUtf8(name)) {
    throw std::invalid_argument("archive: section name '" + name + "' is not valid UTF-8");
  }
  if (shape.size() > kArchiveMaxRank) {
    throw std::invalid_argument("archive: section '" + name + "': rank " + std::to_string(shape.size()) +
                                " exceeds " + std::to_string(kArchiveMaxRank));
  }
  const std::optional<uint64_t> count = elementCount(shape);
  if (!count || *count * elementSize(kind) != size) {
    throw std::invalid_argument("archive: section '" + name + "': shape " + shapeText(shape) +
                                " does not match " + std::to_string(size / elementSize(kind)) + " elements");
  }
  if (!names_.insert(name).second) throw std::invalid_argument("archive: duplicate section '" + name + "'");

  append(payload_, static_cast<uint32_t>(name.size()));
  payload_ += name;
  append(payload_, static_cast<uint8_t>(kind));
  append(payload_, static_cast<uint32_t>(shape.size()));
  for (uint64_t extent : shape) append(payload_, extent);
  append(payload_, static_cast<uint64_t>(size));
  payload_.append(paddingAfter(kArchiveHeaderSize + payload_.size()), '\0');
  if (size > 0) payload_.append(static_cast<const char*>(data), size);
  ++sectionCount_;
}

void ArchiveWriter::addText(const std::string& name, const std::string& text) {
  addSection(name, SectionKind::Text, {text.size()}, text.data(), text.size());
}

void ArchiveWriter::addBytes(const std::string& name, const std::string& bytes) {
  addSection(name, SectionKind::Bytes, {bytes.size()}, bytes.data(), bytes.size());
}

void ArchiveWriter::addFloats(const std::string& name, const Shape& shape, const std::vector<float>& data) {
  addSection(name, SectionKind::Float32, shape, data.data(), data.size() * sizeof(float));
}

void ArchiveWriter::addDoubles(const std::string& name, const Shape& shape, const std::vector<double>& data) {
  addSection(name, SectionKind::Float64, shape, data.data(), data.size() * sizeof(double));
}

void ArchiveWriter::addInt32s(const std::string& name, const Shape& shape, const std::vector<int32_t>& data) {
  addSection(name, SectionKind::Int32, shape, data.data(), data.size() * sizeof(int32_t));
}

void ArchiveWriter::addInt64s(const std::string& name, const Shape& shape, const std::vector<int64_t>& data) {
  addSection(name, SectionKind::Int64, shape, data.data(), data.size() * sizeof(int64_t));
}

void ArchiveWriter::addTensor(const std::string& name, const torch::Tensor& tensor) {
  if (!tensor.defined()) throw std::invalid_argument("archive: section '" + name + "': undefined tensor");
  SectionKind kind = SectionKind::Float32;
  switch (tensor.scalar_type()) {
    case torch::kFloat:
      kind = SectionKind::Float32;
      break;
    case torch::kDouble:
      kind = SectionKind::Float64;
      break;
    case torch::kInt:
      kind = SectionKind::Int32;
      break;
    case torch::kLong:
      kind = SectionKind::Int64;
      break;
    default:
      throw std::invalid_argument("archive: section '" + name + "': unsupported tensor dtype " +
                                  std::string(c10::toString(tensor.scalar_type())) +
                                  " (expected float32, float64, int32 or int64)");
  }
  const torch::Tensor contiguous = tensor.detach().to(torch::kCPU).contiguous();
  Shape shape;
  for (int64_t extent : contiguous.sizes()) shape.push_back(static_cast<uint64_t>(extent));
  addSection(name, kind, shape, contiguous.data_ptr(),
             static_cast<size_t>(contiguous.numel()) * static_cast<size_t>(contiguous.element_size()));
}

std::string ArchiveWriter::header() const {
  std::string header(kMagic, sizeof(kMagic));
  append(header, kArchiveFormatVersion);
  append(header, uint32_t{0});
  append(header, sectionCount_);
  append(header, static_cast<uint64_t>(payload_.size()));
  append(header, archiveChecksum(payload_.data(), payload_.size()));
  return header;
}

std::string ArchiveWriter::toBytes() const {
  return header() + payload_;
}

void ArchiveWriter::save(const std::filesystem::path& path) const {
  const std::string head = header();
  writeFileAtomically(path, [&](std::ostream& stream) {
    stream.write(head.data(), static_cast<std::streamsize>(head.size()));
    stream.write(payload_.data(), static_cast<std::streamsize>(payload_.size()));
  });
}

// -----------------------------------------------------------------------------------------------------------
// ArchiveReader

ArchiveReader ArchiveReader::open(const std::filesystem::path& path) {
  return fromBytes(readRegularFile(path), path.string());
}

ArchiveReader ArchiveReader::fromBytes(std::string bytes, std::string sourceName) {
  ArchiveReader reader;
  reader.bytes_ = std::move(bytes);
  reader.sourceName_ = std::move(sourceName);
  reader.parse();
  return reader;
}

void ArchiveReader::parse() {
  const std::string& source = sourceName_;
  const CheckedPayload payload = checkedPayload(bytes_, source);
  sections_.reserve(static_cast<size_t>(payload.sectionCount));
  PayloadCursor cursor(source, payload.data, payload.size);
  for (uint64_t i = 0; i < payload.sectionCount; ++i) {
    std::string where = "section " + std::to_string(i);
    Section section;
    section.name = readSectionName(cursor, where, source);
    where += " ('" + section.name + "')";
    section.kind = readSectionKind(cursor, where, source);
    section.shape = readSectionShape(cursor, where, source);
    const auto byteCount = cursor.read<uint64_t>(where, "the byte count");
    skipAlignmentPadding(cursor, where, source);
    cursor.need(byteCount, where, "the content");
    checkContentSize(section.kind, section.shape, byteCount, where, source);
    section.offset = cursor.fileOffset();
    section.size = static_cast<size_t>(byteCount);
    cursor.take(byteCount, where, "the content");
    if (!index_.emplace(section.name, sections_.size()).second) {
      throw parseError(source, where + ": duplicate section name");
    }
    sections_.push_back(std::move(section));
  }
  if (cursor.remaining() != 0) {
    throw parseError(source, std::to_string(cursor.remaining()) + " unexpected bytes after the last of the " +
                                 std::to_string(payload.sectionCount) + " declared sections");
  }
}

std::vector<std::string> ArchiveReader::sectionNames() const {
  std::vector<std::string> names;
  names.reserve(sections_.size());
  for (const Section& section : sections_) names.push_back(section.name);
  return names;
}

const ArchiveReader::Section& ArchiveReader::section(const std::string& name) const {
  const auto found = index_.find(name);
  if (found == index_.end()) throw std::runtime_error(sourceName_ + ": missing section '" + name + "'");
  return sections_[found->second];
}

SectionKind ArchiveReader::kind(const std::string& name) const {
  return section(name).kind;
}

Shape ArchiveReader::shape(const std::string& name) const {
  return section(name).shape;
}

const ArchiveReader::Section& ArchiveReader::checkedSection(const std::string& name, SectionKind expected,
                                                            const std::optional<Shape>& expectedShape) const {
  const Section& found = section(name);
  if (found.kind != expected) {
    throw std::runtime_error(sourceName_ + ": section '" + name + "': expected " + sectionKindName(expected) +
                             ", found " + sectionKindName(found.kind));
  }
  if (expectedShape) {
    bool matches = expectedShape->size() == found.shape.size();
    for (size_t d = 0; matches && d < found.shape.size(); ++d) {
      matches = (*expectedShape)[d] == kAnyExtent || (*expectedShape)[d] == found.shape[d];
    }
    if (!matches) {
      throw std::runtime_error(sourceName_ + ": section '" + name + "': expected shape " +
                               shapeText(*expectedShape) + ", found " + shapeText(found.shape));
    }
  }
  return found;
}

std::string ArchiveReader::text(const std::string& name) const {
  const Section& found = checkedSection(name, SectionKind::Text, std::nullopt);
  return bytes_.substr(found.offset, found.size);
}

std::string ArchiveReader::bytes(const std::string& name) const {
  const Section& found = checkedSection(name, SectionKind::Bytes, std::nullopt);
  return bytes_.substr(found.offset, found.size);
}

template <typename T>
std::vector<T> ArchiveReader::array(const std::string& name, SectionKind kind,
                                    const std::optional<Shape>& expectedShape) const {
  const Section& found = checkedSection(name, kind, expectedShape);
  std::vector<T> values(found.size / sizeof(T));
  if (found.size > 0) std::memcpy(values.data(), bytes_.data() + found.offset, found.size);
  return values;
}

std::vector<float> ArchiveReader::floats(const std::string& name,
                                         const std::optional<Shape>& expectedShape) const {
  return array<float>(name, SectionKind::Float32, expectedShape);
}

std::vector<double> ArchiveReader::doubles(const std::string& name,
                                           const std::optional<Shape>& expectedShape) const {
  return array<double>(name, SectionKind::Float64, expectedShape);
}

std::vector<int32_t> ArchiveReader::int32s(const std::string& name,
                                           const std::optional<Shape>& expectedShape) const {
  return array<int32_t>(name, SectionKind::Int32, expectedShape);
}

std::vector<int64_t> ArchiveReader::int64s(const std::string& name,
                                           const std::optional<Shape>& expectedShape) const {
  return array<int64_t>(name, SectionKind::Int64, expectedShape);
}

torch::Tensor ArchiveReader::tensor(const std::string& name,
                                    const std::optional<Shape>& expectedShape) const {
  const Section& found = section(name);
  if (!isArray(found.kind)) {
    throw std::runtime_error(sourceName_ + ": section '" + name + "': expected a numeric array, found " +
                             sectionKindName(found.kind));
  }
  checkedSection(name, found.kind, expectedShape);
  std::vector<int64_t> sizes;
  for (uint64_t extent : found.shape) sizes.push_back(static_cast<int64_t>(extent));
  torch::Tensor result = torch::empty(sizes, torch::TensorOptions().dtype(scalarTypeOf(found.kind)));
  if (found.size > 0) std::memcpy(result.data_ptr(), bytes_.data() + found.offset, found.size);
  return result;
}

}  // namespace n3dmm
