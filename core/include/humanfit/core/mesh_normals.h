#pragma once
// Normals of a triangle mesh from its faces: per face, and per vertex as the area-weighted
// mean of the faces around it.

#include <humanfit/core/mesh.h>

namespace humanfit {

// Inputs:
//   vertices  #V by 3 positions
//   faces     #F by 3 vertex indices in [0, #V)
// Outputs:
//   faceNormals    #F by 3 unit normals (b - a) x (c - a) normalised; zero rows for faces of no area
//   vertexNormals  #V by 3 unit normals, the sum of the area-weighted normals of the faces
//                  around each vertex, normalised; zero rows for vertices of no face
Points faceNormals(const Points& vertices, const Triangles& faces);
Points vertexNormals(const Points& vertices, const Triangles& faces);

}  // namespace humanfit
