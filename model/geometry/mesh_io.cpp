// Reading and writing single meshes: OBJ, PLY and OFF.
// Index:
// [SECTION] Shared parsing helpers
// [SECTION] OBJ reader
// [SECTION] PLY header
// [SECTION] PLY data
// [SECTION] PLY reader
// [SECTION] OFF reader
// [SECTION] Writers
// [SECTION] Format by extension
// [SECTION] Public functions
#include "model/geometry/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

#include "model/core/atomic_file.h"
#include "model/geometry/number_text.h"

namespace n3dmm {
namespace {

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Shared parsing helpers

// Mesh indices are int32_t, so no format may declare more vertices than that.
constexpr uint64_t kMaxVertexCount = static_cast<uint64_t>(std::numeric_limits<int32_t>::max());

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& where, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + where + ": " + what);
}

std::string lineLabel(size_t line) {
  return "line " + std::to_string(line);
}

std::string quoted(std::string_view text) {
  constexpr size_t kMaxShown = 40;
  if (text.size() > kMaxShown) return "'" + std::string(text.substr(0, kMaxShown)) + "...'";
  return "'" + std::string(text) + "'";
}

// Shortest text that reads back as the same double ("3" rather than std::to_string's "3.000000").
std::string numberText(double value) {
  char buffer[32];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// Splits a line into whitespace-separated tokens without allocating.
class Tokens {
 public:
  explicit Tokens(std::string_view text) : text_(text) {}

  bool next(std::string_view& token) {
    while (pos_ < text_.size() && isBlank(text_[pos_])) ++pos_;
    if (pos_ == text_.size()) return false;
    const size_t start = pos_;
    while (pos_ < text_.size() && !isBlank(text_[pos_])) ++pos_;
    token = text_.substr(start, pos_ - start);
    return true;
  }

 private:
  std::string_view text_;
  size_t pos_ = 0;
};

// Parses a whole token as a float. Decimal text is rounded straight to float (not via double, whose
// double rounding could change the last bit), so values written with shortest round-trip digits
// read back bit-exact. Magnitudes beyond float range give infinity so callers report them as
// non-finite; ones below it flush towards zero as a float cast would. Text beyond even double
// range is not a usable number.
bool parseFloat(std::string_view token, float& value) {
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+', which some writers emit
  std::from_chars_result result = std::from_chars(first, last, value);
  if (result.ec == std::errc::result_out_of_range) {
    double wide = 0;
    result = std::from_chars(first, last, wide);
    constexpr float kInfinity = std::numeric_limits<float>::infinity();
    value = std::fabs(wide) > std::numeric_limits<float>::max() ? (wide > 0 ? kInfinity : -kInfinity)
                                                                : static_cast<float>(wide);
  }
  return result.ec == std::errc() && result.ptr == last;
}

bool parseInteger(std::string_view token, int64_t& value) {
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+') ++first;
  const std::from_chars_result result = std::from_chars(first, last, value);
  return result.ec == std::errc() && result.ptr == last;
}

std::string polygonText(const std::vector<int32_t>& polygon, int32_t base) {
  std::string text;
  for (size_t i = 0; i < polygon.size() && i < 12; ++i)
    text += (i ? " " : "") + std::to_string(polygon[i] + base);
  if (polygon.size() > 12) text += " ...";
  return text;
}

// A face whose polygon names one vertex twice yields a zero-area triangle or a non-manifold fan,
// which breaks the fixed-topology assumptions (spiral orderings, hierarchy) downstream. Returns the
// repeated index, or -1 when all differ.
int32_t repeatedIndex(const std::vector<int32_t>& polygon) {
  if (polygon.size() <= 16) {
    for (size_t i = 0; i < polygon.size(); ++i) {
      for (size_t j = i + 1; j < polygon.size(); ++j) {
        if (polygon[i] == polygon[j]) return polygon[i];
      }
    }
    return -1;
  }
  std::vector<int32_t> sorted = polygon;
  std::sort(sorted.begin(), sorted.end());
  const auto repeated = std::adjacent_find(sorted.begin(), sorted.end());
  return repeated == sorted.end() ? -1 : *repeated;
}

// Fan-triangulates a polygon after the checks every format shares; base is the file's first index.
// where() names the face for messages and is only called on failure, keeping the common path cheap.
template <typename Where>
void addPolygon(const std::filesystem::path& path, const Where& where, const std::vector<int32_t>& polygon,
                int32_t base, std::vector<Triangle>& triangles) {
  if (polygon.size() < 3) {
    fail(path, where(), "expected a face with at least 3 vertices, found " + std::to_string(polygon.size()));
  }
  const int32_t repeated = repeatedIndex(polygon);
  if (repeated >= 0) {
    fail(path, where(),
         "face (vertices " + polygonText(polygon, base) + ") uses vertex " + std::to_string(repeated + base) +
             " more than once; degenerate faces break the fixed mesh topology");
  }
  for (size_t i = 1; i + 1 < polygon.size(); ++i) {
    triangles.push_back({polygon[0], polygon[i], polygon[i + 1]});
  }
}

// where() names the vertex for the message; it is only called on failure.
template <typename Where>
void requireFinite(const std::filesystem::path& path, const Where& where, const float* xyz) {
  for (int axis = 0; axis < 3; ++axis) {
    if (!std::isfinite(xyz[axis])) {
      fail(path, where(),
           std::string("expected a finite ") + "xyz"[axis] + " coordinate, found " + numberText(xyz[axis]));
    }
  }
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] OBJ reader

// Yields an OBJ file's statements: a line joined with those its trailing backslashes continue, with
// trailing blanks and the '#' comment removed.
class ObjStatements {
 public:
  explicit ObjStatements(const std::string& bytes) : bytes_(bytes) {}

  bool next(std::string_view& statement) {
    if (pos_ >= bytes_.size()) return false;
    statement = nextLine();
    startLine_ = lineNumber_;
    if (!statement.empty() && statement.back() == '\\') {
      joined_.assign(statement.substr(0, statement.size() - 1));
      bool continues = true;
      while (continues && pos_ < bytes_.size()) {
        const std::string_view continuation = nextLine();
        continues = !continuation.empty() && continuation.back() == '\\';
        joined_ += ' ';
        joined_.append(continuation.substr(0, continuation.size() - (continues ? 1 : 0)));
      }
      statement = joined_;
    }
    const size_t hash = statement.find('#');
    if (hash != std::string_view::npos) statement = statement.substr(0, hash);
    return true;
  }

  // The line the last statement starts on: messages name it even when the statement continues.
  size_t startLine() const { return startLine_; }

 private:
  std::string_view nextLine() {
    ++lineNumber_;
    size_t end = bytes_.find('\n', pos_);
    if (end == std::string::npos) end = bytes_.size();
    std::string_view line(bytes_.data() + pos_, end - pos_);
    pos_ = end + 1;
    while (!line.empty() && isBlank(line.back())) line.remove_suffix(1);
    return line;
  }

  const std::string& bytes_;
  size_t pos_ = 0;
  size_t lineNumber_ = 0;
  size_t startLine_ = 0;
  std::string joined_;  // only used for the rare lines continued with a trailing backslash
};

// Builds the mesh from an OBJ file's 'v' and 'f' statements. Positive indices may legally refer to
// vertices declared later, so those beyond the vertices read so far are kept and checked by finish();
// negative ones are relative and are checked at once.
class ObjMeshBuilder {
 public:
  explicit ObjMeshBuilder(const std::filesystem::path& path) : path_(path) {}

  void addVertex(Tokens& tokens, size_t line) {
    float xyz[3];
    for (int axis = 0; axis < 3; ++axis) {
      std::string_view token;
      if (!tokens.next(token)) {
        fail(path_, lineLabel(line), "expected 3 coordinates after 'v', found " + std::to_string(axis));
      }
      if (!parseFloat(token, xyz[axis])) {
        fail(path_, lineLabel(line), "expected a number for the vertex coordinate, found " + quoted(token));
      }
    }
    const auto where = [&] { return lineLabel(line); };
    requireFinite(path_, where, xyz);
    if (mesh_.vertexCount() >= kMaxVertexCount) {
      fail(path_, lineLabel(line), "more than " + std::to_string(kMaxVertexCount) + " vertices");
    }
    mesh_.positions.insert(mesh_.positions.end(), xyz, xyz + 3);
  }

  void addFace(Tokens& tokens, size_t line) {
    ++faceCount_;
    polygon_.clear();
    std::string_view token;
    while (tokens.next(token)) polygon_.push_back(cornerVertex(token, line));
    const auto where = [&] { return lineLabel(line) + ", face " + std::to_string(faceCount_); };
    addPolygon(path_, where, polygon_, 1, mesh_.triangles);
  }

  // Runs the checks that need the whole file, then hands the mesh over.
  Mesh finish() {
    if (mesh_.positions.empty()) fail(path_, "vertices", "expected at least one 'v' line, found none");
    for (const ForwardReference& reference : forwardReferences_) {
      if (reference.index > static_cast<int64_t>(mesh_.vertexCount())) {
        fail(path_, lineLabel(reference.line),
             "vertex index " + std::to_string(reference.index) + " is out of range: the file has " +
                 std::to_string(mesh_.vertexCount()) + " vertices");
      }
    }
    return std::move(mesh_);
  }

 private:
  struct ForwardReference {
    int64_t index;
    size_t line;
  };

  // The 0-based vertex a face corner such as "7", "-2" or "7/3/5" names.
  int32_t cornerVertex(std::string_view token, size_t line) {
    // Only the position index matters; texture and normal indices after '/' are ignored.
    const std::string_view vertexPart = token.substr(0, token.find('/'));
    int64_t index = 0;
    if (!parseInteger(vertexPart, index)) {
      fail(path_, lineLabel(line), "expected a vertex index in face corner " + quoted(token));
    }
    const int64_t vertexCount = static_cast<int64_t>(mesh_.vertexCount());
    if (index == 0) fail(path_, lineLabel(line), "vertex index 0 is invalid (OBJ indices start at 1)");
    if (index < 0) {
      if (index < -vertexCount) {
        fail(path_, lineLabel(line),
             "relative vertex index " + std::to_string(index) + " is out of range: only " +
                 std::to_string(vertexCount) + " vertices so far");
      }
      return static_cast<int32_t>(index + vertexCount);
    }
    if (index > static_cast<int64_t>(kMaxVertexCount)) {
      fail(path_, lineLabel(line),
           "vertex index " + std::to_string(index) + " is out of range (beyond 32-bit indices)");
    }
    if (index > vertexCount) forwardReferences_.push_back({index, line});
    return static_cast<int32_t>(index - 1);
  }

  const std::filesystem::path& path_;
  Mesh mesh_;
  std::vector<int32_t> polygon_;
  std::vector<ForwardReference> forwardReferences_;
  size_t faceCount_ = 0;
};

Mesh readObj(const std::filesystem::path& path, const std::string& bytes) {
  ObjStatements statements(bytes);
  ObjMeshBuilder builder(path);
  std::string_view statement;
  while (statements.next(statement)) {
    Tokens tokens(statement);
    std::string_view keyword;
    if (!tokens.next(keyword)) continue;
    if (keyword == "v") {
      builder.addVertex(tokens, statements.startLine());
    } else if (keyword == "f") {
      builder.addFace(tokens, statements.startLine());
    }
    // Every other statement (vt, vn, g, o, s, usemtl, mtllib, l, p, curves) carries nothing we keep.
  }
  return builder.finish();
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] PLY header

enum class PlyFormat { ascii, binaryLittleEndian, binaryBigEndian };
enum class PlyScalar { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

struct PlyProperty {
  std::string name;
  PlyScalar type = PlyScalar::float32;  // for a list: the item type
  bool isList = false;
  PlyScalar countType = PlyScalar::uint8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
  size_t headerLine = 0;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  size_t dataOffset = 0;
};

bool parsePlyScalar(std::string_view name, PlyScalar& type) {
  static const std::pair<std::string_view, PlyScalar> kNames[] = {
      {"char", PlyScalar::int8},      {"int8", PlyScalar::int8},       {"uchar", PlyScalar::uint8},
      {"uint8", PlyScalar::uint8},    {"short", PlyScalar::int16},     {"int16", PlyScalar::int16},
      {"ushort", PlyScalar::uint16},  {"uint16", PlyScalar::uint16},   {"int", PlyScalar::int32},
      {"int32", PlyScalar::int32},    {"uint", PlyScalar::uint32},     {"uint32", PlyScalar::uint32},
      {"float", PlyScalar::float32},  {"float32", PlyScalar::float32}, {"double", PlyScalar::float64},
      {"float64", PlyScalar::float64}};
  for (const auto& [text, value] : kNames) {
    if (name == text) {
      type = value;
      return true;
    }
  }
  return false;
}

size_t plyScalarSize(PlyScalar type) {
  switch (type) {
    case PlyScalar::int8:
    case PlyScalar::uint8:
      return 1;
    case PlyScalar::int16:
    case PlyScalar::uint16:
      return 2;
    case PlyScalar::int32:
    case PlyScalar::uint32:
    case PlyScalar::float32:
      return 4;
    case PlyScalar::float64:
      return 8;
  }
  return 8;
}

bool isPlyFloat(PlyScalar type) {
  return type == PlyScalar::float32 || type == PlyScalar::float64;
}

// Returns the next header line, advancing pos past it; the file must not end before 'end_header'.
std::string_view nextPlyHeaderLine(const std::filesystem::path& path, const std::string& bytes, size_t& pos,
                                   size_t& lineNumber) {
  if (pos >= bytes.size()) {
    fail(path, "header",
         lineNumber == 0
             ? "expected 'ply' on line 1, found an empty file"
             : "expected an 'end_header' line, found end of file after line " + std::to_string(lineNumber));
  }
  ++lineNumber;
  size_t end = bytes.find('\n', pos);
  const bool lastLine = end == std::string::npos;
  if (lastLine) end = bytes.size();
  const std::string_view line(bytes.data() + pos, end - pos);
  pos = lastLine ? end : end + 1;
  return line;
}

// Parses the rest of a 'format <encoding> <version>' line.
PlyFormat parsePlyFormat(const std::filesystem::path& path, Tokens& tokens, size_t lineNumber) {
  std::string_view name, version;
  tokens.next(name);
  tokens.next(version);
  PlyFormat format = PlyFormat::ascii;
  if (name == "binary_little_endian") {
    format = PlyFormat::binaryLittleEndian;
  } else if (name == "binary_big_endian") {
    format = PlyFormat::binaryBigEndian;
  } else if (name != "ascii") {
    fail(path, lineLabel(lineNumber),
         "expected format ascii, binary_little_endian or binary_big_endian, found " + quoted(name));
  }
  if (version != "1.0")
    fail(path, lineLabel(lineNumber), "expected format version 1.0, found " + quoted(version));
  return format;
}

// Parses the rest of an 'element <name> <count>' line; a malformed one is quoted whole in the message.
PlyElement parsePlyElement(const std::filesystem::path& path, Tokens& tokens, std::string_view line,
                           size_t lineNumber) {
  std::string_view name, count;
  int64_t parsedCount = -1;
  if (!tokens.next(name) || !tokens.next(count) || !parseInteger(count, parsedCount) || parsedCount < 0) {
    fail(path, lineLabel(lineNumber),
         "expected 'element <name> <count>' with a count >= 0, found " + quoted(line));
  }
  PlyElement element;
  element.name = std::string(name);
  element.count = static_cast<uint64_t>(parsedCount);
  element.headerLine = lineNumber;
  return element;
}

// Parses the rest of a 'property <type> <name>' or 'property list <count type> <item type> <name>' line.
PlyProperty parsePlyProperty(const std::filesystem::path& path, Tokens& tokens, size_t lineNumber) {
  PlyProperty property;
  std::string_view type, name;
  tokens.next(type);
  if (type == "list") {
    property.isList = true;
    std::string_view countType;
    tokens.next(countType);
    if (!parsePlyScalar(countType, property.countType) || isPlyFloat(property.countType)) {
      fail(path, lineLabel(lineNumber), "expected an integer list count type, found " + quoted(countType));
    }
    tokens.next(type);
  }
  if (!parsePlyScalar(type, property.type)) {
    fail(path, lineLabel(lineNumber),
         "expected a property type (char, uchar, short, ushort, int, uint, float, "
         "double or int8..float64), found " +
             quoted(type));
  }
  if (!tokens.next(name)) fail(path, lineLabel(lineNumber), "expected a property name after the type");
  property.name = std::string(name);
  return property;
}

PlyHeader readPlyHeader(const std::filesystem::path& path, const std::string& bytes) {
  PlyHeader header;
  bool sawFormat = false;
  size_t lineNumber = 0;
  size_t pos = 0;
  while (true) {
    const std::string_view line = nextPlyHeaderLine(path, bytes, pos, lineNumber);
    Tokens tokens(line);
    std::string_view keyword;
    if (lineNumber == 1) {
      if (!tokens.next(keyword) || keyword != "ply") {
        fail(path, lineLabel(1), "expected the 'ply' magic word, found " + quoted(line));
      }
      continue;
    }
    if (!tokens.next(keyword)) continue;
    if (keyword == "end_header") break;
    if (keyword == "format") {
      header.format = parsePlyFormat(path, tokens, lineNumber);
      sawFormat = true;
    } else if (keyword == "element") {
      header.elements.push_back(parsePlyElement(path, tokens, line, lineNumber));
    } else if (keyword == "property") {
      if (header.elements.empty()) {
        fail(path, lineLabel(lineNumber), "expected an 'element' line before the first 'property'");
      }
      header.elements.back().properties.push_back(parsePlyProperty(path, tokens, lineNumber));
    }
    // comment, obj_info and free text (old Blender exporters wrote unprefixed lines) carry nothing we use.
  }
  if (!sawFormat) fail(path, "header", "expected a 'format' line, found none");
  header.dataOffset = pos;
  return header;
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] PLY data

// Reads PLY element data from either encoding; every read is bounds-checked and reports the element
// and its index when the data ends early.
class PlyData {
 public:
  PlyData(const std::filesystem::path& path, const std::string& bytes, const PlyHeader& header)
      : path_(path),
        bytes_(bytes),
        format_(header.format),
        swapBytes_(format_ != PlyFormat::ascii &&
                   (format_ == PlyFormat::binaryLittleEndian) != hostIsLittleEndian()),
        pos_(header.dataOffset) {}

  void beginElement(const PlyElement& element, uint64_t index) {
    element_ = &element;
    index_ = index;
    property_ = nullptr;
  }

  void beginProperty(const PlyProperty& property) { property_ = &property; }

  size_t remainingBytes() const { return bytes_.size() - pos_; }

  // Smallest number of bytes an element can take, used to reject counts the file cannot hold.
  size_t minimumElementBytes(const PlyElement& element, const std::string* listNeedingThree) const {
    size_t total = 0;
    for (const PlyProperty& property : element.properties) {
      const bool needsThree = listNeedingThree && property.isList && property.name == *listNeedingThree;
      if (format_ == PlyFormat::ascii) {
        total += property.isList ? 1 + (needsThree ? 3 : 0) : 1;  // at least one character per value
      } else {
        total += property.isList
                     ? plyScalarSize(property.countType) + (needsThree ? 3 * plyScalarSize(property.type) : 0)
                     : plyScalarSize(property.type);
      }
    }
    return total;
  }

  double readScalar(PlyScalar type) {
    if (format_ == PlyFormat::ascii) {
      const std::string_view token = nextToken();
      if (isPlyFloat(type)) {
        float value = 0;
        if (!parseFloat(token, value)) failHere("expected a number, found " + quoted(token));
        return value;
      }
      int64_t value = 0;
      if (!parseInteger(token, value)) failHere("expected an integer, found " + quoted(token));
      return static_cast<double>(value);
    }
    const size_t size = plyScalarSize(type);
    if (remainingBytes() < size) failHere("data ends early (truncated file)");
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, size);
    pos_ += size;
    if (swapBytes_) std::reverse(raw, raw + size);
    return decode(type, raw);
  }

  // Reads a list count, rejecting negative ones and ones the remaining data cannot hold.
  uint64_t readCount(const PlyProperty& property) {
    const double count = readScalar(property.countType);
    if (count < 0)
      failHere("expected a list count >= 0, found " + std::to_string(static_cast<int64_t>(count)));
    const uint64_t itemBytes = format_ == PlyFormat::ascii ? 2 : plyScalarSize(property.type);
    if (count > static_cast<double>(remainingBytes() / itemBytes)) {
      failHere("list count " + std::to_string(static_cast<uint64_t>(count)) + " cannot fit: only " +
               std::to_string(remainingBytes()) + " bytes of data remain (corrupt count or truncated file)");
    }
    return static_cast<uint64_t>(count);
  }

  void skip(const PlyProperty& property) {
    if (!property.isList) {
      skipValues(property.type, 1);
      return;
    }
    skipValues(property.type, readCount(property));
  }

  [[noreturn]] void failHere(const std::string& what) const {
    std::string where = "element '" + element_->name + "' " + std::to_string(index_) + " of " +
                        std::to_string(element_->count);
    if (property_) where += ", property '" + property_->name + "'";
    fail(path_, where, what);
  }

 private:
  std::string_view nextToken() {
    while (pos_ < bytes_.size() && (isBlank(bytes_[pos_]) || bytes_[pos_] == '\n')) ++pos_;
    if (pos_ == bytes_.size()) failHere("data ends early (truncated file)");
    const size_t start = pos_;
    while (pos_ < bytes_.size() && !isBlank(bytes_[pos_]) && bytes_[pos_] != '\n') ++pos_;
    return std::string_view(bytes_.data() + start, pos_ - start);
  }

  void skipValues(PlyScalar type, uint64_t count) {
    if (format_ == PlyFormat::ascii) {
      for (uint64_t i = 0; i < count; ++i) nextToken();
      return;
    }
    const uint64_t size = plyScalarSize(type);
    if (count > remainingBytes() / size) failHere("data ends early (truncated file)");
    pos_ += static_cast<size_t>(count * size);
  }

  static double decode(PlyScalar type, const unsigned char* raw) {
    switch (type) {
      case PlyScalar::int8:
        return load<int8_t>(raw);
      case PlyScalar::uint8:
        return load<uint8_t>(raw);
      case PlyScalar::int16:
        return load<int16_t>(raw);
      case PlyScalar::uint16:
        return load<uint16_t>(raw);
      case PlyScalar::int32:
        return load<int32_t>(raw);
      case PlyScalar::uint32:
        return load<uint32_t>(raw);
      case PlyScalar::float32:
        return static_cast<double>(load<float>(raw));
      case PlyScalar::float64:
        return load<double>(raw);
    }
    return 0;
  }

  static bool hostIsLittleEndian() {
    const uint16_t one = 1;
    unsigned char first = 0;
    std::memcpy(&first, &one, 1);
    return first == 1;
  }

  // The raw bytes are already in host order here.
  template <typename T>
  static double load(const unsigned char* raw) {
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return static_cast<double>(value);
  }

  const std::filesystem::path& path_;
  const std::string& bytes_;
  PlyFormat format_;
  bool swapBytes_;
  size_t pos_;
  const PlyElement* element_ = nullptr;
  uint64_t index_ = 0;
  const PlyProperty* property_ = nullptr;
};

// -----------------------------------------------------------------------------------------------------------
// [SECTION] PLY reader

// Where a PLY file keeps the mesh: its vertex and face elements, and the positions in their property
// lists of the x, y and z coordinates and of the face's corner index list.
struct PlyMeshLayout {
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;  // none in a point cloud
  int axisProperty[3] = {-1, -1, -1};
  int indexProperty = -1;  // -1 without a face element, or for one that declares no faces
};

// The vertex element must exist and hold at least one vertex, and no more than 32-bit indices address.
void requireUsableVertexElement(const std::filesystem::path& path, const PlyElement* vertex) {
  if (!vertex) fail(path, "header", "expected an 'element vertex' declaration, found none");
  if (vertex->count == 0) fail(path, lineLabel(vertex->headerLine), "expected at least one vertex, found 0");
  if (vertex->count > kMaxVertexCount) {
    fail(path, lineLabel(vertex->headerLine),
         "vertex count " + std::to_string(vertex->count) + " exceeds the supported " +
             std::to_string(kMaxVertexCount));
  }
}

// Finds the scalar x, y and z properties of the vertex element.
void findPlyAxisProperties(const std::filesystem::path& path, const PlyElement& vertex,
                           int (&axisProperty)[3]) {
  for (size_t p = 0; p < vertex.properties.size(); ++p) {
    const PlyProperty& property = vertex.properties[p];
    for (int axis = 0; axis < 3; ++axis) {
      if (property.name != std::string(1, "xyz"[axis])) continue;
      if (property.isList) {
        fail(path, lineLabel(vertex.headerLine),
             "vertex property '" + property.name + "' must be a scalar, found a list");
      }
      axisProperty[axis] = static_cast<int>(p);
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (axisProperty[axis] < 0) {
      fail(path, lineLabel(vertex.headerLine),
           std::string("expected a vertex property '") + "xyz"[axis] + "', found none");
    }
  }
}

// Finds the face element's corner index list, which only a face element without faces may lack.
int findPlyIndexProperty(const std::filesystem::path& path, const PlyElement& face) {
  int indexProperty = -1;
  for (size_t p = 0; p < face.properties.size(); ++p) {
    const PlyProperty& property = face.properties[p];
    if (property.isList && (property.name == "vertex_indices" || property.name == "vertex_index")) {
      indexProperty = static_cast<int>(p);
    }
  }
  if (indexProperty < 0 && face.count > 0) {
    fail(path, lineLabel(face.headerLine),
         "expected a face list property 'vertex_indices' or 'vertex_index', found none");
  }
  return indexProperty;
}

// Locates the mesh in the header, rejecting headers that declare no usable one.
PlyMeshLayout findPlyMeshLayout(const std::filesystem::path& path, const PlyHeader& header) {
  PlyMeshLayout layout;
  for (const PlyElement& element : header.elements) {
    const PlyElement** slot = element.name == "vertex" ? &layout.vertex
                              : element.name == "face" ? &layout.face
                                                       : nullptr;
    if (!slot) continue;
    if (*slot) fail(path, lineLabel(element.headerLine), "element '" + element.name + "' is declared twice");
    *slot = &element;
  }
  requireUsableVertexElement(path, layout.vertex);
  findPlyAxisProperties(path, *layout.vertex, layout.axisProperty);
  if (layout.face) layout.indexProperty = findPlyIndexProperty(path, *layout.face);
  return layout;
}

// Rejects an element count the remaining data cannot hold before anything is allocated for it.
void requirePlyElementFits(const std::filesystem::path& path, const PlyElement& element, size_t minimumBytes,
                           size_t remainingBytes) {
  if (element.count > remainingBytes / minimumBytes) {
    fail(path, lineLabel(element.headerLine),
         "element '" + element.name + "' declares " + std::to_string(element.count) +
             " entries of at least " + std::to_string(minimumBytes) + " bytes, but only " +
             std::to_string(remainingBytes) + " bytes of data remain (truncated file or corrupt count)");
  }
}

// Reads past an element that is neither vertices nor faces, entry by entry since lists vary in length.
void skipPlyElement(PlyData& data, const PlyElement& element) {
  for (uint64_t index = 0; index < element.count; ++index) {
    data.beginElement(element, index);
    for (const PlyProperty& property : element.properties) {
      data.beginProperty(property);
      data.skip(property);
    }
  }
}

// A double beyond float range would turn infinite as a float, so it is rejected like a non-finite one.
float readPlyCoordinate(PlyData& data, PlyScalar type, int axis) {
  const double value = data.readScalar(type);
  if (!std::isfinite(value) || std::fabs(value) > std::numeric_limits<float>::max()) {
    data.failHere(std::string("expected a finite ") + "xyz"[axis] + " coordinate, found " +
                  numberText(value));
  }
  return static_cast<float>(value);
}

// Reads every vertex's x, y and z into positions, skipping its other properties.
void readPlyVertices(PlyData& data, const PlyElement& element, const int (&axisProperty)[3],
                     std::vector<float>& positions) {
  positions.resize(static_cast<size_t>(element.count) * 3);
  for (uint64_t index = 0; index < element.count; ++index) {
    data.beginElement(element, index);
    for (size_t p = 0; p < element.properties.size(); ++p) {
      const PlyProperty& property = element.properties[p];
      data.beginProperty(property);
      const int axis =
          static_cast<int>(std::find(axisProperty, axisProperty + 3, static_cast<int>(p)) - axisProperty);
      if (axis == 3) {
        data.skip(property);
        continue;
      }
      positions[static_cast<size_t>(index) * 3 + static_cast<size_t>(axis)] =
          readPlyCoordinate(data, property.type, axis);
    }
  }
}

// Reads one face's corner list; every entry must be a whole number naming one of the vertices.
void readPlyPolygon(PlyData& data, const PlyProperty& property, int64_t vertexCount,
                    std::vector<int32_t>& polygon) {
  const uint64_t count = data.readCount(property);
  polygon.clear();
  for (uint64_t corner = 0; corner < count; ++corner) {
    const double vertex = data.readScalar(property.type);
    if (vertex < 0 || vertex >= static_cast<double>(vertexCount) || vertex != std::floor(vertex)) {
      data.failHere("expected vertex indices in [0, " + std::to_string(vertexCount) + "), found " +
                    numberText(vertex));
    }
    polygon.push_back(static_cast<int32_t>(vertex));
  }
}

// Reads and triangulates every face's corner list (the property at indexProperty), skipping the rest.
void readPlyFaces(const std::filesystem::path& path, PlyData& data, const PlyElement& element,
                  int indexProperty, int64_t vertexCount, std::vector<Triangle>& triangles) {
  triangles.reserve(static_cast<size_t>(element.count));
  std::vector<int32_t> polygon;
  for (uint64_t index = 0; index < element.count; ++index) {
    data.beginElement(element, index);
    for (size_t p = 0; p < element.properties.size(); ++p) {
      const PlyProperty& property = element.properties[p];
      data.beginProperty(property);
      if (static_cast<int>(p) != indexProperty) {
        data.skip(property);
        continue;
      }
      readPlyPolygon(data, property, vertexCount, polygon);
      const auto where = [&] { return "element 'face' " + std::to_string(index); };
      addPolygon(path, where, polygon, 0, triangles);
    }
  }
}

Mesh readPly(const std::filesystem::path& path, const std::string& bytes) {
  const PlyHeader header = readPlyHeader(path, bytes);
  const PlyMeshLayout layout = findPlyMeshLayout(path, header);
  const std::string indexName = layout.indexProperty >= 0
                                    ? layout.face->properties[static_cast<size_t>(layout.indexProperty)].name
                                    : "";

  Mesh mesh;
  PlyData data(path, bytes, header);
  const int64_t vertexCount = static_cast<int64_t>(layout.vertex->count);
  for (const PlyElement& element : header.elements) {
    const bool isVertex = &element == layout.vertex;
    const bool isFace = &element == layout.face;
    const size_t minimumBytes = data.minimumElementBytes(element, isFace ? &indexName : nullptr);
    if (minimumBytes == 0) continue;  // no properties: nothing stored, whatever the count
    requirePlyElementFits(path, element, minimumBytes, data.remainingBytes());
    if (isVertex) {
      readPlyVertices(data, element, layout.axisProperty, mesh.positions);
    } else if (isFace) {
      readPlyFaces(path, data, element, layout.indexProperty, vertexCount, mesh.triangles);
    } else {
      skipPlyElement(data, element);
    }
  }
  return mesh;
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] OFF reader

// Yields the significant lines of a text file: '#' comments removed, blank lines skipped.
class TextLines {
 public:
  explicit TextLines(const std::string& bytes, size_t start = 0) : bytes_(bytes), pos_(start) {}

  bool next(std::string_view& line) {
    while (pos_ < bytes_.size()) {
      ++lineNumber_;
      size_t end = bytes_.find('\n', pos_);
      if (end == std::string::npos) end = bytes_.size();
      line = std::string_view(bytes_.data() + pos_, end - pos_);
      pos_ = end + 1;
      line = line.substr(0, line.find('#'));
      Tokens probe(line);
      std::string_view token;
      if (probe.next(token)) return true;
    }
    return false;
  }

  size_t lineNumber() const { return lineNumber_; }
  size_t remainingBytes() const { return pos_ < bytes_.size() ? bytes_.size() - pos_ : 0; }

 private:
  const std::string& bytes_;
  size_t pos_;
  size_t lineNumber_ = 0;
};

// Checks an OFF header keyword, [ST][C][N][4][n]OFF, and returns whether its vertices are homogeneous
// ('4': x y z w). The other prefixes add values to every vertex line, which are ignored because only
// the first coordinates of a line are read.
bool parseOffKeyword(const std::filesystem::path& path, std::string_view keyword, size_t headerLine) {
  std::string_view prefix = keyword;
  if (prefix.size() < 3 || prefix.substr(prefix.size() - 3) != "OFF") {
    fail(path, lineLabel(headerLine),
         "expected an OFF header keyword such as 'OFF' or 'COFF', found " + quoted(keyword));
  }
  prefix.remove_suffix(3);
  bool homogeneous = false;
  for (std::string_view option : {"ST", "C", "N", "4", "n"}) {
    if (prefix.substr(0, option.size()) == option) {
      if (option == "n") fail(path, lineLabel(headerLine), "n-dimensional OFF ('nOFF') is not supported");
      if (option == "4") homogeneous = true;
      prefix.remove_prefix(option.size());
    }
  }
  if (!prefix.empty()) fail(path, lineLabel(headerLine), "unknown OFF header keyword " + quoted(keyword));
  return homogeneous;
}

struct OffHeader {
  Tokens counts;             // the tokens holding the vertex and face counts
  bool homogeneous = false;  // 4OFF: every vertex line is x y z w
};

// Reads the header keyword, which is optional, and finds the counts: on the keyword's line, on the line
// after it, or in a file without a keyword on the first line.
OffHeader readOffHeader(const std::filesystem::path& path, TextLines& lines) {
  std::string_view line;
  if (!lines.next(line))
    fail(path, "header", "expected 'OFF' and the vertex and face counts, found an empty file");
  Tokens headerTokens(line);
  std::string_view keyword;
  headerTokens.next(keyword);
  int64_t leadingCount = 0;
  if (parseInteger(keyword, leadingCount)) return {Tokens(line), false};  // a headerless file's vertex count
  const size_t headerLine = lines.lineNumber();
  const bool homogeneous = parseOffKeyword(path, keyword, headerLine);
  std::string_view token;
  Tokens rest = headerTokens;
  if (rest.next(token)) {
    if (token == "BINARY") fail(path, lineLabel(headerLine), "binary OFF is not supported, only text");
    return {headerTokens, homogeneous};  // counts on the header line itself
  }
  if (!lines.next(line)) fail(path, "header", "expected the vertex and face counts, found end of file");
  return {Tokens(line), homogeneous};
}

struct OffCounts {
  int64_t vertices;
  int64_t faces;
};

// Parses '<vertices> <faces> [<edges>]' and rejects counts that 32-bit indices or the rest of the file
// cannot hold.
OffCounts readOffCounts(const std::filesystem::path& path, Tokens& countTokens, size_t countLine,
                        size_t remainingBytes) {
  std::string_view vertexToken, faceToken;
  int64_t vertexCount = -1, faceCount = -1;
  if (!countTokens.next(vertexToken) || !countTokens.next(faceToken) ||
      !parseInteger(vertexToken, vertexCount) || !parseInteger(faceToken, faceCount) || vertexCount < 0 ||
      faceCount < 0) {
    fail(path, lineLabel(countLine), "expected '<vertices> <faces> [<edges>]' as non-negative integers");
  }
  if (vertexCount == 0) fail(path, lineLabel(countLine), "expected at least one vertex, found 0");
  if (static_cast<uint64_t>(vertexCount) > kMaxVertexCount) {
    fail(path, lineLabel(countLine),
         "vertex count " + std::to_string(vertexCount) + " exceeds the supported " +
             std::to_string(kMaxVertexCount));
  }
  // A vertex line takes at least 6 bytes ("0 0 0\n") and a face line 8 ("3 0 1 2\n"), so counts the
  // rest of the file cannot hold are rejected before anything is allocated.
  const uint64_t available = remainingBytes + 1;
  if (static_cast<uint64_t>(vertexCount) > available / 6 ||
      static_cast<uint64_t>(faceCount) > available / 8 ||
      static_cast<uint64_t>(vertexCount) * 6 + static_cast<uint64_t>(faceCount) * 8 > available) {
    fail(path, lineLabel(countLine),
         "declares " + std::to_string(vertexCount) + " vertices and " + std::to_string(faceCount) +
             " faces, but only " + std::to_string(remainingBytes) +
             " bytes follow (truncated file or corrupt counts)");
  }
  return {vertexCount, faceCount};
}

// Reads vertexCount vertex lines into positions, dividing homogeneous coordinates by w.
void readOffVertices(const std::filesystem::path& path, TextLines& lines, int64_t vertexCount,
                     bool homogeneous, std::vector<float>& positions) {
  positions.resize(static_cast<size_t>(vertexCount) * 3);
  const int components = homogeneous ? 4 : 3;
  std::string_view line;
  for (int64_t v = 0; v < vertexCount; ++v) {
    if (!lines.next(line)) {
      fail(path, "vertex " + std::to_string(v),
           "expected " + std::to_string(vertexCount) + " vertex lines, found end of file (truncated)");
    }
    Tokens tokens(line);
    float values[4] = {0, 0, 0, 1};
    for (int c = 0; c < components; ++c) {
      std::string_view token;
      if (!tokens.next(token)) {
        fail(path, lineLabel(lines.lineNumber()),
             "expected " + std::to_string(components) + " coordinates for vertex " + std::to_string(v) +
                 ", found " + std::to_string(c));
      }
      if (!parseFloat(token, values[c])) {
        fail(
            path, lineLabel(lines.lineNumber()),
            "expected a number for a coordinate of vertex " + std::to_string(v) + ", found " + quoted(token));
      }
    }
    float* xyz = &positions[static_cast<size_t>(v) * 3];
    for (int axis = 0; axis < 3; ++axis) xyz[axis] = homogeneous ? values[axis] / values[3] : values[axis];
    const auto where = [&] { return lineLabel(lines.lineNumber()) + ", vertex " + std::to_string(v); };
    requireFinite(path, where, xyz);
  }
}

// Parses a face line, '<n> <index>...', into polygon. Anything after the indices is a face colour, which
// is ignored.
template <typename Where>
void parseOffPolygon(const std::filesystem::path& path, const Where& where, std::string_view line,
                     int64_t vertexCount, std::vector<int32_t>& polygon) {
  Tokens tokens(line);
  std::string_view token;
  int64_t corners = -1;
  tokens.next(token);
  if (!parseInteger(token, corners) || corners < 0) {
    fail(path, where(), "expected the face's vertex count, found " + quoted(token));
  }
  if (static_cast<uint64_t>(corners) > line.size()) {
    fail(path, where(), "face vertex count " + std::to_string(corners) + " exceeds what the line holds");
  }
  polygon.clear();
  for (int64_t c = 0; c < corners; ++c) {
    int64_t index = -1;
    if (!tokens.next(token)) {
      fail(path, where(),
           "expected " + std::to_string(corners) + " vertex indices, found " + std::to_string(c));
    }
    if (!parseInteger(token, index) || index < 0 || index >= vertexCount) {
      fail(path, where(),
           "expected vertex indices in [0, " + std::to_string(vertexCount) + "), found " + quoted(token));
    }
    polygon.push_back(static_cast<int32_t>(index));
  }
}

// Reads faceCount face lines and triangulates them.
void readOffFaces(const std::filesystem::path& path, TextLines& lines, int64_t faceCount, int64_t vertexCount,
                  std::vector<Triangle>& triangles) {
  triangles.reserve(static_cast<size_t>(faceCount));
  std::vector<int32_t> polygon;
  std::string_view line;
  for (int64_t f = 0; f < faceCount; ++f) {
    if (!lines.next(line)) {
      fail(path, "face " + std::to_string(f),
           "expected " + std::to_string(faceCount) + " face lines, found end of file (truncated)");
    }
    const size_t faceLine = lines.lineNumber();
    const auto where = [&] { return lineLabel(faceLine) + ", face " + std::to_string(f); };
    parseOffPolygon(path, where, line, vertexCount, polygon);
    addPolygon(path, where, polygon, 0, triangles);
  }
}

Mesh readOff(const std::filesystem::path& path, const std::string& bytes) {
  TextLines lines(bytes);
  OffHeader header = readOffHeader(path, lines);
  const OffCounts counts = readOffCounts(path, header.counts, lines.lineNumber(), lines.remainingBytes());
  Mesh mesh;
  readOffVertices(path, lines, counts.vertices, header.homogeneous, mesh.positions);
  readOffFaces(path, lines, counts.faces, counts.vertices, mesh.triangles);
  return mesh;
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Writers

void requireWritable(const std::filesystem::path& path, const Mesh& mesh) {
  if (mesh.positions.size() % 3 != 0) {
    fail(path, "positions",
         "expected a multiple of 3 floats, found " + std::to_string(mesh.positions.size()));
  }
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    const auto where = [&] { return "vertex " + std::to_string(v); };
    requireFinite(path, where, &mesh.positions[3 * v]);
  }
  const int64_t vertexCount = static_cast<int64_t>(mesh.vertexCount());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int32_t index : mesh.triangles[t]) {
      if (index < 0 || index >= vertexCount) {
        fail(path, "triangle " + std::to_string(t),
             "expected vertex indices in [0, " + std::to_string(vertexCount) + "), found " +
                 std::to_string(index));
      }
    }
  }
}

using number_text::appendFloat;
using number_text::appendInteger;

void appendLittleEndian(std::string& out, uint32_t bits) {
  for (int shift = 0; shift < 32; shift += 8) out += static_cast<char>((bits >> shift) & 0xffu);
}

std::string plyBytes(const Mesh& mesh) {
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by n3dmm\nelement vertex " +
                    std::to_string(mesh.vertexCount()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(mesh.triangleCount()) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + mesh.positions.size() * 4 + mesh.triangles.size() * 13);
  for (float value : mesh.positions) {
    uint32_t bits = 0;
    std::memcpy(&bits, &value, sizeof(bits));
    appendLittleEndian(out, bits);
  }
  for (const Triangle& triangle : mesh.triangles) {
    out += static_cast<char>(3);
    for (int32_t index : triangle) appendLittleEndian(out, static_cast<uint32_t>(index));
  }
  return out;
}

std::string offText(const Mesh& mesh) {
  std::string out =
      "OFF\n" + std::to_string(mesh.vertexCount()) + " " + std::to_string(mesh.triangleCount()) + " 0\n";
  out.reserve(out.size() + mesh.positions.size() * 12 + mesh.triangles.size() * 24);
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    for (int axis = 0; axis < 3; ++axis) {
      if (axis) out += ' ';
      appendFloat(out, mesh.positions[3 * v + static_cast<size_t>(axis)]);
    }
    out += '\n';
  }
  for (const Triangle& triangle : mesh.triangles) {
    out += '3';
    for (int32_t index : triangle) {
      out += ' ';
      appendInteger(out, index);
    }
    out += '\n';
  }
  return out;
}

ObjExtras objExtrasOf(const Mesh& mesh) {
  ObjExtras extras;
  extras.comments = {"n3dmm mesh: " + std::to_string(mesh.vertexCount()) + " vertices, " +
                     std::to_string(mesh.triangleCount()) + " triangles"};
  return extras;
}

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Format by extension

std::string lowercaseExtension(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

[[noreturn]] void failUnsupported(const std::filesystem::path& path, const std::string& extension) {
  fail(path, "format", "unsupported mesh file extension '" + extension + "' (supported: .obj, .ply, .off)");
}

}  // namespace

// -----------------------------------------------------------------------------------------------------------
// [SECTION] Public functions

std::string objFileText(const std::vector<float>& positions, const std::vector<Triangle>& triangles,
                        const ObjExtras& extras) {
  const size_t vertexCount = positions.size() / 3;
  std::string out;
  out.reserve(vertexCount * (extras.colours ? 80 : 56) + triangles.size() * 40 + 512);
  for (const std::string& line : extras.comments) out += "# " + line + "\n";
  if (!extras.objectName.empty()) out += "o " + extras.objectName + "\n";
  for (size_t v = 0; v < vertexCount; ++v) {
    out += 'v';
    for (size_t axis = 0; axis < 3; ++axis) {
      out += ' ';
      appendFloat(out, positions[3 * v + axis]);
    }
    if (extras.colours) {
      for (size_t channel = 0; channel < 3; ++channel) {
        out += ' ';
        appendFloat(out, (*extras.colours)[3 * v + channel]);
      }
    }
    out += '\n';
  }
  if (extras.normals) {
    for (size_t v = 0; v < vertexCount; ++v) {
      out += "vn";
      for (size_t axis = 0; axis < 3; ++axis) {
        out += ' ';
        appendFloat(out, (*extras.normals)[3 * v + axis]);
      }
      out += '\n';
    }
    out += "s 1\n";
  }
  for (const Triangle& triangle : triangles) {
    out += 'f';
    for (int32_t index : triangle) {
      out += ' ';
      appendInteger(out, int64_t{index} + 1);
      if (extras.normals) {
        out += "//";
        appendInteger(out, int64_t{index} + 1);
      }
    }
    out += '\n';
  }
  return out;
}

Mesh readMesh(const std::filesystem::path& path) {
  const std::string extension = lowercaseExtension(path);
  if (extension != ".obj" && extension != ".ply" && extension != ".off") failUnsupported(path, extension);
  std::string bytes = readFileBytes(path);
  if (bytes.size() >= 2 &&
      ((bytes[0] == '\xfe' && bytes[1] == '\xff') || (bytes[0] == '\xff' && bytes[1] == '\xfe'))) {
    fail(path, "encoding", "expected ASCII or UTF-8 text, found a UTF-16 byte order mark");
  }
  // Some Windows tools start text files with a UTF-8 byte order mark; the parsers never see it.
  if (bytes.compare(0, 3, "\xef\xbb\xbf") == 0) bytes.erase(0, 3);
  if (extension == ".obj") return readObj(path, bytes);
  if (extension == ".ply") return readPly(path, bytes);
  return readOff(path, bytes);
}

void writeMesh(const std::filesystem::path& path, const Mesh& mesh) {
  const std::string extension = lowercaseExtension(path);
  if (extension != ".obj" && extension != ".ply" && extension != ".off") failUnsupported(path, extension);
  requireWritable(path, mesh);
  const std::string content = extension == ".obj"   ? objFileText(mesh.positions, mesh.triangles, objExtrasOf(mesh))
                              : extension == ".ply" ? plyBytes(mesh)
                                                    : offText(mesh);
  writeFileAtomically(path, [&](std::ostream& stream) {
    stream.write(content.data(), static_cast<std::streamsize>(content.size()));
  });
}

}  // namespace n3dmm
