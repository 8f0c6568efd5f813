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

// Each "a//c" or "a/b/c" corner in file order. Normals are per corner in OBJ; they become
// vertex normals only when each vertex gets one (by index or by value) from all its corners.
// A face may name a vertex that comes later, so the corners are matched to their vertices at
// the end, once the range check has shown that every vertex they name exists.
struct CornerNormal {
  int vertex;
  int normal;
  bool defined;  // whether the normal was defined before the face
};

// The statements of one OBJ file as they are read (v, vn, f), then the mesh they describe.
class ObjParser {
 public:
  explicit ObjParser(const std::string& path) : path_(path) {}

  // One statement, split into words (the keyword first); other statements (vt, vp, g, o, s,
  // usemtl, mtllib, l, p, ...) carry nothing we keep.
  void statement(const std::vector<std::string_view>& words, int line) {
    if (words[0] == "v") vertex(words, line);
    if (words[0] == "vn") normal(words, line);
    if (words[0] == "f") face(words, line);
  }

  // The mesh, after every index has been checked against the vertices and normals defined.
  MeshFileData finish() {
    checkReferences();
    MeshFileData data;
    const Eigen::Index color_count = colors_.size();
    Points normal_rows = normals_.finish();
    Points color_rows = colors_.finish();
    data.vertices.points = positions_.finish();
    data.faces = triangles_.finish();
    const Eigen::Index vertex_count = data.vertices.points.rows();
    if (!corner_normals_.empty()) {
      data.vertices.normals = vertexNormalsFromCorners(normal_rows, vertex_count);
    } else if (normal_rows.rows() == vertex_count && vertex_count > 0) {
      data.vertices.normals = std::move(normal_rows);  // one vn per v, as point-cloud writers do
    }
    if (vertex_count > 0 && color_count == vertex_count) data.vertices.colors = vertexColors(color_rows);
    return data;
  }

 private:
  void vertex(const std::vector<std::string_view>& words, int line) {
    const std::size_t count = words.size() - 1;
    if (count != 3 && count != 4 && count != 6) {
      failAtLine(path_, line,
                 "a vertex needs 3 values (x y z), 4 (x y z w) or 6 (x y z r g b), found " + std::to_string(count));
    }
    positions_.append(number(words[1], line), number(words[2], line), number(words[3], line));
    if (count == 6) colors_.append(number(words[4], line), number(words[5], line), number(words[6], line));
    if (count == 4) number(words[4], line);
  }

  void normal(const std::vector<std::string_view>& words, int line) {
    if (words.size() != 4)
      failAtLine(path_, line, "a normal needs 3 values, found " + std::to_string(words.size() - 1));
    normals_.append(number(words[1], line), number(words[2], line), number(words[3], line));
  }

  void face(const std::vector<std::string_view>& words, int line) {
    if (words.size() < 4) {
      failAtLine(path_, line,
                 "face " + std::to_string(face_count_) + " has " + std::to_string(words.size() - 1) +
                     " vertices; a face needs at least 3");
    }
    const long long defined_vertices = positions_.size();
    const long long defined_normals = normals_.size();
    polygon_.clear();
    for (std::size_t corner = 1; corner < words.size(); ++corner) {
      // "a", "a/b", "a//c" or "a/b/c"
      parts_.clear();
      std::string_view rest = words[corner];
      for (std::size_t slash; (slash = rest.find('/')) != std::string_view::npos;) {
        parts_.push_back(rest.substr(0, slash));
        rest.remove_prefix(slash + 1);
      }
      parts_.push_back(rest);
      if (parts_.size() > 3) failAtLine(path_, line, "cannot parse the face corner " + quoted(words[corner]));
      const int vertex = resolveIndex(path_, line, parts_[0], defined_vertices, "vertex");
      largest_vertex_.update(vertex, line, face_count_);
      if (parts_.size() >= 2 && !parts_[1].empty()) {
        resolveIndex(path_, line, parts_[1], LLONG_MAX / 2, "texture coordinate");
      }
      if (parts_.size() == 3 && !parts_[2].empty()) {
        const int normal = resolveIndex(path_, line, parts_[2], defined_normals, "normal");
        largest_normal_.update(normal, line, face_count_);
        corner_normals_.push_back({vertex, normal, normal < defined_normals});
      }
      polygon_.push_back(vertex);
    }
    triangles_.addPolygon(polygon_.data(), polygon_.size());
    ++face_count_;
  }

  double number(std::string_view word, int line) const { return parseNumberAt(path_, line, word); }

  void checkReferences() const {
    checkReference(largest_vertex_, positions_.size(), "vertex", "vertices");
    checkReference(largest_normal_, normals_.size(), "normal", "normals");
  }

  void checkReference(const LargestReference& largest, long long count, const char* what, const char* plural) const {
    if (largest.index < count) return;
    failAtLine(path_, largest.line,
               "face " + std::to_string(largest.face) + " refers to " + what + " " + std::to_string(largest.index + 1) +
                   " but there are " + std::to_string(count) + " " + plural);
  }

  // One normal per vertex when all its corners name the same one (by index or by value) and
  // every vertex has one; else none.
  Points vertexNormalsFromCorners(const Points& normal_rows, Eigen::Index vertex_count) const {
    std::vector<int> vertex_normal(static_cast<std::size_t>(vertex_count), -1);  // -1: no corner names one yet
    for (const CornerNormal& corner : corner_normals_) {
      int& assigned = vertex_normal[static_cast<std::size_t>(corner.vertex)];
      if (!corner.defined) return Points();  // a normal defined after its face: not compared
      if (assigned < 0) {
        assigned = corner.normal;
      } else if (assigned != corner.normal && normal_rows.row(assigned) != normal_rows.row(corner.normal)) {
        return Points();
      }
    }
    if (std::any_of(vertex_normal.begin(), vertex_normal.end(), [](int normal) { return normal < 0; })) return Points();
    Points result(vertex_count, 3);
    for (Eigen::Index vertex = 0; vertex < vertex_count; ++vertex) {
      result.row(vertex) = normal_rows.row(vertex_normal[static_cast<std::size_t>(vertex)]);
    }
    return result;
  }

  // Colours are 0..1 by convention; some writers use 0..255, recognised by a value above 1.
  static Colors vertexColors(const Points& color_rows) {
    const bool byte_range = color_rows.maxCoeff() > 1.0;
    Colors colors(color_rows.rows(), 3);
    for (Eigen::Index vertex = 0; vertex < color_rows.rows(); ++vertex) {
      for (int channel = 0; channel < 3; ++channel) {
        colors(vertex, channel) = colorByteFromText(color_rows(vertex, channel), byte_range);
      }
    }
    return colors;
  }

  const std::string& path_;
  RowAppender<Points> positions_;
  RowAppender<Points> colors_;  // 0..1 or 0..255, for vertices that have them
  RowAppender<Points> normals_;
  TriangleBuilder triangles_;
  std::vector<CornerNormal> corner_normals_;
  LargestReference largest_vertex_;
  LargestReference largest_normal_;
  int face_count_ = 0;
  std::vector<int> polygon_;             // the current face's corners
  std::vector<std::string_view> parts_;  // the current corner's slash-separated indices
};

}  // namespace

MeshFileData readObj(const std::string& path, FileReader& file) {
  ObjParser parser(path);
  std::string_view line;
  std::vector<std::string_view> words;
  while (file.nextLine(line)) {
    splitWords(stripComment(line), words);
    if (!words.empty()) parser.statement(words, file.lineNumber());
  }
  return parser.finish();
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
