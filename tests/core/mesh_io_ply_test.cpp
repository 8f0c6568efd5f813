// PLY reading and writing: round trips in every encoding and value type, hand-made files
// with unusual types and skipped elements, and each invalid input's specific error.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "humanfit/core/mesh_io.h"
#include "mesh_io_test_helpers.h"
#include "test_support/random_points.h"

namespace humanfit {
namespace {

using testing::ByteBuilder;
using testing::errorMessage;
using ::testing::HasSubstr;
using testing::roundedToFloat;
using testing::sampleMesh;
using testing::TemporaryDirectory;
using testing::writeFileBytes;

struct PlyCase {
  PlyEncoding encoding;
  PlyValueType value_type;
};

// A float PLY holds each value rounded to the nearest float: binary files give back exactly
// that float; ascii files give back the shortest text of that float, read as a double, which
// rounds to the same float.
void expectHoldsTheNearestFloats(const Points& read, const Points& written) {
  ASSERT_EQ(read.rows(), written.rows());
  EXPECT_EQ(read.cast<float>(), written.cast<float>());
  EXPECT_NE(read, written);                                 // 0.1 is not a float: the values did go through floats
  EXPECT_LT((read - written).cwiseAbs().maxCoeff(), 1e-2);  // 1e5 + 0.123 keeps ~7 digits
}

class PlyRoundTrip : public ::testing::TestWithParam<PlyCase> {};

TEST_P(PlyRoundTrip, MeshKeepsVerticesFacesNormalsAndColours) {
  TemporaryDirectory folder;
  const TriangleMesh mesh = sampleMesh();
  MeshWriteOptions options;
  options.ply_encoding = GetParam().encoding;
  options.ply_value_type = GetParam().value_type;
  const std::string path = folder.file("mesh.ply");
  writeMesh(mesh, path, options);
  const TriangleMesh read = readMesh(path);

  if (GetParam().value_type == PlyValueType::Float64) {
    // Doubles come back bit for bit.
    EXPECT_EQ(read.vertices, mesh.vertices);
    EXPECT_EQ(read.normals, mesh.normals);
  } else {
    expectHoldsTheNearestFloats(read.vertices, mesh.vertices);
    expectHoldsTheNearestFloats(read.normals, mesh.normals);
    if (GetParam().encoding != PlyEncoding::Ascii) {
      EXPECT_EQ(read.vertices, roundedToFloat(mesh.vertices));  // binary: the float itself
    }
  }
  EXPECT_EQ(read.faces, mesh.faces);
  EXPECT_EQ(read.colors, mesh.colors);
  EXPECT_TRUE(fileHasFaces(path));
  // Read as a point cloud that also hands back the faces: the same vertices and faces.
  Triangles faces;
  const PointCloud cloud = readPointCloud(path, faces);
  EXPECT_EQ(cloud.points, read.vertices);
  EXPECT_EQ(faces, mesh.faces);
}

TEST_P(PlyRoundTrip, PointCloudKeepsScalars) {
  TemporaryDirectory folder;
  PointCloud cloud;
  cloud.points = sampleMesh().vertices;
  cloud.scalars["confidence"] = Eigen::VectorXd::LinSpaced(5, 0.1, 0.9);
  cloud.scalars["quality"] = Eigen::VectorXd::Constant(5, -1.0 / 3.0);
  MeshWriteOptions options;
  options.ply_encoding = GetParam().encoding;
  options.ply_value_type = GetParam().value_type;
  const std::string path = folder.file("cloud.ply");
  writePointCloud(cloud, path, options);
  const PointCloud read = readPointCloud(path);

  const bool exact = GetParam().value_type == PlyValueType::Float64;
  if (exact) {
    EXPECT_EQ(read.points, cloud.points);
  } else {
    expectHoldsTheNearestFloats(read.points, cloud.points);
  }
  EXPECT_FALSE(read.hasNormals());
  EXPECT_FALSE(read.hasColors());
  ASSERT_EQ(read.scalars.size(), 2u);
  for (const auto& [name, values] : cloud.scalars) {
    if (exact) {
      EXPECT_EQ(read.scalars.at(name), values) << name;
    } else {
      EXPECT_EQ(read.scalars.at(name).cast<float>(), values.cast<float>()) << name;
    }
  }
  EXPECT_FALSE(fileHasFaces(path));
  EXPECT_THAT(errorMessage([&] { readMesh(path); }), HasSubstr("has no faces; read it as a point cloud"));
  Triangles faces = Triangles::Constant(2, 3, 7);  // replaced, not appended to
  EXPECT_EQ(readPointCloud(path, faces).points, read.points);
  EXPECT_EQ(faces.rows(), 0);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PlyRoundTrip,
                         ::testing::Values(PlyCase{PlyEncoding::Ascii, PlyValueType::Float32},
                                           PlyCase{PlyEncoding::Ascii, PlyValueType::Float64},
                                           PlyCase{PlyEncoding::BinaryLittleEndian, PlyValueType::Float32},
                                           PlyCase{PlyEncoding::BinaryLittleEndian, PlyValueType::Float64},
                                           PlyCase{PlyEncoding::BinaryBigEndian, PlyValueType::Float32},
                                           PlyCase{PlyEncoding::BinaryBigEndian, PlyValueType::Float64}));

TEST(PlyWrite, DefaultIsBinaryLittleEndianFloat) {
  TemporaryDirectory folder;
  const std::string path = folder.file("mesh.ply");
  writeMesh(sampleMesh(), path);
  const std::string text = testing::readFileBytes(path);
  EXPECT_THAT(text, HasSubstr("format binary_little_endian 1.0\n"));
  EXPECT_THAT(text, HasSubstr("property float x\n"));
  EXPECT_THAT(text, HasSubstr("property uchar red\n"));
  EXPECT_THAT(text, HasSubstr("property list uchar int vertex_indices\n"));
  // header + 5 vertices * (6 floats + 3 bytes) + 4 faces * (1 + 3 * 4 bytes)
  const std::size_t header_size = text.find("end_header\n") + 11;
  EXPECT_EQ(text.size(), header_size + 5 * 27 + 4 * 13);
}

TEST(PlyWrite, CanLeaveOutNormalsAndColours) {
  TemporaryDirectory folder;
  const std::string path = folder.file("mesh.ply");
  MeshWriteOptions options;
  options.write_normals = false;
  options.write_colors = false;
  writeMesh(sampleMesh(), path, options);
  const TriangleMesh read = readMesh(path);
  EXPECT_FALSE(read.hasNormals());
  EXPECT_FALSE(read.hasColors());
  EXPECT_EQ(read.faces, sampleMesh().faces);
}

TEST(PlyRead, AsciiWithCommentsPolygonsFloatColoursAndSkippedElements) {
  TemporaryDirectory folder;
  const std::string path = folder.file("hand.ply");
  writeFileBytes(path,
                 "ply\r\n"
                 "format ascii 1.0\r\n"
                 "comment made by hand\r\n"
                 "obj_info a test\r\n"
                 "element vertex 5\r\n"
                 "property float32 x\r\n"
                 "property float32 y\r\n"
                 "property float32 z\r\n"
                 "property float red\r\n"
                 "property float green\r\n"
                 "property float blue\r\n"
                 "property uchar quality\r\n"
                 "element face 2\r\n"
                 "property list uchar uint vertex_index\r\n"
                 "property list uchar float texcoord\r\n"
                 "element edge 1\r\n"
                 "property int vertex1\r\n"
                 "property list int int more\r\n"
                 "end_header\r\n"
                 "0 0 0 1 0 0.5 7\r\n"
                 "1 0 0 0 1 0 8\r\n"
                 "\r\n"
                 "1 1 0 0 0 1 9\r\n"
                 "0 1 0 -0.5 2 0.25 10\r\n"
                 "0.5 2 0 0 0 0 11\r\n"
                 "4 0 1 2 3 0\r\n"
                 "5 3 2 4 0 1 2 0.5 0.5\r\n"
                 "0 3 1 2 3\r\n");
  const PointCloud cloud = readPointCloud(path);
  ASSERT_EQ(cloud.numPoints(), 5);
  EXPECT_EQ(cloud.points.row(4), Eigen::RowVector3d(0.5, 2, 0));
  ASSERT_TRUE(cloud.hasColors());
  EXPECT_EQ(cloud.colors.row(0).cast<int>(), Eigen::RowVector3i(255, 0, 128));
  EXPECT_EQ(cloud.colors.row(3).cast<int>(), Eigen::RowVector3i(0, 255, 64));  // clamped to 0..1
  EXPECT_FALSE(cloud.hasNormals());
  ASSERT_EQ(cloud.scalars.count("quality"), 1u);
  EXPECT_EQ(cloud.scalars.at("quality"), (Eigen::VectorXd(5) << 7, 8, 9, 10, 11).finished());

  const TriangleMesh mesh = readMesh(path);
  // The quad and the pentagon, fan-triangulated from their first corner.
  Triangles expected(5, 3);
  expected << 0, 1, 2, 0, 2, 3, 3, 2, 4, 3, 4, 0, 3, 0, 1;
  EXPECT_EQ(mesh.faces, expected);
}

// A binary file with every kind of property type, a list count type other than uchar, a
// second face property and an unknown element with a list, in either byte order.
std::string handMadeBinaryPly(bool big_endian) {
  std::string header = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                       " 1.0\n"
                       "element vertex 4\n"
                       "property double x\n"
                       "property float32 y\n"
                       "property int16 z\n"
                       "property char nx\n"
                       "property int8 ny\n"
                       "property short nz\n"
                       "property uint8 red\n"
                       "property uchar green\n"
                       "property ushort confidence\n"
                       "property uint blue\n"
                       "property int32 label\n"
                       "property uint32 id\n"
                       "property float64 weight\n"
                       "property list uchar int neighbours\n"
                       "element material 2\n"
                       "property list int short names\n"
                       "property float shininess\n"
                       "element face 2\n"
                       "property list ushort uint16 vertex_indices\n"
                       "property uchar flags\n"
                       "end_header\n";
  ByteBuilder body(big_endian);
  for (int vertex = 0; vertex < 4; ++vertex) {
    body.put<double>(0.1 * vertex).put<float>(-1.5f * vertex).put<std::int16_t>(-300 * vertex);
    body.put<std::int8_t>(-1).put<std::int8_t>(0).put<std::int16_t>(1);
    body.put<std::uint8_t>(200).put<std::uint8_t>(static_cast<std::uint8_t>(vertex));
    body.put<std::uint16_t>(static_cast<std::uint16_t>(60000 + vertex)).put<std::uint32_t>(255);
    body.put<std::int32_t>(-7 * vertex).put<std::uint32_t>(4000000000u + vertex).put<double>(1.0 / 3.0);
    body.put<std::uint8_t>(2).put<std::int32_t>(1).put<std::int32_t>(2);
  }
  for (int material = 0; material < 2; ++material) {
    body.put<std::int32_t>(3).put<std::int16_t>(1).put<std::int16_t>(2).put<std::int16_t>(3).put<float>(0.5f);
  }
  body.put<std::uint16_t>(3).put<std::uint16_t>(0).put<std::uint16_t>(1).put<std::uint16_t>(2).put<std::uint8_t>(9);
  body.put<std::uint16_t>(4).put<std::uint16_t>(0).put<std::uint16_t>(2).put<std::uint16_t>(3).put<std::uint16_t>(1);
  body.put<std::uint8_t>(9);
  return header + body.bytes();
}

TEST(PlyRead, BinaryOfAnyTypeInBothByteOrders) {
  for (const bool big_endian : {false, true}) {
    SCOPED_TRACE(big_endian ? "big endian" : "little endian");
    TemporaryDirectory folder;
    const std::string path = folder.file("typed.PLY");
    writeFileBytes(path, handMadeBinaryPly(big_endian));
    const PointCloud cloud = readPointCloud(path);
    ASSERT_EQ(cloud.numPoints(), 4);
    EXPECT_EQ(cloud.points.row(3), Eigen::RowVector3d(0.1 * 3, -4.5, -900));
    ASSERT_TRUE(cloud.hasNormals());
    EXPECT_EQ(cloud.normals.row(2), Eigen::RowVector3d(-1, 0, 1));
    ASSERT_TRUE(cloud.hasColors());
    EXPECT_EQ(cloud.colors.row(3).cast<int>(), Eigen::RowVector3i(200, 3, 255));
    ASSERT_EQ(cloud.scalars.size(), 4u);  // confidence, label, id, weight; the list is skipped
    EXPECT_EQ(cloud.scalars.at("confidence")(3), 60003);
    EXPECT_EQ(cloud.scalars.at("label")(2), -14);
    EXPECT_EQ(cloud.scalars.at("id")(1), 4000000001.0);
    EXPECT_EQ(cloud.scalars.at("weight")(0), 1.0 / 3.0);

    const TriangleMesh mesh = readMesh(path);
    Triangles expected(3, 3);
    expected << 0, 1, 2, 0, 2, 3, 0, 3, 1;
    EXPECT_EQ(mesh.faces, expected);
    EXPECT_TRUE(fileHasFaces(path));
  }
}

// An ascii PLY of a single triangle whose body is `body`, with 3 vertices of x y z.
std::string asciiTriangle(const std::string& body, int vertex_count = 3, int face_count = 1) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertex_count) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(face_count) +
         "\nproperty list uchar int vertex_indices\nend_header\n" + body;
}

std::string readMeshError(const TemporaryDirectory& folder, const std::string& contents,
                          const std::string& name = "bad.ply") {
  return testing::meshReadError(folder, name, contents);
}

TEST(PlyReadErrors, MissingFileAndUnknownExtension) {
  TemporaryDirectory folder;
  EXPECT_THAT(errorMessage([&] { readMesh(folder.file("absent.ply")); }),
              HasSubstr("absent.ply': the file does not exist"));
  std::filesystem::create_directory(folder.file("folder.ply"));
  EXPECT_THAT(errorMessage([&] { readMesh(folder.file("folder.ply")); }), HasSubstr("it is a folder, not a file"));
  EXPECT_THAT(errorMessage([&] { readMesh(folder.file("mesh")); }), HasSubstr("the file name has no extension"));
  const std::string unknown = folder.file("mesh.abc");
  writeFileBytes(unknown, "solid");
  EXPECT_THAT(errorMessage([&] { readMesh(unknown); }),
              HasSubstr("unknown extension '.abc' (expected .ply .obj .off, or"));
  EXPECT_THAT(errorMessage([&] { readPointCloud(unknown); }), HasSubstr("unknown extension '.abc'"));
  EXPECT_THAT(errorMessage([&] { readMesh(folder.file("cloud.xyz")); }), HasSubstr(".xyz files hold point clouds"));
}

TEST(PlyReadErrors, BadHeaders) {
  TemporaryDirectory folder;
  EXPECT_THAT(readMeshError(folder, "PLY\nformat ascii 1.0\n"), HasSubstr("the first line is not 'ply'"));
  EXPECT_THAT(readMeshError(folder, "ply\nformat binary 1.0\nend_header\n"),
              HasSubstr("line 2: unknown PLY format 'binary'"));
  EXPECT_THAT(readMeshError(folder, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float16 x\nend_header\n"),
              HasSubstr("line 4: unknown property type 'float16'"));
  EXPECT_THAT(readMeshError(folder, "ply\nformat ascii 1.0\nelement vertex -3\nend_header\n"),
              HasSubstr("line 3: expected 'element <name> <count>'"));
  EXPECT_THAT(readMeshError(folder, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"),
              HasSubstr("has no 'end_header' line"));
  EXPECT_THAT(readMeshError(folder, "ply\nformat ascii 1.0\nelemnt vertex 3\nend_header\n"),
              HasSubstr("line 3: unknown PLY header keyword 'elemnt'"));
  EXPECT_THAT(readMeshError(folder,
                            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float z\n"
                            "end_header\n1 2\n"),
              HasSubstr("the 'vertex' element has no 'y' property"));
  EXPECT_THAT(readMeshError(folder, "ply\nformat ascii 1.0\nelement face 0\nend_header\n"),
              HasSubstr("has no 'vertex' element"));
  EXPECT_THAT(readMeshError(folder,
                            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                            "property float z\nproperty float nx\nend_header\n1 2 3 4\n"),
              HasSubstr("some but not all of the normal properties"));
}

TEST(PlyReadErrors, TruncatedAndOversizedBinaryBodies) {
  TemporaryDirectory folder;
  PointCloud cloud;
  cloud.points = testing::randomPoints(100, 5);
  const std::string path = folder.file("cloud.ply");
  writePointCloud(cloud, path);  // 12 bytes per vertex
  const std::string full = testing::readFileBytes(path);
  const std::size_t body_start = full.find("end_header\n") + 11;

  writeFileBytes(path, full.substr(0, body_start + 12 * 12 + 7));
  EXPECT_THAT(errorMessage([&] { readPointCloud(path); }), HasSubstr("ended after 12 of 100 vertices"));
  writeFileBytes(path, full + "extra");
  EXPECT_THAT(errorMessage([&] { readPointCloud(path); }),
              HasSubstr("has 5 bytes of data after the last element the header declares"));

  // A face list cut in the middle of the second face.
  const std::string header =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  ByteBuilder body(true);
  for (int value = 0; value < 9; ++value) body.put<float>(static_cast<float>(value));
  body.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
  body.put<std::uint8_t>(3).put<std::int32_t>(0);
  EXPECT_THAT(readMeshError(folder, header + body.bytes()), HasSubstr("ended after 1 of 2 faces"));
}

TEST(PlyReadErrors, CountsFarBeyondTheFileSizeAreRejectedBeforeAllocating) {
  TemporaryDirectory folder;
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", 2000000000)),
              HasSubstr("the header declares 2000000000 vertices but the file has only"));
}

TEST(PlyReadErrors, AsciiCountsThatDoNotMatch) {
  TemporaryDirectory folder;
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n")), HasSubstr("ended after 2 of 3 vertices"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 1 0\n")), HasSubstr("ended after 0 of 1 face"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n")),
              HasSubstr("line 14: extra data after the last element"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0\n0 1 0\n3 0 1 2\n")),
              HasSubstr("line 11: vertex 1 has too few values (property 'z' is missing)"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0 7\n0 1 0\n3 0 1 2\n")),
              HasSubstr("line 11: vertex 1 has 1 more values than its properties declare"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n")),
              HasSubstr("line 13: face 0 has too few values (its list 'vertex_indices' declares 4 items)"));
}

TEST(PlyReadErrors, UnparsableNumbersNameTheLine) {
  TemporaryDirectory folder;
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 abc 0\n0 1 0\n3 0 1 2\n")),
              HasSubstr("line 11: cannot parse 'abc' as a number (vertex 1, property 'y')"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n")),
              HasSubstr("line 13: face 0 property 'vertex_indices' is '1.5' but its type is an integer type"));
}

TEST(PlyReadErrors, FaceIndicesAndSizes) {
  TemporaryDirectory folder;
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 1 7\n", 3, 2)),
              HasSubstr("face 1 refers to vertex 7 but there are 3 vertices"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n")),
              HasSubstr("face 0 refers to vertex -1 but there are 3 vertices"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 1 0\n2 0 1\n")),
              HasSubstr("face 0 has 2 vertices; a face needs at least 3"));
}

TEST(PlyReadErrors, NonFiniteCoordinatesAndEmptyFiles) {
  TemporaryDirectory folder;
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n")),
              HasSubstr("vertex 2 has a non-finite coordinate"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n")),
              HasSubstr("vertex 1 has a non-finite coordinate"));
  EXPECT_THAT(readMeshError(folder, asciiTriangle("", 0, 0)), HasSubstr("has no vertices"));
  EXPECT_THAT(readMeshError(folder, ""), HasSubstr("not a PLY file"));
}

TEST(PlyReadErrors, IntegerColourOutOfRange) {
  TemporaryDirectory folder;
  EXPECT_THAT(readMeshError(folder,
                            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                            "property float z\nproperty ushort red\nproperty ushort green\n"
                            "property ushort blue\nend_header\n0 0 0 1 300 2\n"),
              HasSubstr("vertex 0 has green = 300, outside 0..255"));
  // Beyond long long (found by the PLY fuzzer: the message's conversion was undefined).
  EXPECT_THAT(readMeshError(folder,
                            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                            "property float z\nproperty uchar red\nproperty uchar green\n"
                            "property uchar blue\nend_header\n0 0 0 1 " +
                                std::string(40, '6') + " 2\n"),
              HasSubstr("vertex 0 has green = 6.66667e+39, outside 0..255"));
}

TEST(PlyReadErrors, FaceIndexBeyondLongLongIsNamed) {
  TemporaryDirectory folder;
  EXPECT_THAT(readMeshError(folder, asciiTriangle("0 0 0\n1 0 0\n0 1 0\n3 0 " + std::string(30, '9') + " 2\n")),
              HasSubstr("face 0 refers to vertex 1e+30 but there are 3 vertices"));
}

}  // namespace
}  // namespace humanfit
