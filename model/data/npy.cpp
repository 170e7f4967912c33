#include "model/data/npy.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "model/core/atomic_file.h"

// The data section is copied straight into (or out of) float memory, which is only right on a
// little-endian host; every platform we build for is one.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "npy.cpp assumes a little-endian host");

namespace n3dmm {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;

std::string shapeText(const std::vector<size_t>& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += std::to_string(shape[i]);
  }
  if (shape.size() == 1) text += ",";
  return text + ")";
}

// A recursive-descent reader for the one Python literal a .npy header holds:
// {'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), } in any key order.
class HeaderParser {
 public:
  HeaderParser(const std::string& file, const std::string& text) : file_(file), text_(text) {}

  struct Header {
    std::string descr;
    bool fortranOrder = false;
    std::vector<size_t> shape;
  };

  Header parse() {
    Header header;
    bool haveDescr = false, haveFortran = false, haveShape = false;
    skipSpace();
    expect('{');
    for (;;) {
      skipSpace();
      if (peek() == '}') break;
      const size_t keyAt = pos_;
      std::string key = parseString();
      skipSpace();
      expect(':');
      skipSpace();
      if (key == "descr") {
        if (haveDescr) fail(keyAt, "duplicate key 'descr'");
        header.descr = parseString();
        haveDescr = true;
      } else if (key == "fortran_order") {
        if (haveFortran) fail(keyAt, "duplicate key 'fortran_order'");
        header.fortranOrder = parseBool();
        haveFortran = true;
      } else if (key == "shape") {
        if (haveShape) fail(keyAt, "duplicate key 'shape'");
        header.shape = parseShape();
        haveShape = true;
      } else {
        fail(keyAt, "unexpected key '" + key + "' (expected only 'descr', 'fortran_order' and 'shape')");
      }
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() == '}') break;
      fail(pos_, "expected ',' or '}' after the value of '" + key + "'");
    }
    ++pos_;  // the closing brace
    skipSpace();
    if (pos_ != text_.size()) fail(pos_, "unexpected text after the closing '}'");
    if (!haveDescr) fail(pos_, "missing key 'descr'");
    if (!haveFortran) fail(pos_, "missing key 'fortran_order'");
    if (!haveShape) fail(pos_, "missing key 'shape'");
    return header;
  }

 private:
  [[noreturn]] void fail(size_t at, const std::string& what) const {
    throw std::runtime_error(file_ + ": malformed npy header at character " + std::to_string(at) + ": " +
                             what + " in \"" + printable() + "\"");
  }

  // The header for the message, trimmed of its padding and with control bytes escaped.
  std::string printable() const {
    std::string out;
    size_t end = text_.find_last_not_of(" \n\t\r");
    end = end == std::string::npos ? 0 : end + 1;
    for (size_t i = 0; i < end && out.size() < 200; ++i) {
      unsigned char c = static_cast<unsigned char>(text_[i]);
      out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
    }
    return out;
  }

  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }

  void skipSpace() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }

  void expect(char c) {
    if (peek() != c) fail(pos_, std::string("expected '") + c + "'");
    ++pos_;
  }

  std::string parseString() {
    const char quote = peek();
    if (quote != '\'' && quote != '"') fail(pos_, "expected a quoted string");
    const size_t start = ++pos_;
    while (pos_ < text_.size() && text_[pos_] != quote) ++pos_;
    if (pos_ == text_.size()) fail(start - 1, "unterminated string");
    return text_.substr(start, pos_++ - start);
  }

  bool parseBool() {
    if (text_.compare(pos_, 4, "True") == 0) {
      pos_ += 4;
      return true;
    }
    if (text_.compare(pos_, 5, "False") == 0) {
      pos_ += 5;
      return false;
    }
    fail(pos_, "expected True or False for 'fortran_order'");
  }

  std::vector<size_t> parseShape() {
    std::vector<size_t> shape;
    expect('(');
    bool sawComma = false;
    for (;;) {
      skipSpace();
      if (peek() == ')') break;
      shape.push_back(parseDimension());
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        sawComma = true;
        continue;
      }
      if (peek() != ')') fail(pos_, "expected ',' or ')' in 'shape'");
    }
    // "(5)" is the integer 5 in Python, not a tuple; NumPy writes a one-dimensional shape as "(5,)".
    if (shape.size() == 1 && !sawComma)
      fail(pos_, "'shape' (" + std::to_string(shape[0]) + ") is not a tuple");
    ++pos_;
    return shape;
  }

  size_t parseDimension() {
    const size_t start = pos_;
    if (peek() < '0' || peek() > '9') fail(pos_, "expected a non-negative integer in 'shape'");
    size_t value = 0;
    while (peek() >= '0' && peek() <= '9') {
      const size_t digit = static_cast<size_t>(peek() - '0');
      if (value > (std::numeric_limits<size_t>::max() - digit) / 10)
        fail(start, "dimension overflows in 'shape'");
      value = value * 10 + digit;
      ++pos_;
    }
    return value;
  }

  const std::string& file_;
  const std::string& text_;
  size_t pos_ = 0;
};

uint32_t littleEndian(const unsigned char* bytes, size_t count) {
  uint32_t value = 0;
  for (size_t i = count; i-- > 0;) value = (value << 8) | bytes[i];
  return value;
}

// The size of the file, refused unless it is a regular file whose size can be read.
uintmax_t regularFileSize(const std::filesystem::path& path, const std::string& name) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::runtime_error(name + ": cannot open npy file: " +
                             (std::filesystem::exists(path, error) ? "not a regular file" : "no such file"));
  }
  const uintmax_t fileSize = std::filesystem::file_size(path, error);
  if (error) throw std::runtime_error(name + ": cannot read the file size: " + error.message());
  return fileSize;
}

struct RawHeader {
  std::string text;      // the header dictionary, still unparsed
  uintmax_t dataOffset;  // where the data section starts in the file
};

// Reads the preamble and the header text after it, leaving the stream at the start of the data. Every
// length is checked against the file size before it is read or allocated.
RawHeader readRawHeader(std::istream& stream, const std::string& name, uintmax_t fileSize) {
  // Magic (6), version (2), then a 2-byte (v1) or 4-byte (v2, v3) little-endian header length.
  unsigned char preamble[12];
  const size_t fixedSize = std::min<uintmax_t>(fileSize, 8);
  stream.read(reinterpret_cast<char*>(preamble), static_cast<std::streamsize>(fixedSize));
  if (fixedSize < kMagicSize || std::memcmp(preamble, kMagic, kMagicSize) != 0) {
    throw std::runtime_error(name + ": not an npy file (the magic string \\x93NUMPY is missing)");
  }
  if (fixedSize < 8)
    throw std::runtime_error(name + ": truncated npy header: the file ends inside the version");
  const int major = preamble[6], minor = preamble[7];
  if ((major != 1 && major != 2 && major != 3) || minor != 0) {
    throw std::runtime_error(name + ": unsupported npy format version " + std::to_string(major) + "." +
                             std::to_string(minor) + " (expected 1.0, 2.0 or 3.0)");
  }
  const size_t lengthBytes = major == 1 ? 2 : 4;
  if (fileSize < 8 + lengthBytes) {
    throw std::runtime_error(name + ": truncated npy header: the file ends inside the header length");
  }
  stream.read(reinterpret_cast<char*>(preamble + 8), static_cast<std::streamsize>(lengthBytes));
  const uint32_t headerLength = littleEndian(preamble + 8, lengthBytes);
  const uintmax_t dataOffset = 8 + lengthBytes + uintmax_t{headerLength};
  if (dataOffset > fileSize) {
    throw std::runtime_error(name + ": truncated npy header: it declares " + std::to_string(headerLength) +
                             " header bytes but the file has only " +
                             std::to_string(fileSize - 8 - lengthBytes) + " after the length field");
  }
  std::string headerText(headerLength, '\0');
  stream.read(headerText.data(), headerLength);
  if (!stream) throw std::runtime_error(name + ": read error in the npy header");
  return {std::move(headerText), dataOffset};
}

// Bytes per element of the header's dtype; only little-endian float32 and float64 in C order are read.
size_t checkedItemSize(const std::string& name, const HeaderParser::Header& header) {
  size_t itemSize = 0;
  if (header.descr == "<f4") {
    itemSize = 4;
  } else if (header.descr == "<f8") {
    itemSize = 8;
  } else if (header.descr == ">f4" || header.descr == ">f8") {
    throw std::runtime_error(name + ": dtype '" + header.descr +
                             "' is big-endian; only little-endian '<f4' and '<f8' are supported");
  } else {
    throw std::runtime_error(name + ": unsupported dtype '" + header.descr + "' (expected '<f4' or '<f8')");
  }
  if (header.fortranOrder) {
    throw std::runtime_error(name + ": fortran_order is True; only C-order (row-major) arrays are supported");
  }
  return itemSize;
}

// The element count of the header's shape, refused unless its data fills exactly the bytes `available`
// after the header.
uintmax_t checkedElementCount(const std::string& name, const HeaderParser::Header& header, size_t itemSize,
                              uintmax_t available) {
  // Multiply in the byte domain against the file size so that no shape can make us allocate more
  // than the file holds.
  uintmax_t count = 1;
  for (size_t dimension : header.shape) {
    if (dimension != 0 && count > std::numeric_limits<uintmax_t>::max() / itemSize / dimension) {
      throw std::runtime_error(name + ": shape " + shapeText(header.shape) +
                               " overflows the addressable size");
    }
    count *= dimension;
  }
  const uintmax_t expectedBytes = count * itemSize;
  if (expectedBytes > available) {
    throw std::runtime_error(name + ": truncated data: shape " + shapeText(header.shape) + " of '" +
                             header.descr + "' needs " + std::to_string(expectedBytes) +
                             " bytes, the file has " + std::to_string(available) + " after the header");
  }
  if (expectedBytes < available) {
    throw std::runtime_error(name + ": " + std::to_string(available - expectedBytes) +
                             " unexpected bytes after the data of shape " + shapeText(header.shape));
  }
  return count;
}

// In blocks, so that a listener hears how far a large file has got.
void readFloat32Data(std::istream& stream, std::vector<float>& values, const NpyReadProgress& progress) {
  constexpr uintmax_t kBlockBytes = uintmax_t{8} << 20;
  const uintmax_t totalBytes = uintmax_t{values.size()} * sizeof(float);
  auto* bytes = reinterpret_cast<char*>(values.data());
  for (uintmax_t done = 0; done < totalBytes && stream;) {
    const uintmax_t todo = std::min(kBlockBytes, totalBytes - done);
    stream.read(bytes + done, static_cast<std::streamsize>(todo));
    done += todo;
    if (progress && stream) progress(done, totalBytes);
  }
}

// Converted in blocks so that a large float64 file needs only a small extra buffer.
void readFloat64Data(std::istream& stream, std::vector<float>& values, const NpyReadProgress& progress) {
  const size_t count = values.size();
  const uintmax_t totalBytes = uintmax_t{count} * sizeof(double);
  std::vector<double> block(std::min<size_t>(count, size_t{1} << 16));
  for (size_t done = 0; done < count && stream;) {
    const size_t todo = std::min(block.size(), count - done);
    stream.read(reinterpret_cast<char*>(block.data()), static_cast<std::streamsize>(todo * sizeof(double)));
    std::transform(block.begin(), block.begin() + static_cast<std::ptrdiff_t>(todo),
                   values.begin() + static_cast<std::ptrdiff_t>(done),
                   [](double value) { return static_cast<float>(value); });
    done += todo;
    if (progress && stream) progress(done * sizeof(double), totalBytes);
  }
}

}  // namespace

NpyArray readNpy(const std::filesystem::path& path, const NpyReadProgress& progress) {
  const std::string name = path.string();
  const uintmax_t fileSize = regularFileSize(path, name);
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw std::runtime_error(name + ": cannot open for reading: " + std::strerror(errno));

  const RawHeader rawHeader = readRawHeader(stream, name, fileSize);
  const HeaderParser::Header header = HeaderParser(name, rawHeader.text).parse();
  const size_t itemSize = checkedItemSize(name, header);
  const uintmax_t count = checkedElementCount(name, header, itemSize, fileSize - rawHeader.dataOffset);

  NpyArray array;
  array.shape = header.shape;
  array.values.resize(static_cast<size_t>(count));
  if (itemSize == 4) {
    readFloat32Data(stream, array.values, progress);
  } else {
    readFloat64Data(stream, array.values, progress);
  }
  if (!stream) throw std::runtime_error(name + ": read error in the npy data");
  return array;
}

void writeNpy(const std::filesystem::path& path, const std::vector<size_t>& shape, const float* values) {
  size_t count = 1;
  for (size_t dimension : shape) {
    if (dimension != 0 && count > std::numeric_limits<size_t>::max() / sizeof(float) / dimension) {
      throw std::runtime_error(path.string() + ": writeNpy: shape " + shapeText(shape) + " overflows");
    }
    count *= dimension;
  }
  if (count > 0 && values == nullptr) {
    throw std::runtime_error(path.string() + ": writeNpy: no values for shape " + shapeText(shape));
  }
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shapeText(shape) + ", }";
  // NumPy pads the header with spaces and a final newline so the data starts on a 64-byte boundary.
  // Version 1.0 stores the length in 2 bytes; only a shape of thousands of dimensions needs 2.0.
  auto paddedLength = [&](size_t lengthBytes) {
    const size_t prefix = kMagicSize + 2 + lengthBytes;
    return (prefix + header.size() + 1 + 63) / 64 * 64 - prefix;
  };
  const size_t lengthBytes = paddedLength(2) > 0xffff ? 4 : 2;
  header.append(paddedLength(lengthBytes) - header.size() - 1, ' ');
  header += '\n';
  std::string preamble(kMagic, kMagicSize);
  preamble += static_cast<char>(lengthBytes == 2 ? 1 : 2);
  preamble += '\0';
  for (size_t i = 0; i < lengthBytes; ++i) preamble += static_cast<char>((header.size() >> (8 * i)) & 0xff);
  writeFileAtomically(path, [&](std::ostream& stream) {
    stream.write(preamble.data(), static_cast<std::streamsize>(preamble.size()));
    stream.write(header.data(), static_cast<std::streamsize>(header.size()));
    if (count > 0) {
      stream.write(reinterpret_cast<const char*>(values),
                   static_cast<std::streamsize>(count * sizeof(float)));
    }
  });
}

}  // namespace n3dmm
