#include "model/format/archive.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "model/core/atomic_file.h"
#include "model/core/random.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;

template <typename T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <typename T>
void putAt(std::string& bytes, size_t offset, T value) {
  std::memcpy(&bytes[offset], &value, sizeof(T));
}

template <typename T>
void append(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// A file from a hand-made payload with a correct checksum, so that parsing gets past the header.
std::string fileWithPayload(const std::string& payload, uint64_t sectionCount) {
  std::string file("N3DMM\x1a\n\0", 8);
  append(file, uint32_t{1});
  append(file, uint32_t{0});
  append(file, sectionCount);
  append(file, static_cast<uint64_t>(payload.size()));
  append(file, archiveChecksum(payload.data(), payload.size()));
  return file + payload;
}

// Section header bytes as the format lays them out, followed by the padding the writer would add.
std::string sectionHeader(const std::string& name, uint8_t kind, const std::vector<uint64_t>& dims,
                          uint64_t byteCount, size_t payloadOffset) {
  std::string out;
  append(out, static_cast<uint32_t>(name.size()));
  out += name;
  append(out, kind);
  append(out, static_cast<uint32_t>(dims.size()));
  for (uint64_t d : dims) append(out, d);
  append(out, byteCount);
  const size_t end = kArchiveHeaderSize + payloadOffset + out.size();
  out.append((8 - end % 8) % 8, '\0');
  return out;
}

void patchChecksum(std::string& file) {
  putAt(file, 32, archiveChecksum(file.data() + kArchiveHeaderSize, file.size() - kArchiveHeaderSize));
}

std::string errorOf(const std::string& bytes, const std::string& source = "m.n3dmm") {
  try {
    ArchiveReader::fromBytes(bytes, source);
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

ArchiveWriter smallArchive() {
  ArchiveWriter writer;
  writer.addText("info/description", "a small archive, 3 sections");
  writer.addFloats("data/values", {2, 3}, {1.5f, -2.0f, 0.0f, 3.25f, 1e-3f, -7.0f});
  writer.addInt32s("data/indices", {4}, {0, 1, -1, 2147483647});
  writer.addBytes("blob", std::string("\x00\x01\xff", 3));
  return writer;
}

fs::path scratchDirectory(const std::string& name) {
  const fs::path directory = fs::temp_directory_path() / ("n3dmm_archive_test_" + name);
  fs::remove_all(directory);
  fs::create_directories(directory);
  return directory;
}

TEST(Archive, RoundTripsEveryKindBitForBit) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> floats = {
      -0.0f, nan,  std::numeric_limits<float>::infinity(), std::numeric_limits<float>::denorm_min(),
      1.0f,  -3.5f};
  const std::vector<double> doubles = {-0.0, std::numeric_limits<double>::lowest(), 1e-310, 0.1};
  const std::vector<int32_t> int32s = {std::numeric_limits<int32_t>::min(), -1, 0,
                                       std::numeric_limits<int32_t>::max()};
  const std::vector<int64_t> int64s = {std::numeric_limits<int64_t>::min(),
                                       std::numeric_limits<int64_t>::max()};
  std::string allBytes;
  for (int b = 0; b < 256; ++b) allBytes += static_cast<char>(b);
  const std::string text = "Gesichter \xe2\x80\x94 line one\nline two = 2\n";

  ArchiveWriter writer;
  writer.addText("text", text);
  writer.addText("empty text", "");
  writer.addBytes("bytes", allBytes);
  writer.addFloats("floats", {3, 2}, floats);
  writer.addDoubles("doubles", {2, 1, 2}, doubles);
  writer.addInt32s("int32s", {4}, int32s);
  writer.addInt64s("scalar", {}, {42});
  writer.addInt64s("int64s", {2}, int64s);
  writer.addFloats("zero rows", {0, 5}, {});
  writer.addText("\xc3\xa9t\xc3\xa9/\xe2\x82\xac", "a UTF-8 name");

  const ArchiveReader reader = ArchiveReader::fromBytes(writer.toBytes(), "all.n3dmm");
  EXPECT_EQ(reader.sectionNames(),
            (std::vector<std::string>{"text", "empty text", "bytes", "floats", "doubles", "int32s", "scalar",
                                      "int64s", "zero rows", "\xc3\xa9t\xc3\xa9/\xe2\x82\xac"}));
  EXPECT_EQ(reader.text("text"), text);
  EXPECT_EQ(reader.text("empty text"), "");
  EXPECT_EQ(reader.bytes("bytes"), allBytes);
  EXPECT_TRUE(sameBits(reader.floats("floats", Shape{3, 2}), floats));
  EXPECT_TRUE(sameBits(reader.doubles("doubles", Shape{2, 1, 2}), doubles));
  EXPECT_EQ(reader.int32s("int32s"), int32s);
  EXPECT_EQ(reader.int64s("scalar", Shape{}), std::vector<int64_t>{42});
  EXPECT_EQ(reader.int64s("int64s"), int64s);
  EXPECT_TRUE(reader.floats("zero rows", Shape{0, 5}).empty());
  EXPECT_EQ(reader.shape("doubles"), (Shape{2, 1, 2}));
  EXPECT_EQ(reader.kind("int32s"), SectionKind::Int32);
  EXPECT_EQ(reader.text("\xc3\xa9t\xc3\xa9/\xe2\x82\xac"), "a UTF-8 name");
  EXPECT_TRUE(reader.has("floats"));
  EXPECT_FALSE(reader.has("float"));
}

TEST(Archive, TensorsKeepDtypeShapeAndBitsAndComeBackOwning) {
  torch::manual_seed(3);
  const torch::Tensor matrix = torch::randn({4, 6});
  const torch::Tensor transposed = matrix.t();  // not contiguous: stored in its logical order
  ASSERT_FALSE(transposed.is_contiguous());
  ArchiveWriter writer;
  writer.addTensor("f32", matrix);
  writer.addTensor("f32 transposed", transposed);
  writer.addTensor("f64", torch::arange(10, torch::kDouble).reshape({2, 5}) / 3.0);
  writer.addTensor("i32", torch::tensor({-5, 7, 9}, torch::kInt));
  writer.addTensor("i64", torch::tensor({int64_t{1} << 40, int64_t{-3}}, torch::kLong));
  writer.addTensor("grad", torch::ones({2}, torch::requires_grad()));
  writer.addTensor("scalar", torch::tensor(2.5f));
  EXPECT_THROW(writer.addTensor("bool", torch::ones({2}, torch::kBool)), std::invalid_argument);
  EXPECT_THROW(writer.addTensor("undefined", torch::Tensor()), std::invalid_argument);

  const ArchiveReader reader = ArchiveReader::fromBytes(writer.toBytes(), "t.n3dmm");
  const torch::Tensor f32 = reader.tensor("f32", Shape{4, 6});
  EXPECT_EQ(f32.scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::equal(f32, matrix));
  const torch::Tensor t = reader.tensor("f32 transposed");
  EXPECT_EQ(t.sizes().vec(), (std::vector<int64_t>{6, 4}));
  EXPECT_TRUE(torch::equal(t, transposed));
  EXPECT_EQ(reader.tensor("f64").scalar_type(), torch::kDouble);
  EXPECT_TRUE(torch::equal(reader.tensor("f64"), torch::arange(10, torch::kDouble).reshape({2, 5}) / 3.0));
  EXPECT_EQ(reader.tensor("i32").scalar_type(), torch::kInt);
  EXPECT_EQ(reader.int32s("i32"), (std::vector<int32_t>{-5, 7, 9}));
  EXPECT_EQ(reader.int64s("i64"), (std::vector<int64_t>{int64_t{1} << 40, -3}));
  EXPECT_FALSE(reader.tensor("grad").requires_grad());
  EXPECT_EQ(reader.tensor("scalar").dim(), 0);
  EXPECT_EQ(reader.tensor("scalar").item<float>(), 2.5f);

  // Each call is an independent copy: changing one does not change the next.
  torch::Tensor first = reader.tensor("f32");
  first.fill_(0);
  EXPECT_TRUE(torch::equal(reader.tensor("f32"), matrix));
}

TEST(Archive, LayoutIsTheDocumentedOne) {
  ArchiveWriter writer;
  writer.addFloats("a", {2}, {1.0f, 2.0f});
  const std::string file = writer.toBytes();
  // 40-byte header; section: 4 + 1 + 1 + 4 + 8 (one extent) + 8 = 26 bytes, padded to 32; then 8 data bytes.
  ASSERT_EQ(file.size(), 80u);
  EXPECT_EQ(file.substr(0, 8), std::string("N3DMM\x1a\n\0", 8));
  uint32_t version = 0, flags = 0;
  uint64_t count = 0, payloadSize = 0, checksum = 0;
  std::memcpy(&version, &file[8], 4);
  std::memcpy(&flags, &file[12], 4);
  std::memcpy(&count, &file[16], 8);
  std::memcpy(&payloadSize, &file[24], 8);
  std::memcpy(&checksum, &file[32], 8);
  EXPECT_EQ(version, 1u);
  EXPECT_EQ(flags, 0u);
  EXPECT_EQ(count, 1u);
  EXPECT_EQ(payloadSize, 40u);
  EXPECT_EQ(checksum, archiveChecksum(file.data() + 40, 40));
  EXPECT_EQ(file.substr(40, 26), sectionHeader("a", 2, {2}, 8, 0).substr(0, 26));
  EXPECT_EQ(file.substr(66, 6), std::string(6, '\0'));
  float data[2];
  std::memcpy(data, &file[72], 8);
  EXPECT_EQ(data[0], 1.0f);
  EXPECT_EQ(data[1], 2.0f);
}

TEST(Archive, ChecksumIsFnv1a64) {
  EXPECT_EQ(archiveChecksum("", 0), 0xcbf29ce484222325ull);
  EXPECT_EQ(archiveChecksum("a", 1), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(archiveChecksum("foobar", 6), 0x85944171f73967e8ull);
}

TEST(Archive, EveryBitFlipIsRefused) {
  const std::string file = smallArchive().toBytes();
  ASSERT_NO_THROW(ArchiveReader::fromBytes(file, "ok"));
  size_t refused = 0;
  for (size_t position = 0; position < file.size(); ++position) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string flipped = file;
      flipped[position] = static_cast<char>(flipped[position] ^ (1 << bit));
      EXPECT_THROW(ArchiveReader::fromBytes(flipped, "flipped"), std::runtime_error)
          << "byte " << position << " bit " << bit;
      ++refused;
    }
  }
  EXPECT_EQ(refused, file.size() * 8);
}

TEST(Archive, EveryTruncationIsRefusedAndSaysHowMuchIsMissing) {
  const std::string file = smallArchive().toBytes();
  for (size_t length = 0; length < file.size(); ++length) {
    EXPECT_THROW(ArchiveReader::fromBytes(file.substr(0, length), "cut"), std::runtime_error) << length;
  }
  EXPECT_EQ(errorOf(file.substr(0, file.size() - 10)),
            "m.n3dmm: truncated: the header declares a payload of " + std::to_string(file.size() - 40) +
                " bytes, the file has " + std::to_string(file.size() - 50) +
                " after the header (10 bytes missing)");
  EXPECT_EQ(errorOf(file.substr(0, 20)),
            "m.n3dmm: truncated: the header needs 40 bytes, the file has 20 (20 bytes missing)");
  EXPECT_EQ(errorOf(file.substr(0, 5)),
            "m.n3dmm: truncated: the header needs 40 bytes, the file has 5 (35 bytes missing)");
  EXPECT_NE(errorOf(file + "x").find("1 unexpected bytes after the declared payload"), std::string::npos);
}

TEST(Archive, ForeignEmptyNewerAndBadMagicFilesAreRefusedWithClearMessages) {
  const std::string png = std::string(N3DMM_ASSIMP_MODELS_DIR) + "/glTF/BoxTextured-glTF/CesiumLogoFlat.png";
  const std::string obj = std::string(N3DMM_ASSIMP_MODELS_DIR) + "/OBJ/box.obj";
  for (const std::string& path : {png, obj}) {
    try {
      ArchiveReader::open(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const std::runtime_error& error) {
      EXPECT_EQ(std::string(error.what()), path + ": not an n3dmm checkpoint (bad magic)");
    }
  }
  const fs::path directory = scratchDirectory("foreign");
  const fs::path empty = directory / "empty.n3dmm";
  writeFileAtomically(empty, [](std::ostream&) {});
  try {
    ArchiveReader::open(empty);
    ADD_FAILURE() << "an empty file was accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), empty.string() + ": empty file, not an n3dmm checkpoint");
  }
  EXPECT_THROW(ArchiveReader::open(directory / "missing.n3dmm"), std::runtime_error);
  try {
    ArchiveReader::open(directory);
    ADD_FAILURE() << "a directory was accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), directory.string() + ": not a regular file");
  }
  fs::remove_all(directory);

  std::string newer = smallArchive().toBytes();
  putAt(newer, 8, uint32_t{7});
  EXPECT_EQ(errorOf(newer), "m.n3dmm: written by a newer n3dmm (format version 7, this build reads up to 1)");
  std::string zero = smallArchive().toBytes();
  putAt(zero, 8, uint32_t{0});
  EXPECT_EQ(errorOf(zero), "m.n3dmm: invalid format version 0");
  std::string flags = smallArchive().toBytes();
  putAt(flags, 12, uint32_t{4});
  EXPECT_EQ(errorOf(flags), "m.n3dmm: unsupported flags 4 (this build knows none)");
  std::string magic = smallArchive().toBytes();
  magic[3] = 'X';
  EXPECT_EQ(errorOf(magic), "m.n3dmm: not an n3dmm checkpoint (bad magic)");
  std::string corrupt = smallArchive().toBytes();
  corrupt[corrupt.size() - 1] = static_cast<char>(corrupt.back() ^ 0x10);
  EXPECT_EQ(errorOf(corrupt), "m.n3dmm: checksum mismatch: the file is corrupt");
}

TEST(Archive, HugeDeclaredSizesInTinyFilesAreRefusedBeforeAllocating) {
  // A section count no payload of this size can hold.
  std::string manySections = fileWithPayload(std::string(64, '\0'), uint64_t{1} << 60);
  EXPECT_EQ(errorOf(manySections),
            "m.n3dmm: the header declares 1152921504606846976 sections, but a payload of 64 "
            "bytes holds at most 3");
  // A payload size far beyond the file.
  std::string hugePayload = smallArchive().toBytes();
  putAt(hugePayload, 24, ~uint64_t{0});
  EXPECT_NE(
      errorOf(hugePayload).find("truncated: the header declares a payload of 18446744073709551615 bytes"),
      std::string::npos);
  // A section whose byte count (and extent) would be exabytes.
  const uint64_t huge = uint64_t{1} << 61;
  EXPECT_EQ(errorOf(fileWithPayload(sectionHeader("big", 0, {huge}, huge, 0), 1)),
            "m.n3dmm: section 0 ('big'): the content needs 2305843009213693952 bytes but only 0 remain in "
            "the payload");
  // An array whose extents multiply past 64 bits while the byte count is small.
  std::string overflow = sectionHeader("over", 2, {huge, huge, 0}, 0, 0);
  EXPECT_EQ(errorOf(fileWithPayload(overflow, 1)),
            "m.n3dmm: section 0 ('over'): shape (2305843009213693952, 2305843009213693952, 0) is too large");
  // A huge name length and a huge rank.
  std::string longName;
  append(longName, uint32_t{0xffffffffu});
  longName.append(20, 'a');
  EXPECT_EQ(errorOf(fileWithPayload(longName, 1)),
            "m.n3dmm: section 0: name length 4294967295 is outside [1, 4096]");
  std::string highRank;
  append(highRank, uint32_t{1});
  highRank += "r";
  append(highRank, uint8_t{2});
  append(highRank, uint32_t{1u << 30});
  highRank.append(40, '\0');
  EXPECT_EQ(errorOf(fileWithPayload(highRank, 1)), "m.n3dmm: section 0 ('r'): rank 1073741824 exceeds 16");
}

TEST(Archive, MalformedSectionsAreRefused) {
  auto single = [](const std::string& name, uint8_t kind, const std::vector<uint64_t>& dims,
                   const std::string& data) {
    return fileWithPayload(sectionHeader(name, kind, dims, data.size(), 0) + data, 1);
  };
  EXPECT_NO_THROW(ArchiveReader::fromBytes(single("ok", 1, {3}, "abc"), "ok"));
  EXPECT_EQ(errorOf(single("k", 9, {3}, "abc")),
            "m.n3dmm: section 0 ('k'): unknown kind 9 (expected 0 to 5)");
  EXPECT_EQ(errorOf(single("t", 1, {4}, "abc")),
            "m.n3dmm: section 0 ('t'): text needs shape (3) for its 3 bytes, found (4)");
  EXPECT_EQ(errorOf(single("t", 1, {}, "abc")),
            "m.n3dmm: section 0 ('t'): text needs shape (3) for its 3 bytes, found ()");
  EXPECT_EQ(errorOf(single("f", 2, {3}, std::string(8, '\0'))),
            "m.n3dmm: section 0 ('f'): shape (3) of float32 array needs 12 bytes, found 8");
  EXPECT_EQ(errorOf(single("\xc3\x28", 1, {1}, "x")), "m.n3dmm: section 0: the name is not valid UTF-8");
  EXPECT_EQ(errorOf(single("\xed\xa0\x80", 1, {1}, "x")), "m.n3dmm: section 0: the name is not valid UTF-8");
  EXPECT_EQ(errorOf(single("\xc0\xaf", 1, {1}, "x")), "m.n3dmm: section 0: the name is not valid UTF-8");

  std::string badPadding = single("p", 1, {1}, "x");
  badPadding[40 + 4 + 1 + 1 + 4 + 8 + 8] = 1;  // the first padding byte after this 26-byte section header
  patchChecksum(badPadding);
  EXPECT_EQ(errorOf(badPadding), "m.n3dmm: section 0 ('p'): non-zero alignment padding");

  // The writer pads before each section's bytes only, so the next section starts right after them.
  const std::string first = sectionHeader("same", 1, {1}, 1, 0) + "x";
  const std::string twice = first + sectionHeader("same", 1, {1}, 1, first.size()) + "y";
  EXPECT_EQ(errorOf(fileWithPayload(twice, 2)), "m.n3dmm: section 1 ('same'): duplicate section name");
  EXPECT_EQ(errorOf(fileWithPayload(twice, 1)).find("m.n3dmm: "), 0u);
  EXPECT_NE(
      errorOf(fileWithPayload(twice, 1)).find("unexpected bytes after the last of the 1 declared sections"),
      std::string::npos);
  const std::string pair = first + sectionHeader("other", 1, {1}, 1, first.size()) + "y";
  ASSERT_NO_THROW(ArchiveReader::fromBytes(fileWithPayload(pair, 2), "pair"));
  EXPECT_EQ(errorOf(fileWithPayload(pair, 3)),
            "m.n3dmm: section 2: the name length needs 4 bytes but only 0 remain in the payload");
}

TEST(Archive, AccessorsNameTheSectionAndTheExpectation) {
  const ArchiveReader reader = ArchiveReader::fromBytes(smallArchive().toBytes(), "small.n3dmm");
  auto messageOf = [](const auto& call) {
    try {
      call();
    } catch (const std::runtime_error& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_EQ(messageOf([&] { reader.floats("nothing"); }), "small.n3dmm: missing section 'nothing'");
  EXPECT_EQ(messageOf([&] { reader.floats("data/indices"); }),
            "small.n3dmm: section 'data/indices': expected float32 array, found int32 array");
  EXPECT_EQ(messageOf([&] {
              reader.floats("data/values", Shape{2, 4});
            }),
            "small.n3dmm: section 'data/values': expected shape (2, 4), found (2, 3)");
  EXPECT_EQ(messageOf([&] { reader.floats("data/values", Shape{kAnyExtent}); }),
            "small.n3dmm: section 'data/values': expected shape (*), found (2, 3)");
  EXPECT_EQ(messageOf([&] { reader.tensor("info/description"); }),
            "small.n3dmm: section 'info/description': expected a numeric array, found text");
  EXPECT_EQ(messageOf([&] {
              reader.tensor("data/values", Shape{3, 2});
            }),
            "small.n3dmm: section 'data/values': expected shape (3, 2), found (2, 3)");
  EXPECT_EQ(messageOf([&] { reader.text("blob"); }),
            "small.n3dmm: section 'blob': expected text, found bytes");
  EXPECT_EQ(reader.floats("data/values", Shape{kAnyExtent, 3}).size(), 6u);
}

TEST(Archive, WriterRefusesBadNamesAndMismatchedShapes) {
  ArchiveWriter writer;
  writer.addText("name", "x");
  EXPECT_THROW(writer.addText("name", "y"), std::invalid_argument);
  EXPECT_THROW(writer.addText("", "y"), std::invalid_argument);
  EXPECT_THROW(writer.addText(std::string(4097, 'n'), "y"), std::invalid_argument);
  EXPECT_THROW(writer.addText("\xff", "y"), std::invalid_argument);
  EXPECT_THROW(writer.addFloats("f", {2, 2}, {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(writer.addInt32s("i", Shape(17, 1), {1}), std::invalid_argument);
  EXPECT_EQ(writer.sectionCount(), 1u);
  EXPECT_EQ(ArchiveReader::fromBytes(writer.toBytes(), "w").sectionNames(), std::vector<std::string>{"name"});
}

TEST(Archive, RandomMutationsWithAValidChecksumNeverCrash) {
  // What a fuzzer would do once it patches the checksum: mutations reach the section parser.
  const std::string file = smallArchive().toBytes();
  Random random(11);
  size_t accepted = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::string mutated = file;
    const int edits = 1 + static_cast<int>(random.below(4));
    for (int e = 0; e < edits; ++e) {
      const size_t at = kArchiveHeaderSize + random.below(mutated.size() - kArchiveHeaderSize);
      switch (random.below(3)) {
        case 0:
          mutated[at] = static_cast<char>(random.below(256));
          break;
        case 1:
          mutated[at] = static_cast<char>(0xff);
          break;
        default:
          mutated.erase(at, 1 + random.below(8));
          if (mutated.size() <= kArchiveHeaderSize) mutated.resize(kArchiveHeaderSize + 1, '\0');
          break;
      }
    }
    putAt(mutated, 24, static_cast<uint64_t>(mutated.size() - kArchiveHeaderSize));
    patchChecksum(mutated);
    try {
      const ArchiveReader reader = ArchiveReader::fromBytes(mutated, "fuzz");
      for (const std::string& name : reader.sectionNames()) {
        if (reader.kind(name) != SectionKind::Bytes && reader.kind(name) != SectionKind::Text)
          reader.tensor(name);
      }
      ++accepted;
    } catch (const std::runtime_error&) {
    }
  }
  // Byte edits inside data stay valid files; the rest are refused. Both must occur.
  EXPECT_GT(accepted, 0u);
  EXPECT_LT(accepted, 20000u);
}

TEST(Archive, SavesAtomicallyAndOpensFromDisk) {
  const fs::path directory = scratchDirectory("save");
  const fs::path path = directory / "small.n3dmm";
  smallArchive().save(path);
  const ArchiveReader reader = ArchiveReader::open(path);
  EXPECT_EQ(reader.sourceName(), path.string());
  EXPECT_EQ(reader.text("info/description"), "a small archive, 3 sections");
  EXPECT_EQ(readFileBytes(path), smallArchive().toBytes());
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(directory)) files += entry.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1u);
  fs::remove_all(directory);
}

}  // namespace
}  // namespace n3dmm
