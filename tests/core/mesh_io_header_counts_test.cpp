// Counts in a mesh file that the file cannot hold: refused with a message naming the count
// and the file's size before the vertex arrays are allocated (not after reading to the
// end of the data), and indices far beyond the vertices refused without allocating per index.
#include "mesh_io_test_helpers.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
using testing::meshReadError;
using testing::TemporaryDirectory;

// A PLY header of 1,000,000 vertices, each with x, y, z and 2000 scalar properties (16 GB
// of arrays), and a body of one vertex's worth of values.
std::string plyWithManyScalars(const std::string& format) {
  std::string header = "ply\nformat " + format + " 1.0\nelement vertex 1000000\n";
  std::string body;
  for (const char* name : {"x", "y", "z"}) header += std::string("property float ") + name + "\n";
  for (int scalar = 0; scalar < 2000; ++scalar) header += "property uchar s" + std::to_string(scalar) + "\n";
  body = format == "ascii" ? std::string("0 0 0\n") : std::string(12 + 2000, '\0');
  return header + "end_header\n" + body;
}

TEST(HeaderCounts, PlyVerticesBeyondTheFileAreRefusedInEveryEncoding) {
  TemporaryDirectory folder;
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    SCOPED_TRACE(format);
    EXPECT_THAT(meshReadError(folder, "many.ply", plyWithManyScalars(format)),
                HasSubstr("the header declares 1000000 vertices but the file has only"));
  }
}

TEST(HeaderCounts, PlyBillionsOfFacesAreReadUntilTheDataEnds) {
  TemporaryDirectory folder;
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 3000000000\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_THAT(meshReadError(folder, "faces.ply", ply), HasSubstr("ended after 1 of 3000000000 faces"));
}

TEST(HeaderCounts, OffVerticesBeyondTheFileAreRefused) {
  TemporaryDirectory folder;
  EXPECT_THAT(meshReadError(folder, "a.off", "OFF\n1000000 0 0\n0 0 0\n"),
              HasSubstr("line 2: the header declares 1000000 vertices but the file has only 22 bytes, fewer than the "
                        "6000000 that its 0 faces and those vertices take at least"));
  EXPECT_THAT(meshReadError(folder, "a.off", "CNOFF\n40000 0 0\n0 0 0 0 0 1 1 1 1\n"),
              HasSubstr("the header declares 40000 vertices but the file has only"));
}

TEST(HeaderCounts, ObjCornerNormalOfAVertexFarBeyondTheFileIsRefused) {
  TemporaryDirectory folder;
  EXPECT_THAT(meshReadError(folder, "a.obj", "vn 0 0 1\nv 0 0 0\nv 1 0 0\nf 2000000000//1 1//1 2//1\n"),
              HasSubstr("line 4: face 0 refers to vertex 2000000000 but there are 2 vertices"));
}

}  // namespace
}  // namespace humanfit
