#pragma once
// Checks of the geometry handed to a library function. Each throws humanfit::Error naming
// the first offending element; `context` starts the message and names the caller (for
// example "preprocessScan: "), `element` names the rows ("vertex", "scan point").

#include <humanfit/core/mesh.h>

#include <string>

namespace humanfit {

// Every row finite, else "<context><element> i has a non-finite <quantity> (x, y, z)".
void requireFiniteRows(const Points& rows, const std::string& context, const std::string& element = "vertex",
                       const std::string& quantity = "coordinate");

// Every corner of every face in [0, num_vertices), else
// "<context>face f refers to vertex v but there are n vertices".
void requireFaceIndicesInRange(const Triangles& faces, Eigen::Index num_vertices, const std::string& context);

// Both of the above for a mesh's vertices and faces.
void requireValidMesh(const TriangleMesh& mesh, const std::string& context);

}  // namespace humanfit
