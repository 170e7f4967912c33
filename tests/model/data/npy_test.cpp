#include "model/data/npy.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/core/atomic_file.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;

class NpyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    directory_ = fs::temp_directory_path() / ("n3dmm_npy_" + std::string(info->name()) + "_" +
                                              std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }

  fs::path writeBytes(const std::string& name, const std::string& bytes) {
    const fs::path path = directory_ / name;
    std::ofstream stream(path, std::ios::binary);
    stream.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
  }

  // Expects readNpy to throw with a message naming the file and containing every fragment.
  void expectRefused(const fs::path& path, const std::vector<std::string>& fragments) {
    try {
      readNpy(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const std::runtime_error& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(path.string()), std::string::npos) << message;
      for (const std::string& fragment : fragments) {
        EXPECT_NE(message.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << message;
      }
    }
  }

  fs::path directory_;
};

std::string littleEndianBytes(uint64_t value, size_t count) {
  std::string bytes;
  for (size_t i = 0; i < count; ++i) bytes += static_cast<char>((value >> (8 * i)) & 0xff);
  return bytes;
}

// An .npy file built byte by byte: magic, version, header length (2 bytes for 1.x, else 4), header
// padded with spaces and a newline to a 64-byte boundary, then the data.
std::string npyBytes(int major, int minor, const std::string& dictionary, const std::string& data) {
  const size_t lengthBytes = major == 1 ? 2 : 4;
  std::string header = dictionary;
  const size_t prefix = 8 + lengthBytes;
  while ((prefix + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string bytes = "\x93NUMPY";
  bytes += static_cast<char>(major);
  bytes += static_cast<char>(minor);
  bytes += littleEndianBytes(header.size(), lengthBytes);
  return bytes + header + data;
}

template <typename T>
std::string rawData(const std::vector<T>& values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

std::string dictionary(const std::string& descr, const std::string& shape,
                       const std::string& fortran = "False") {
  return "{'descr': '" + descr + "', 'fortran_order': " + fortran + ", 'shape': " + shape + ", }";
}

TEST_F(NpyTest, WriteThenReadRoundTripsShapesAndValues) {
  const std::vector<float> values = {0.0f, -1.5f, 3.25f, 1e-30f, 7e30f, -0.0f,
                                     1.0f, 2.0f,  3.0f,  4.0f,   5.0f,  6.0f};
  const std::vector<std::vector<size_t>> shapes = {{2, 2, 3}, {12}, {3, 4}, {1, 12, 1}};
  for (const auto& shape : shapes) {
    const fs::path path = directory_ / "roundtrip.npy";
    writeNpy(path, shape, values.data());
    const NpyArray array = readNpy(path);
    EXPECT_EQ(array.shape, shape);
    ASSERT_EQ(array.values.size(), values.size());
    for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(array.values[i], values[i]) << i;
  }
}

TEST_F(NpyTest, WritesScalarAndEmptyArrays) {
  const float scalar = 42.5f;
  writeNpy(directory_ / "scalar.npy", {}, &scalar);
  NpyArray array = readNpy(directory_ / "scalar.npy");
  EXPECT_TRUE(array.shape.empty());
  ASSERT_EQ(array.values.size(), 1u);
  EXPECT_EQ(array.values[0], 42.5f);

  writeNpy(directory_ / "empty.npy", {0, 5, 3}, nullptr);
  array = readNpy(directory_ / "empty.npy");
  EXPECT_EQ(array.shape, (std::vector<size_t>{0, 5, 3}));
  EXPECT_TRUE(array.values.empty());
}

TEST_F(NpyTest, WrittenFileIsAVersion1HeaderAlignedTo64Bytes) {
  const std::vector<float> values = {1.0f, 2.0f, 3.0f};
  writeNpy(directory_ / "a.npy", {1, 3}, values.data());
  const std::string bytes = readFileBytes(directory_ / "a.npy");
  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(bytes[6], 1);
  EXPECT_EQ(bytes[7], 0);
  const size_t headerLength = static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9])
                                                                         << 8;
  EXPECT_EQ((10 + headerLength) % 64, 0u);
  ASSERT_EQ(bytes.size(), 10 + headerLength + 12);
  const std::string header = bytes.substr(10, headerLength);
  EXPECT_EQ(header.back(), '\n');
  EXPECT_NE(header.find("'descr': '<f4'"), std::string::npos) << header;
  EXPECT_NE(header.find("'fortran_order': False"), std::string::npos) << header;
  EXPECT_NE(header.find("'shape': (1, 3)"), std::string::npos) << header;
  float stored[3];
  std::memcpy(stored, bytes.data() + 10 + headerLength, sizeof(stored));
  EXPECT_EQ(stored[2], 3.0f);
}

TEST_F(NpyTest, WriteDoesNotLeaveTemporaryFiles) {
  const std::vector<float> values(6, 1.0f);
  writeNpy(directory_ / "a.npy", {2, 3}, values.data());
  writeNpy(directory_ / "a.npy", {3, 2}, values.data());
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(directory_)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "a.npy");
  }
  EXPECT_EQ(files, 1u);
  EXPECT_EQ(readNpy(directory_ / "a.npy").shape, (std::vector<size_t>{3, 2}));
}

TEST_F(NpyTest, ReadsFloat32AndFloat64InAllThreeVersions) {
  const std::vector<double> doubles = {1.0, -2.5, 0.1, 1e300, 3.0, 1e-3};
  const std::vector<float> floats = {1.0f, -2.5f, 0.1f, 1e30f, 3.0f, 1e-3f};
  for (int major = 1; major <= 3; ++major) {
    SCOPED_TRACE("version " + std::to_string(major));
    const fs::path f4 =
        writeBytes("f4.npy", npyBytes(major, 0, dictionary("<f4", "(2, 3)"), rawData(floats)));
    NpyArray array = readNpy(f4);
    EXPECT_EQ(array.shape, (std::vector<size_t>{2, 3}));
    EXPECT_EQ(array.values, floats);

    const fs::path f8 =
        writeBytes("f8.npy", npyBytes(major, 0, dictionary("<f8", "(3, 2)"), rawData(doubles)));
    array = readNpy(f8);
    EXPECT_EQ(array.shape, (std::vector<size_t>{3, 2}));
    ASSERT_EQ(array.values.size(), doubles.size());
    for (size_t i = 0; i < doubles.size(); ++i)
      EXPECT_EQ(array.values[i], static_cast<float>(doubles[i])) << i;
  }
}

TEST_F(NpyTest, ConvertsLargeFloat64ArraysAcrossBlockBoundaries) {
  // More than one conversion block (65536 values), with a partial last block.
  std::vector<double> doubles(200003);
  for (size_t i = 0; i < doubles.size(); ++i) doubles[i] = static_cast<double>(i) * 0.5 - 7.0;
  const fs::path path =
      writeBytes("big.npy", npyBytes(1, 0, dictionary("<f8", "(200003,)"), rawData(doubles)));
  const NpyArray array = readNpy(path);
  ASSERT_EQ(array.values.size(), doubles.size());
  for (size_t i = 0; i < doubles.size(); ++i) ASSERT_EQ(array.values[i], static_cast<float>(doubles[i])) << i;
}

TEST_F(NpyTest, Version3AcceptsUtf8InTheHeader) {
  // Version 3.0 differs from 2.0 only in allowing utf8 in the header: an unknown utf8 key is reported intact.
  const std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (1,), '\xc3\xa9t\xc3\xa9': 1}";
  expectRefused(writeBytes("utf8.npy", npyBytes(3, 0, dict, rawData(std::vector<float>{1.0f}))),
                {"unexpected key '\xc3\xa9t\xc3\xa9'"});
  const fs::path good =
      writeBytes("good.npy", npyBytes(3, 0, dictionary("<f4", "(1,)"), rawData(std::vector<float>{2.0f})));
  EXPECT_EQ(readNpy(good).values, std::vector<float>{2.0f});
}

TEST_F(NpyTest, ParsesShapeAndDictionaryVariants) {
  struct Case {
    std::string dictionary;
    std::vector<size_t> shape;
  };
  const std::vector<Case> cases = {
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (5,), }", {5}},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (), }", {}},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (1, 5), }", {1, 5}},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (1, 5,), }", {1, 5}},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': ( 1 ,  5 , )}", {1, 5}},
      {"{'shape': (5, 1), 'fortran_order': False, 'descr': '<f4'}", {5, 1}},
      {"{'fortran_order': False, 'shape': (5,), 'descr': '<f4',}", {5}},
      {"{\"descr\": \"<f4\", \"fortran_order\": False, \"shape\": (5,)}", {5}},
      {"  {  'descr' : '<f4' ,'fortran_order':False,'shape':(5,)  }  ", {5}},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (1, 1, 1, 5), }", {1, 1, 1, 5}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.dictionary);
    size_t count = 1;
    for (size_t d : c.shape) count *= d;
    std::vector<float> values(count);
    for (size_t i = 0; i < count; ++i) values[i] = static_cast<float>(i) + 0.5f;
    const fs::path path = writeBytes("variant.npy", npyBytes(1, 0, c.dictionary, rawData(values)));
    const NpyArray array = readNpy(path);
    EXPECT_EQ(array.shape, c.shape);
    EXPECT_EQ(array.values, values);
  }
}

TEST_F(NpyTest, ReadsEmptyArray) {
  const fs::path path = writeBytes("empty.npy", npyBytes(1, 0, dictionary("<f8", "(0, 3)"), ""));
  const NpyArray array = readNpy(path);
  EXPECT_EQ(array.shape, (std::vector<size_t>{0, 3}));
  EXPECT_TRUE(array.values.empty());
}

TEST_F(NpyTest, RefusesFortranOrder) {
  const std::string data = rawData(std::vector<float>(6, 1.0f));
  expectRefused(writeBytes("f.npy", npyBytes(1, 0, dictionary("<f4", "(2, 3)", "True"), data)),
                {"fortran_order is True", "C-order"});
}

TEST_F(NpyTest, RefusesBigEndianByName) {
  expectRefused(writeBytes("b4.npy", npyBytes(1, 0, dictionary(">f4", "(2,)"), std::string(8, '\0'))),
                {"'>f4'", "big-endian"});
  expectRefused(writeBytes("b8.npy", npyBytes(2, 0, dictionary(">f8", "(2,)"), std::string(16, '\0'))),
                {"'>f8'", "big-endian"});
}

TEST_F(NpyTest, RefusesOtherDtypesByName) {
  for (const std::string descr : {"<i4", "<f2", "|u1", "|f4", "=f4", "<c8", "|b1", "<U3"}) {
    SCOPED_TRACE(descr);
    expectRefused(writeBytes("d.npy", npyBytes(1, 0, dictionary(descr, "(2,)"), std::string(8, '\0'))),
                  {"unsupported dtype '" + descr + "'", "'<f4' or '<f8'"});
  }
  // A structured dtype is a list, not a string.
  expectRefused(
      writeBytes("s.npy", npyBytes(1, 0, "{'descr': [('x', '<f4')], 'fortran_order': False, 'shape': (2,)}",
                                   std::string(8, '\0'))),
      {"malformed npy header", "expected a quoted string"});
}

TEST_F(NpyTest, RefusesTruncatedAndOverlongData) {
  const std::string dict = dictionary("<f4", "(2, 3)");
  expectRefused(writeBytes("short.npy", npyBytes(1, 0, dict, std::string(23, '\0'))),
                {"truncated data", "needs 24 bytes", "has 23"});
  expectRefused(writeBytes("none.npy", npyBytes(1, 0, dict, "")), {"truncated data", "has 0"});
  expectRefused(writeBytes("long.npy", npyBytes(1, 0, dict, std::string(25, '\0'))), {"1 unexpected bytes"});
  expectRefused(writeBytes("long8.npy", npyBytes(2, 0, dictionary("<f8", "(2,)"), std::string(24, '\0'))),
                {"8 unexpected bytes"});
}

TEST_F(NpyTest, RefusesTruncatedHeader) {
  const std::string full = npyBytes(1, 0, dictionary("<f4", "(2,)"), std::string(8, '\0'));
  expectRefused(writeBytes("h0.npy", full.substr(0, 3)), {"magic"});
  expectRefused(writeBytes("h1.npy", full.substr(0, 7)), {"truncated", "version"});
  expectRefused(writeBytes("h2.npy", full.substr(0, 9)), {"truncated", "header length"});
  expectRefused(writeBytes("h3.npy", full.substr(0, 40)),
                {"truncated npy header", "declares 118 header bytes", "has only 30"});
  const std::string v2 = npyBytes(2, 0, dictionary("<f4", "(2,)"), std::string(8, '\0'));
  expectRefused(writeBytes("h4.npy", v2.substr(0, 11)), {"truncated", "header length"});
  // A version 2.0 header length of 4 GB in a tiny file must be refused before it is allocated.
  std::string huge = "\x93NUMPY";
  huge += '\x02';
  huge += '\0';
  huge += littleEndianBytes(0xfffffff0u, 4);
  huge += "{'descr': '<f4'";
  expectRefused(writeBytes("h5.npy", huge), {"truncated npy header", "4294967280"});
  expectRefused(writeBytes("empty.npy", ""), {"magic"});
}

TEST_F(NpyTest, RefusesBadMagicAndUnknownVersions) {
  std::string bytes = npyBytes(1, 0, dictionary("<f4", "(2,)"), std::string(8, '\0'));
  std::string bad = bytes;
  bad[0] = 'X';
  expectRefused(writeBytes("magic.npy", bad), {"not an npy file"});
  bad = bytes;
  bad[3] = 'n';
  expectRefused(writeBytes("magic2.npy", bad), {"not an npy file"});
  expectRefused(writeBytes("text.npy", "hello, this is not an npy file at all"), {"not an npy file"});
  for (const auto& version : std::vector<std::pair<int, int>>{{4, 0}, {0, 0}, {1, 1}, {2, 5}, {255, 0}}) {
    bad = bytes;
    bad[6] = static_cast<char>(version.first);
    bad[7] = static_cast<char>(version.second);
    const std::string text = std::to_string(version.first) + "." + std::to_string(version.second);
    expectRefused(writeBytes("v.npy", bad), {"unsupported npy format version " + text, "1.0, 2.0 or 3.0"});
  }
}

TEST_F(NpyTest, RefusesAbsurdShapes) {
  // Product overflows 64 bits.
  expectRefused(writeBytes("o1.npy", npyBytes(1, 0, dictionary("<f4", "(4294967296, 4294967296)"), "")),
                {"overflows"});
  expectRefused(writeBytes("o2.npy", npyBytes(1, 0, dictionary("<f8", "(2305843009213693952,)"), "")),
                {"overflows"});
  // A single dimension beyond 64 bits.
  expectRefused(writeBytes("o3.npy", npyBytes(1, 0, dictionary("<f4", "(99999999999999999999999,)"), "")),
                {"dimension overflows"});
  // Fits in 64 bits but is far larger than the file: refused before allocating.
  expectRefused(
      writeBytes("big.npy", npyBytes(1, 0, dictionary("<f4", "(100000, 100000, 3)"), std::string(64, '\0'))),
      {"truncated data", "needs 120000000000 bytes", "has 64"});
}

TEST_F(NpyTest, RefusesMalformedDictionaries) {
  struct Case {
    std::string dictionary;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {"{'descr': '<f4', 'fortran_order': False}", "missing key 'shape'"},
      {"{'descr': '<f4', 'shape': (2,)}", "missing key 'fortran_order'"},
      {"{'fortran_order': False, 'shape': (2,)}", "missing key 'descr'"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (2,), 'extra': 1}", "unexpected key 'extra'"},
      {"{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (2,)}", "duplicate key 'descr'"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (2,), 'shape': (2,)}", "duplicate key 'shape'"},
      {"{'descr': '<f4', 'fortran_order': 0, 'shape': (2,)}", "expected True or False"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (2)}", "is not a tuple"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (-2,)}", "non-negative integer"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (2.0,)}", "expected ',' or ')'"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (2,,)}", "non-negative integer"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': [2]}", "expected '('"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (2,)", "expected ',' or '}'"},
      {"{'descr': '<f4' 'fortran_order': False, 'shape': (2,)}", "expected ',' or '}'"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (2,)} junk", "unexpected text after"},
      {"{'descr: '<f4', 'fortran_order': False, 'shape': (2,)}", "expected ':'"},
      {"{'descr': '<f4, 'fortran_order': False, 'shape': (2,)}", "expected ',' or '}'"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (2,), 'x", "unterminated string"},
      {"'descr': '<f4', 'fortran_order': False, 'shape': (2,)", "expected '{'"},
      {"", "expected '{'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.dictionary);
    expectRefused(writeBytes("m.npy", npyBytes(1, 0, c.dictionary, std::string(8, '\0'))),
                  {"malformed npy header", c.fragment});
  }
}

TEST_F(NpyTest, RefusesMissingFilesAndDirectories) {
  expectRefused(directory_ / "absent.npy", {"no such file"});
  fs::create_directories(directory_ / "folder.npy");
  expectRefused(directory_ / "folder.npy", {"not a regular file"});
}

TEST_F(NpyTest, WriteRefusesUnwritableDirectoryAndMissingValues) {
  const std::vector<float> values(3, 1.0f);
  EXPECT_THROW(writeNpy(directory_ / "no" / "such" / "dir.npy", {3}, values.data()), std::runtime_error);
  EXPECT_THROW(writeNpy(directory_ / "null.npy", {3}, nullptr), std::runtime_error);
  EXPECT_FALSE(fs::exists(directory_ / "null.npy"));
}

}  // namespace
}  // namespace n3dmm
