// Tests of the .npy/.npz reader and writer: round trips of every dtype, hand-crafted
// Fortran-order, big-endian and version 2.0/3.0 arrays inside a hand-made stored zip, a
// deflated member, and each error message.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "humanfit/core/error.h"
#include "humanfit/core/npz.h"
#include "test_support/byte_builder.h"
#include "test_support/error_message.h"
#include "test_support/file_contents.h"
#include "test_support/peak_memory.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;
using Type = NpyArray::Type;
using testing::bytesOf;
using testing::errorMessage;
using testing::readFileBytes;
using testing::TemporaryDirectory;
using testing::writeFileBytes;

NpyArray numericArray(Type type, std::vector<std::size_t> shape, std::vector<double> numbers) {
  NpyArray array;
  array.type = type;
  array.shape = std::move(shape);
  array.numbers = std::move(numbers);
  return array;
}

NpyArray stringArray(Type type, std::vector<std::size_t> shape, std::vector<std::string> strings) {
  NpyArray array;
  array.type = type;
  array.shape = std::move(shape);
  array.strings = std::move(strings);
  return array;
}

// ---- hand-made .npy and .zip bytes ---------------------------------------------------

// An .npy file with the given header dict (padded like numpy's) and raw data.
std::string craftNpy(const std::string& dict, const std::string& data, int major = 1) {
  const std::size_t preamble = major == 1 ? 10 : 12;
  std::string header = dict;
  const std::size_t total = (preamble + header.size() + 1 + 63) / 64 * 64;
  header.append(total - preamble - header.size() - 1, ' ');
  header += '\n';
  std::string bytes = "\x93NUMPY";
  bytes += static_cast<char>(major);
  bytes += '\0';
  for (int b = 0; b < (major == 1 ? 2 : 4); ++b) bytes += static_cast<char>((header.size() >> (8 * b)) & 0xFF);
  return bytes + header + data;
}

std::uint32_t crc32Of(const std::string& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char byte : bytes) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void appendLittle(std::string& bytes, std::uint32_t value, int count) {
  for (int b = 0; b < count; ++b) bytes += static_cast<char>((value >> (8 * b)) & 0xFF);
}

// A zip archive with every member stored (method 0), written byte by byte from the
// PKWARE APPNOTE layout, independent of the writer under test.
std::string craftStoredZip(const std::vector<std::pair<std::string, std::string>>& members) {
  std::string local_part;
  std::string central_part;
  for (const auto& [name, content] : members) {
    const std::uint32_t offset = static_cast<std::uint32_t>(local_part.size());
    const std::uint32_t crc = crc32Of(content);
    const auto size = static_cast<std::uint32_t>(content.size());
    local_part += "PK\x03\x04";
    appendLittle(local_part, 20, 2);  // version needed
    appendLittle(local_part, 0, 2);   // flags
    appendLittle(local_part, 0, 2);   // method: stored
    appendLittle(local_part, 0, 4);   // time, date
    appendLittle(local_part, crc, 4);
    appendLittle(local_part, size, 4);
    appendLittle(local_part, size, 4);
    appendLittle(local_part, static_cast<std::uint32_t>(name.size()), 2);
    appendLittle(local_part, 0, 2);  // extra length
    local_part += name + content;

    central_part += "PK\x01\x02";
    appendLittle(central_part, 20, 2);  // version made by
    appendLittle(central_part, 20, 2);  // version needed
    appendLittle(central_part, 0, 2);
    appendLittle(central_part, 0, 2);
    appendLittle(central_part, 0, 4);
    appendLittle(central_part, crc, 4);
    appendLittle(central_part, size, 4);
    appendLittle(central_part, size, 4);
    appendLittle(central_part, static_cast<std::uint32_t>(name.size()), 2);
    appendLittle(central_part, 0, 2);  // extra
    appendLittle(central_part, 0, 2);  // comment
    appendLittle(central_part, 0, 2);  // disk
    appendLittle(central_part, 0, 2);  // internal attributes
    appendLittle(central_part, 0, 4);  // external attributes
    appendLittle(central_part, offset, 4);
    central_part += name;
  }
  std::string end = "PK\x05\x06";
  appendLittle(end, 0, 4);
  appendLittle(end, static_cast<std::uint32_t>(members.size()), 2);
  appendLittle(end, static_cast<std::uint32_t>(members.size()), 2);
  appendLittle(end, static_cast<std::uint32_t>(central_part.size()), 4);
  appendLittle(end, static_cast<std::uint32_t>(local_part.size()), 4);
  appendLittle(end, 0, 2);
  return local_part + central_part + end;
}

// ---- round trips ---------------------------------------------------------------------

std::map<std::string, NpyArray> everyNumericDtype() {
  const double two53 = 9007199254740992.0;
  std::map<std::string, NpyArray> arrays;
  arrays["bool"] = numericArray(Type::Bool, {2, 2}, {0, 1, 1, 0});
  arrays["int8"] = numericArray(Type::Int8, {3}, {-128, 127, 0});
  arrays["int16"] = numericArray(Type::Int16, {3}, {-32768, 32767, -1});
  arrays["int32"] = numericArray(Type::Int32, {3}, {-2147483648.0, 2147483647.0, 7});
  arrays["int64"] = numericArray(Type::Int64, {4}, {-two53, two53, -1, 0});
  arrays["uint8"] = numericArray(Type::UInt8, {3}, {0, 255, 17});
  arrays["uint16"] = numericArray(Type::UInt16, {2}, {0, 65535});
  arrays["uint32"] = numericArray(Type::UInt32, {2}, {0, 4294967295.0});
  arrays["uint64"] = numericArray(Type::UInt64, {2}, {0, two53});
  arrays["float32"] = numericArray(Type::Float32, {2, 3}, {1.5, -0.25, 3.0e38, 1.0e-40, 0, -7});
  arrays["float64"] =
      numericArray(Type::Float64, {2, 2, 2},
                   {M_PI, -1e-300, 1e300, std::numeric_limits<double>::infinity(), -0.0, 1.0 / 3.0, 5e-324, 42});
  arrays["scalar"] = numericArray(Type::Float64, {}, {2.5});
  arrays["empty"] = numericArray(Type::Int32, {5, 0}, {});
  return arrays;
}

void expectSameArrays(const std::map<std::string, NpyArray>& expected, const std::map<std::string, NpyArray>& actual) {
  ASSERT_EQ(actual.size(), expected.size());
  for (const auto& [name, array] : expected) {
    SCOPED_TRACE(name);
    ASSERT_EQ(actual.count(name), 1u);
    const NpyArray& read = actual.at(name);
    EXPECT_EQ(read.type, array.type);
    EXPECT_EQ(read.shape, array.shape);
    EXPECT_EQ(read.strings, array.strings);
    ASSERT_EQ(read.numbers.size(), array.numbers.size());
    for (std::size_t i = 0; i < array.numbers.size(); ++i) {
      // float32 values round to float; everything else is exact.
      const double want =
          array.type == Type::Float32 ? static_cast<double>(static_cast<float>(array.numbers[i])) : array.numbers[i];
      EXPECT_EQ(read.numbers[i], want) << "element " << i;
      EXPECT_EQ(std::signbit(read.numbers[i]), std::signbit(want)) << "element " << i;
    }
  }
}

TEST(Npz, EveryNumericDtypeRoundTripsDeflatedAndStored) {
  TemporaryDirectory folder;
  const auto arrays = everyNumericDtype();
  for (bool compress : {true, false}) {
    SCOPED_TRACE(compress ? "deflated" : "stored");
    const std::string path = folder.file(compress ? "deflated.npz" : "stored.npz");
    writeNpz(path, arrays, compress);
    expectSameArrays(arrays, readNpz(path));
  }
}

TEST(Npz, NanRoundTrips) {
  TemporaryDirectory folder;
  writeNpz(folder.file("nan.npz"), {{"x", numericArray(Type::Float64, {1}, {std::nan("")})}});
  EXPECT_TRUE(std::isnan(readNpz(folder.file("nan.npz")).at("x").numbers[0]));
}

TEST(Npz, MembersAreDeflatedOrStoredAsAsked) {
  TemporaryDirectory folder;
  std::map<std::string, NpyArray> arrays;
  arrays["zeros"] = numericArray(Type::Float64, {1000}, std::vector<double>(1000, 0.0));
  writeNpz(folder.file("deflated.npz"), arrays, true);
  writeNpz(folder.file("stored.npz"), arrays, false);
  // Byte 8 of the first local file header is the compression method (0 stored, 8 deflate).
  const std::string deflated = readFileBytes(folder.file("deflated.npz"));
  const std::string stored = readFileBytes(folder.file("stored.npz"));
  ASSERT_GT(deflated.size(), 10u);
  ASSERT_GT(stored.size(), 10u);
  EXPECT_EQ(deflated.substr(0, 4), "PK\x03\x04");
  EXPECT_EQ(deflated[8], 8);
  EXPECT_EQ(stored[8], 0);
  EXPECT_LT(deflated.size(), 1000u);
  EXPECT_GT(stored.size(), 8000u);
}

TEST(Npz, UnicodeAndBytesRoundTrip) {
  TemporaryDirectory folder;
  std::map<std::string, NpyArray> arrays;
  arrays["names"] = stringArray(Type::Unicode, {5},
                                {"pelvis",
                                 "\xc3\xbc"
                                 "n"
                                 "\xc3\xaf"
                                 "c"
                                 "\xc3\xb6"
                                 "d"
                                 "\xc3\xa9",
                                 "\xe6\x97\xa5\xe6\x9c\xac", "\xf0\x9f\x98\x80 smile", ""});
  arrays["labels"] = stringArray(Type::Bytes, {2, 2}, {"ab", "", "xyz", "q"});
  const std::string path = folder.file("strings.npz");
  writeNpz(path, arrays);
  const auto read = readNpz(path);
  expectSameArrays(arrays, read);
  EXPECT_EQ(read.at("names").string_length, 7u);  // "😀 smile" is 7 code points
  EXPECT_EQ(read.at("labels").string_length, 3u);
}

TEST(Npz, EmptyArchiveRoundTrips) {
  TemporaryDirectory folder;
  writeNpz(folder.file("empty.npz"), {});
  EXPECT_TRUE(readNpz(folder.file("empty.npz")).empty());
}

TEST(Npz, WriteReplacesAnExistingFileAndLeavesNoTemporary) {
  TemporaryDirectory folder;
  const std::string path = folder.file("model.npz");
  writeNpz(path, {{"a", numericArray(Type::Int32, {1}, {1})}});
  writeNpz(path, {{"b", numericArray(Type::Int32, {1}, {2})}});
  const auto read = readNpz(path);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read.at("b").numbers, std::vector<double>{2});
  EXPECT_EQ(folder.fileNames(), std::vector<std::string>{"model.npz"});
}

// ---- hand-crafted arrays -------------------------------------------------------------

TEST(Npz, ReadsFortranOrderArraysInCOrder) {
  TemporaryDirectory folder;
  // a[i][j] = 10 i + j for shape (2, 3), stored column-major.
  const std::string matrix =
      craftNpy("{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3), }", bytesOf<double>({0, 10, 1, 11, 2, 12}));
  // b[i][j][k] = 100 i + 10 j + k for shape (2, 3, 2), first index fastest.
  std::vector<std::int32_t> fortran;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 2; ++i) fortran.push_back(100 * i + 10 * j + k);
  const std::string cube = craftNpy("{'descr': '<i4', 'fortran_order': True, 'shape': (2, 3, 2), }", bytesOf(fortran));
  const std::string path = folder.file("fortran.npz");
  writeFileBytes(path, craftStoredZip({{"matrix.npy", matrix}, {"cube.npy", cube}}));

  const auto read = readNpz(path);
  EXPECT_EQ(read.at("matrix").shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(read.at("matrix").numbers, (std::vector<double>{0, 1, 2, 10, 11, 12}));
  std::vector<double> c_order;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k) c_order.push_back(100 * i + 10 * j + k);
  EXPECT_EQ(read.at("cube").type, Type::Int32);
  EXPECT_EQ(read.at("cube").numbers, c_order);
}

TEST(Npz, ReadsBigEndianArrays) {
  TemporaryDirectory folder;
  const std::string integers = craftNpy("{'descr': '>i4', 'fortran_order': False, 'shape': (3,), }",
                                        bytesOf<std::int32_t>({1, -2, 70000}, true));
  const std::string doubles =
      craftNpy("{'descr': '>f8', 'fortran_order': False, 'shape': (2,), }", bytesOf<double>({M_PI, -0.5}, true));
  const std::string unsigned64 = craftNpy("{'descr': '>u8', 'fortran_order': False, 'shape': (1,), }",
                                          bytesOf<std::uint64_t>({4294967295ull}, true));
  const std::string text = craftNpy("{'descr': '>U2', 'fortran_order': False, 'shape': (2,), }",
                                    bytesOf<std::uint32_t>({'h', 'i', 0x263A, 0}, true));
  const std::string path = folder.file("big.npz");
  writeFileBytes(
      path,
      craftStoredZip(
          {{"integers.npy", integers}, {"doubles.npy", doubles}, {"unsigned64.npy", unsigned64}, {"text.npy", text}}));
  const auto read = readNpz(path);
  EXPECT_EQ(read.at("integers").numbers, (std::vector<double>{1, -2, 70000}));
  EXPECT_EQ(read.at("doubles").numbers, (std::vector<double>{M_PI, -0.5}));
  EXPECT_EQ(read.at("unsigned64").numbers, (std::vector<double>{4294967295.0}));
  EXPECT_EQ(read.at("text").strings, (std::vector<std::string>{"hi", "\xe2\x98\xba"}));
}

TEST(Npz, ReadsFormatVersions2And3AndPython2Headers) {
  const std::string data = bytesOf<std::int64_t>({-1, 5});
  for (int major : {2, 3}) {
    const NpyArray array =
        decodeNpy(craftNpy("{'descr': '<i8', 'fortran_order': False, 'shape': (2,), }", data, major), "v");
    EXPECT_EQ(array.numbers, (std::vector<double>{-1, 5}));
  }
  // Python 2's numpy wrote long integers as 2L and keys in any order.
  const NpyArray legacy = decodeNpy(craftNpy("{'shape': (1L, 2L), 'fortran_order': False, 'descr': '<i8'}", data), "v");
  EXPECT_EQ(legacy.shape, (std::vector<std::size_t>{1, 2}));
  const NpyArray boolean = decodeNpy(
      craftNpy("{'descr': '|b1', 'fortran_order': False, 'shape': (3,), }", std::string("\x00\x01\x02", 3)), "v");
  EXPECT_EQ(boolean.numbers, (std::vector<double>{0, 1, 1}));
}

TEST(Npz, SkipsMembersThatAreNotArrays) {
  TemporaryDirectory folder;
  const std::string path = folder.file("mixed.npz");
  writeFileBytes(path, craftStoredZip({{"readme.txt", "hello"},
                                       {"a.npy", craftNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (), }",
                                                          bytesOf<double>({3.0}))}}));
  const auto read = readNpz(path);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read.at("a").numbers, std::vector<double>{3.0});
  EXPECT_TRUE(read.at("a").shape.empty());
}

// ---- errors --------------------------------------------------------------------------

TEST(NpzErrors, MissingFile) {
  TemporaryDirectory folder;
  const std::string path = folder.file("absent.npz");
  const std::string message = errorMessage([&] { readNpz(path); });
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("No such file"));
}

TEST(NpzErrors, NotAZip) {
  TemporaryDirectory folder;
  const std::string path = folder.file("text.npz");
  writeFileBytes(path, "this is a text file, not a zip archive at all, but it is long enough");
  const std::string message = errorMessage([&] { readNpz(path); });
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("not a zip archive"));
  writeFileBytes(path, "");
  EXPECT_THAT(errorMessage([&] { readNpz(path); }), HasSubstr("is empty, not a zip archive"));
}

TEST(NpzErrors, BadMagic) {
  TemporaryDirectory folder;
  const std::string path = folder.file("magic.npz");
  writeFileBytes(path, craftStoredZip({{"weights.npy", "PK this is no npy data"}}));
  const std::string message = errorMessage([&] { readNpz(path); });
  EXPECT_THAT(message, HasSubstr(path + ": member 'weights'"));
  EXPECT_THAT(message, HasSubstr("bad magic"));
}

TEST(NpzErrors, UnsupportedDtypeIsNamed) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"<c16", "complex"}, {"|O", "Python objects"}, {"<f2", "float16"}, {"<M8[ns]", "'<M8[ns]'"}};
  for (const auto& [dtype, detail] : cases) {
    const std::string descr = dtype;  // a lambda may not capture a structured binding before C++20
    SCOPED_TRACE(descr);
    const std::string message = errorMessage([&] {
      decodeNpy(craftNpy("{'descr': '" + descr + "', 'fortran_order': False, 'shape': (1,), }", std::string(16, '\0')),
                "model.npz: member 'x'");
    });
    EXPECT_THAT(message, HasSubstr("model.npz: member 'x': unsupported dtype '" + descr + "'"));
    EXPECT_THAT(message, HasSubstr(detail));
  }
  const std::string structured = errorMessage([&] {
    decodeNpy(craftNpy("{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (1,), }", std::string(8, '\0')),
              "m");
  });
  EXPECT_THAT(structured, HasSubstr("structured dtype"));
}

TEST(NpzErrors, DataLengthDisagreesWithHeader) {
  TemporaryDirectory folder;
  const std::string path = folder.file("short.npz");
  writeFileBytes(
      path,
      craftStoredZip({{"shapedirs.npy", craftNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (6890, 3, 10), }",
                                                 std::string(1000, '\0'))}}));
  EXPECT_EQ(errorMessage([&] { readNpz(path); }),
            path +
                ": member 'shapedirs': header says 6890x3x10 float64 = 1653600 bytes but the "
                "member has 1000 bytes");
}

// Shapes and dtypes whose element count the data cannot bound: refused before anything is
// allocated (a wrapped element count would otherwise match the data's length).
TEST(NpzErrors, ElementCountsTheDataCannotBoundAreRefused) {
  EXPECT_THAT(errorMessage([&] {
                decodeNpy(
                    craftNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296, 3), }", ""),
                    "m");
              }),
              HasSubstr("m: the npy header's shape 4294967296x4294967296x3 has more elements than"));
  EXPECT_THAT(errorMessage([&] {
                decodeNpy(craftNpy("{'descr': '<U4611686018427387904', 'fortran_order': False, 'shape': (1,), }", ""),
                          "m");
              }),
              HasSubstr("unsupported dtype '<U4611686018427387904' (an item size of 4611686018427387904)"));
  EXPECT_THAT(errorMessage([&] {
                decodeNpy(craftNpy("{'descr': '|S0', 'fortran_order': False, 'shape': (1000000000000,), }", ""), "m");
              }),
              HasSubstr("unsupported dtype '|S0' (strings of no characters) for 1000000000000 elements"));
  // An empty array of any shape is fine.
  EXPECT_EQ(
      decodeNpy(craftNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 0, 4294967296), }", ""), "m")
          .size(),
      0u);
}

// A one-member zip archive whose member "a.npy" is deflated (one stored deflate block of
// `data`) and whose headers declare `declared_size` uncompressed bytes.
std::string zipDeclaring(const std::string& data, std::uint32_t declared_size) {
  testing::ByteBuilder deflated(false);
  deflated.put<std::uint8_t>(1).put<std::uint16_t>(data.size()).put<std::uint16_t>(~data.size() & 0xFFFF);
  const std::string member = deflated.bytes() + data;
  const std::string name = "a.npy";
  const auto header = [&](std::uint32_t signature, bool central) {
    testing::ByteBuilder bytes(false);
    bytes.put<std::uint32_t>(signature);
    if (central) bytes.put<std::uint16_t>(20);
    bytes.put<std::uint16_t>(20).put<std::uint16_t>(0).put<std::uint16_t>(8).put<std::uint32_t>(0);  // deflated
    bytes.put<std::uint32_t>(0).put<std::uint32_t>(member.size()).put<std::uint32_t>(declared_size);
    bytes.put<std::uint16_t>(name.size()).put<std::uint16_t>(0);
    if (central) {
      bytes.put<std::uint16_t>(0).put<std::uint16_t>(0).put<std::uint16_t>(0).put<std::uint32_t>(0);
      bytes.put<std::uint32_t>(0);  // the local header's offset
    }
    return bytes.bytes() + name;
  };
  const std::string local = header(0x04034b50, false) + member;
  const std::string central = header(0x02014b50, true);
  testing::ByteBuilder end(false);
  end.put<std::uint32_t>(0x06054b50).put<std::uint16_t>(0).put<std::uint16_t>(0).put<std::uint16_t>(1);
  end.put<std::uint16_t>(1).put<std::uint32_t>(central.size()).put<std::uint32_t>(local.size()).put<std::uint16_t>(0);
  return local + central + end.bytes();
}

// The archive's directory is a claim: a member that declares 3 GB but holds 100 bytes is
// refused without 3 GB being allocated and filled first.
TEST(NpzErrors, AMemberDeclaringBillionsOfBytesAllocatesNothingForThem) {
  TemporaryDirectory folder;
  const std::string path = folder.file("bomb.npz");
  writeFileBytes(path, zipDeclaring(std::string(100, 'x'), 3000000000u));
  const long long peak_before = testing::peakResidentBytes();
  EXPECT_THAT(errorMessage([&] { readNpz(path); }), HasSubstr("bomb.npz"));
  EXPECT_LT(testing::peakResidentBytes() - peak_before, 500ll << 20);
}

TEST(NpzErrors, MalformedHeaders) {
  EXPECT_THAT(
      errorMessage([&] { decodeNpy(craftNpy("{'descr': '<f8', 'shape': (1,), }", bytesOf<double>({1})), "m"); }),
      HasSubstr("no 'fortran_order'"));
  EXPECT_THAT(errorMessage([&] {
                decodeNpy(craftNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (1,)", bytesOf<double>({1})),
                          "m");
              }),
              HasSubstr("npy header"));
  EXPECT_THAT(
      errorMessage([&] {
        decodeNpy(craftNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }", bytesOf<double>({1}), 4), "m");
      }),
      HasSubstr("unsupported .npy format version 4.0"));
  std::string truncated = craftNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }", "");
  truncated.resize(40);
  EXPECT_THAT(errorMessage([&] { decodeNpy(truncated, "m"); }), HasSubstr("header says it is 118 bytes long"));
}

TEST(NpzErrors, ValuesThatDoNotFitTheDtype) {
  TemporaryDirectory folder;
  const std::string path = folder.file("bad.npz");
  EXPECT_THAT(errorMessage([&] {
                writeNpz(path, {{"f", numericArray(Type::Int32, {2}, {1, 3.5})}});
              }),
              HasSubstr("array 'f': value 3.5 at element 1 is not representable as int32"));
  EXPECT_THAT(errorMessage([&] {
                writeNpz(path, {{"u", numericArray(Type::UInt8, {1}, {256})}});
              }),
              HasSubstr("value 256 at element 0 is not representable as uint8"));
  EXPECT_THAT(errorMessage([&] {
                writeNpz(path, {{"u", numericArray(Type::UInt32, {1}, {-1})}});
              }),
              HasSubstr("not representable as uint32"));
  EXPECT_THAT(errorMessage([&] {
                writeNpz(path, {{"n", numericArray(Type::Float64, {2, 2}, {1, 2, 3})}});
              }),
              HasSubstr("array 'n': shape 2x2 has 4 elements but 3 numbers were given"));
  NpyArray short_strings = stringArray(Type::Unicode, {1}, {"abcd"});
  short_strings.string_length = 2;
  EXPECT_THAT(errorMessage([&] {
                writeNpz(path, {{"s", short_strings}});
              }),
              HasSubstr("does not fit the declared length 2"));
  EXPECT_THAT(errorMessage([&] {
                writeNpz(path, {{"s", stringArray(Type::Unicode, {1}, {"\xff"})}});
              }),
              HasSubstr("not valid UTF-8"));
  EXPECT_TRUE(folder.fileNames().empty());
}

TEST(NpzErrors, FailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  TemporaryDirectory folder;
  const std::string path = folder.file("keep.npz");
  writeNpz(path, {{"a", numericArray(Type::Int32, {1}, {1})}});
  EXPECT_THROW(writeNpz(path, {{"a", numericArray(Type::Int32, {1}, {0.5})}}), Error);
  EXPECT_EQ(readNpz(path).at("a").numbers, std::vector<double>{1});
  EXPECT_EQ(folder.fileNames(), std::vector<std::string>{"keep.npz"});
}

TEST(NpzErrors, UnwritableFolder) {
  TemporaryDirectory folder;
  // A regular file where a folder should be: not writable even for root.
  writeFileBytes(folder.file("file"), "x");
  const std::string path = folder.file("file") + "/model.npz";
  const std::string message = errorMessage([&] { writeNpz(path, {{"a", numericArray(Type::Int32, {1}, {1})}}); });
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_EQ(folder.fileNames(), std::vector<std::string>{"file"});
}

}  // namespace
}  // namespace humanfit
