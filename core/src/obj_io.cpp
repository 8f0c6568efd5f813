// Wavefront OBJ reader and writer (positions, optional vertex colours and normals, faces).

#include <algorithm>
#include <climits>
#include <cmath>
#include <vector>

#include "humanfit/core/error.h"
#include "mesh_formats.h"
#include "text_parsing.h"
#include "text_writing.h"

namespace humanfit::detail {
namespace {

// Resolves an OBJ index (1-based, or negative = relative to the `defined` items so far)
// to a 0-based index. Positive indices are range-checked later, once all are defined.
int resolveIndex(const std::string& path, int line, std::string_view word, long long defined, const char* what) {
  long long index;
  if (!parseInteger(word, index)) failAtLine(path, line, "cannot parse " + quoted(word) + " as a " + what + " index");
  if (index == 0) failAtLine(path, line, std::string(what) + " index 0 is invalid (OBJ indices start at 1)");
  if (index > INT_MAX) failAtLine(path, line, std::string(what) + " index " + std::string(word) + " is too large");
  if (index > 0) return static_cast<int>(index - 1);
  if (defined + index < 0) {
    failAtLine(path, line,
               "relative " + std::string(what) + " index " + std::string(word) + " refers before the first " + what +
                   " (" + std::to_string(defined) + " defined so far)");
  }
  return static_cast<int>(defined + index);
}

// The largest vertex or normal index a face refers to, for the range check once all
// vertices and normals are defined (faces may refer to later ones).
struct LargestReference {
  int index = -1;
  int line = 0;
  int face = 0;
  void update(int candidate, int candidate_line, int candidate_face) {
    if (candidate > index) *this = {candidate, candidate_line, candidate_face};
  }
};

}  // namespace

MeshFileData readObj(const std::string& path, FileReader& file) {
  std::string_view line;
  std::vector<std::string_view> words;
  std::vector<std::string_view> parts;
  RowAppender<Points> positions;
  RowAppender<Points> colors;  // 0..1 or 0..255, for vertices that have them
  RowAppender<Points> normals;
  TriangleBuilder triangles;
  std::vector<int> polygon;
  // Each "a//c" or "a/b/c" corner in file order. Normals are per corner in OBJ; they become
  // vertex normals only when each vertex gets one (by index or by value) from all its
  // corners. A face may name a vertex that comes later, so the corners are matched to their
  // vertices at the end, once the range check has shown that every vertex they name exists.
  struct CornerNormal {
    int vertex;
    int normal;
    bool defined;  // whether the normal was defined before the face
  };
  std::vector<CornerNormal> corner_normals;
  LargestReference largest_vertex;
  LargestReference largest_normal;
  int face_count = 0;

  while (file.nextLine(line)) {
    splitWords(stripComment(line), words);
    if (words.empty()) continue;
    const std::string_view keyword = words[0];
    const int line_number = file.lineNumber();
    if (keyword == "v") {
      const std::size_t count = words.size() - 1;
      if (count != 3 && count != 4 && count != 6) {
        failAtLine(path, line_number,
                   "a vertex needs 3 values (x y z), 4 (x y z w) or 6 (x y z r g b), found " + std::to_string(count));
      }
      positions.append(parseNumberAt(path, line_number, words[1]), parseNumberAt(path, line_number, words[2]),
                       parseNumberAt(path, line_number, words[3]));
      if (count == 6) {
        colors.append(parseNumberAt(path, line_number, words[4]), parseNumberAt(path, line_number, words[5]),
                      parseNumberAt(path, line_number, words[6]));
      } else if (count == 4) {
        parseNumberAt(path, line_number, words[4]);
      }
    } else if (keyword == "vn") {
      if (words.size() != 4) {
        failAtLine(path, line_number, "a normal needs 3 values, found " + std::to_string(words.size() - 1));
      }
      normals.append(parseNumberAt(path, line_number, words[1]), parseNumberAt(path, line_number, words[2]),
                     parseNumberAt(path, line_number, words[3]));
    } else if (keyword == "f") {
      if (words.size() < 4) {
        failAtLine(path, line_number,
                   "face " + std::to_string(face_count) + " has " + std::to_string(words.size() - 1) +
                       " vertices; a face needs at least 3");
      }
      const long long defined_vertices = positions.size();
      const long long defined_normals = normals.size();
      polygon.clear();
      for (std::size_t corner = 1; corner < words.size(); ++corner) {
        // "a", "a/b", "a//c" or "a/b/c"
        parts.clear();
        std::string_view rest = words[corner];
        for (std::size_t slash; (slash = rest.find('/')) != std::string_view::npos;) {
          parts.push_back(rest.substr(0, slash));
          rest.remove_prefix(slash + 1);
        }
        parts.push_back(rest);
        if (parts.size() > 3) failAtLine(path, line_number, "cannot parse the face corner " + quoted(words[corner]));
        const int vertex = resolveIndex(path, line_number, parts[0], defined_vertices, "vertex");
        largest_vertex.update(vertex, line_number, face_count);
        if (parts.size() >= 2 && !parts[1].empty()) {
          resolveIndex(path, line_number, parts[1], LLONG_MAX / 2, "texture coordinate");
        }
        if (parts.size() == 3 && !parts[2].empty()) {
          const int normal = resolveIndex(path, line_number, parts[2], defined_normals, "normal");
          largest_normal.update(normal, line_number, face_count);
          corner_normals.push_back({vertex, normal, normal < defined_normals});
        }
        polygon.push_back(vertex);
      }
      triangles.addPolygon(polygon.data(), polygon.size());
      ++face_count;
    }
    // vt, vp, g, o, s, usemtl, mtllib, l, p and other statements carry nothing we keep.
  }

  const int vertex_count = static_cast<int>(positions.size());
  const int normal_count = static_cast<int>(normals.size());
  if (largest_vertex.index >= vertex_count) {
    failAtLine(path, largest_vertex.line,
               "face " + std::to_string(largest_vertex.face) + " refers to vertex " +
                   std::to_string(largest_vertex.index + 1) + " but there are " + std::to_string(vertex_count) +
                   " vertices");
  }
  if (largest_normal.index >= normal_count) {
    failAtLine(path, largest_normal.line,
               "face " + std::to_string(largest_normal.face) + " refers to normal " +
                   std::to_string(largest_normal.index + 1) + " but there are " + std::to_string(normal_count) +
                   " normals");
  }

  MeshFileData data;
  const Eigen::Index color_count = colors.size();
  Points normal_rows = normals.finish();
  Points color_rows = colors.finish();
  data.vertices.points = positions.finish();
  data.faces = triangles.finish();
  if (!corner_normals.empty()) {
    std::vector<int> vertex_normal(static_cast<std::size_t>(vertex_count), -1);  // -1: no corner names one yet
    bool corner_normals_consistent = true;
    for (const CornerNormal& corner : corner_normals) {
      int& assigned = vertex_normal[static_cast<std::size_t>(corner.vertex)];
      if (!corner.defined) {
        corner_normals_consistent = false;  // a normal defined after its face: not compared
      } else if (assigned < 0) {
        assigned = corner.normal;
      } else if (assigned != corner.normal && normal_rows.row(assigned) != normal_rows.row(corner.normal)) {
        corner_normals_consistent = false;
      }
    }
    const bool every_vertex_has_one =
        std::none_of(vertex_normal.begin(), vertex_normal.end(), [](int normal) { return normal < 0; });
    if (corner_normals_consistent && every_vertex_has_one) {
      data.vertices.normals.resize(vertex_count, 3);
      for (int vertex = 0; vertex < vertex_count; ++vertex) {
        data.vertices.normals.row(vertex) = normal_rows.row(vertex_normal[static_cast<std::size_t>(vertex)]);
      }
    }
  } else if (normal_count == vertex_count && vertex_count > 0) {
    data.vertices.normals = std::move(normal_rows);  // one vn per v, as point-cloud writers do
  }
  if (vertex_count > 0 && color_count == vertex_count) {
    // Colours are 0..1 by convention; some writers use 0..255, recognised by a value above 1.
    const bool byte_range = color_rows.maxCoeff() > 1.0;
    data.vertices.colors.resize(vertex_count, 3);
    for (int vertex = 0; vertex < vertex_count; ++vertex) {
      for (int channel = 0; channel < 3; ++channel) {
        data.vertices.colors(vertex, channel) = colorByteFromText(color_rows(vertex, channel), byte_range);
      }
    }
  }
  return data;
}

bool objHasFaces(FileReader& file) {
  std::string_view line;
  while (file.nextLine(line)) {
    const std::size_t start = line.find_first_not_of(" \t");
    if (start != std::string_view::npos && line.size() > start + 1 && line[start] == 'f' &&
        (line[start + 1] == ' ' || line[start + 1] == '\t')) {
      return true;
    }
  }
  return false;
}

void writeObj(const MeshFileView& mesh, const MeshWriteOptions& options, std::ostream& stream) {
  const bool with_normals = options.write_normals && mesh.normals.rows() > 0;
  const bool with_colors = options.write_colors && mesh.colors.rows() > 0;
  std::string text = "# written by humanfit\n";
  for (Eigen::Index row = 0; row < mesh.vertices.rows(); ++row) {
    text += 'v';
    appendRow(text, mesh.vertices, row, true);
    if (with_colors) {
      for (int channel = 0; channel < 3; ++channel) {
        text += ' ';
        appendNumber(text, mesh.colors(row, channel) / 255.0);
      }
    }
    text += '\n';
    flushBuffer(stream, text, false);
  }
  if (with_normals) {
    for (Eigen::Index row = 0; row < mesh.normals.rows(); ++row) {
      text += "vn";
      appendRow(text, mesh.normals, row, true);
      text += '\n';
      flushBuffer(stream, text, false);
    }
  }
  for (Eigen::Index face = 0; face < mesh.faces.rows(); ++face) {
    text += 'f';
    for (int corner = 0; corner < 3; ++corner) {
      const long long index = mesh.faces(face, corner) + 1;
      text += ' ';
      appendInteger(text, index);
      if (with_normals) {
        text += "//";
        appendInteger(text, index);
      }
    }
    text += '\n';
    flushBuffer(stream, text, false);
  }
  flushBuffer(stream, text, true);
}

}  // namespace humanfit::detail
