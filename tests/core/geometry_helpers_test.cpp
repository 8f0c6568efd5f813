// The shared checks and measures of core/: mesh_checks.h, mesh_area.h, statistics.h and
// json_file.h, against hand-computed values.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "humanfit/core/json_file.h"
#include "humanfit/core/mesh_area.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/statistics.h"
#include "test_support/error_message.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;

// A unit right triangle (area 1/2) and a 2 by 3 rectangle in the plane z = 1 (area 6).
TriangleMesh twoPieces() {
  TriangleMesh mesh;
  mesh.vertices.resize(7, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0,  //
      0, 0, 1, 2, 0, 1, 2, 3, 1, 0, 3, 1;
  mesh.faces.resize(3, 3);
  mesh.faces << 0, 1, 2, 3, 4, 5, 3, 5, 6;
  return mesh;
}

TEST(MeshChecks, NameTheFirstFaceOutsideTheVertices) {
  TriangleMesh mesh = twoPieces();
  EXPECT_NO_THROW(requireValidMesh(mesh, "test: "));
  mesh.faces(2, 1) = 7;
  EXPECT_EQ(errorMessage([&] { requireFaceIndicesInRange(mesh.faces, 7, "test: "); }),
            "test: face 2 refers to vertex 7 but there are 7 vertices");
  mesh.faces(1, 0) = -1;
  EXPECT_EQ(errorMessage([&] { requireValidMesh(mesh, "test: scan "); }),
            "test: scan face 1 refers to vertex -1 but there are 7 vertices");
}

TEST(MeshChecks, NameTheFirstNonFiniteRowAndItsValues) {
  TriangleMesh mesh = twoPieces();
  mesh.vertices(4, 1) = std::numeric_limits<double>::quiet_NaN();
  mesh.vertices(6, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(errorMessage([&] { requireValidMesh(mesh, "test: "); }),
            "test: vertex 4 has a non-finite coordinate (2, nan, 1)");
  EXPECT_EQ(errorMessage([&] { requireFiniteRows(mesh.vertices, "test: ", "scan point", "normal"); }),
            "test: scan point 4 has a non-finite normal (2, nan, 1)");
  EXPECT_NO_THROW(requireFiniteRows(Points(0, 3), "test: "));
}

TEST(MeshArea, TrianglesAndMeshesInSquareMetres) {
  EXPECT_DOUBLE_EQ(triangleArea({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), 0.5);
  EXPECT_DOUBLE_EQ(triangleArea({1, 1, 1}, {1, 1, 1}, {2, 5, 3}), 0.0);
  // An equilateral triangle of side 2: sqrt(3).
  EXPECT_NEAR(triangleArea({0, 0, 0}, {2, 0, 0}, {1, std::sqrt(3.0), 0}), std::sqrt(3.0), 1e-15);
  EXPECT_DOUBLE_EQ(surfaceArea(twoPieces()), 6.5);
  EXPECT_DOUBLE_EQ(surfaceArea(TriangleMesh()), 0.0);
}

TEST(Statistics, QuantileIsTheElementAtFloorOfPTimesN) {
  // Sorted: 1 2 3 4 5 6 7 8 9 10.
  const std::vector<double> values = {7, 3, 10, 1, 5, 9, 2, 8, 4, 6};
  EXPECT_EQ(quantile(values, 0.0), 1);
  EXPECT_EQ(quantile(values, 0.95), 10);  // index min(9, floor(9.5)) = 9
  EXPECT_EQ(quantile(values, 0.9), 10);   // index floor(9.0) = 9
  EXPECT_EQ(quantile(values, 0.85), 9);   // index floor(8.5) = 8
  EXPECT_EQ(quantile(values, 1.0), 10);
  EXPECT_EQ(median(values), 6);  // upper middle of an even count
  EXPECT_EQ(median({4, 1, 3}), 3);
  EXPECT_EQ(median({2.5}), 2.5);
}

TEST(Statistics, RefuseNoValuesAndProbabilitiesOutsideTheUnitInterval) {
  EXPECT_THAT(errorMessage([] { quantile({}, 0.5); }), HasSubstr("quantile: no values"));
  EXPECT_THAT(errorMessage([] { quantile({1, 2}, 1.5); }), HasSubstr("p must be in [0, 1], got 1.5"));
  EXPECT_THAT(errorMessage([] { quantile({1, 2}, std::nan("")); }), HasSubstr("p must be in [0, 1]"));
}

TEST(JsonFile, WritesTheDocumentIndentedAndEndingInANewline) {
  testing::TemporaryDirectory folder;
  const std::string path = folder.file("document.json");
  writeJsonFile(path, nlohmann::json{{"a", 1}, {"b", {true, nullptr}}});
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "{\n  \"a\": 1,\n  \"b\": [\n    true,\n    null\n  ]\n}\n");
  EXPECT_THAT(errorMessage([&] { writeJsonFile(folder.file("missing/document.json"), nlohmann::json::object()); }),
              HasSubstr("missing/document.json"));
}

}  // namespace
}  // namespace humanfit
