// OFF reader and writer (Geomview's Object File Format): OFF, NOFF (vertex normals),
// COFF (vertex colours), CNOFF (both). Per vertex: x y z [nx ny nz] [r g b [a]].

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

// Reads the next line that is not blank once its '#' comment is removed.
bool nextDataLine(FileReader& reader, std::string_view& line, std::vector<std::string_view>& words) {
  while (reader.nextLine(line)) {
    splitWords(stripComment(line), words);
    if (!words.empty()) return true;
  }
  return false;
}

struct OffHeader {
  bool has_normals = false;
  bool has_colors = false;
  long long vertex_count = 0;
  long long face_count = 0;
};

// Parses the keyword line and the counts line (which may share a line: "OFF 8 6 12").
OffHeader parseOffHeader(const std::string& path, FileReader& reader) {
  std::string_view line;
  std::vector<std::string_view> words;
  if (!nextDataLine(reader, line, words)) failInFile(path, "the file is empty (expected an 'OFF' header)");
  OffHeader header;
  const std::string_view keyword = words[0];
  if (keyword == "OFF") {
  } else if (keyword == "NOFF") {
    header.has_normals = true;
  } else if (keyword == "COFF") {
    header.has_colors = true;
  } else if (keyword == "CNOFF") {
    header.has_normals = true;
    header.has_colors = true;
  } else if (keyword.size() >= 3 && keyword.substr(keyword.size() - 3) == "OFF") {
    failAtLine(path, reader.lineNumber(),
               "the OFF variant " + quoted(keyword) + " is not supported (only OFF, NOFF, COFF and CNOFF)");
  } else {
    failAtLine(path, reader.lineNumber(), "not an OFF file: expected the header 'OFF', found " + quoted(keyword));
  }
  if (words.size() >= 2 && words[1] == "BINARY")
    failAtLine(path, reader.lineNumber(), "binary OFF files are not supported");
  std::vector<std::string_view> counts(words.begin() + 1, words.end());
  if (counts.empty()) {
    if (!nextDataLine(reader, line, words)) failInFile(path, "the file ended before the vertex and face counts");
    counts = words;
  }
  long long edge_count = 0;
  if (counts.size() < 2 || counts.size() > 3 || !parseInteger(counts[0], header.vertex_count) ||
      !parseInteger(counts[1], header.face_count) || (counts.size() == 3 && !parseInteger(counts[2], edge_count)) ||
      header.vertex_count < 0 || header.face_count < 0) {
    failAtLine(path, reader.lineNumber(),
               "expected the counts '<vertices> <faces> [<edges>]' as non-negative integers");
  }
  if (header.vertex_count > INT_MAX || header.face_count > INT_MAX) {
    failAtLine(path, reader.lineNumber(), "the counts are larger than humanfit supports");
  }
  // A corrupt count must not make us allocate far more than the file can hold. Before the
  // vertex arrays (8 bytes per value) are allocated, when they would take more than 1 MiB,
  // the lines the header declares must fit in the file, each value taking at least 2 bytes
  // (one digit and a separator) and each face line at least 2. Smaller files are read, and
  // a truncated one is reported at the line where it ends.
  const long double values_per_vertex = (header.has_normals ? 6 : 3) + (header.has_colors ? 3 : 0);
  const long double minimum_bytes = static_cast<long double>(header.vertex_count) * 2 * values_per_vertex +
                                    static_cast<long double>(header.face_count) * 2;
  if (static_cast<long double>(header.vertex_count) * 8 * values_per_vertex > (1 << 20) &&
      minimum_bytes > static_cast<long double>(reader.fileSize()) + 1) {
    failAtLine(path, reader.lineNumber(),
               "the header declares " + std::to_string(header.vertex_count) + " vertices but the file has only " +
                   std::to_string(reader.fileSize()) + " bytes, fewer than the " +
                   std::to_string(static_cast<unsigned long long>(minimum_bytes)) + " that its " +
                   std::to_string(header.face_count) +
                   " faces and those vertices take at least (is it truncated, or a "
                   "count wrong?)");
  }
  return header;
}

}  // namespace

MeshFileData readOff(const std::string& path, FileReader& reader) {
  const OffHeader header = parseOffHeader(path, reader);
  std::string_view line;
  std::vector<std::string_view> words;

  const std::size_t base_values = header.has_normals ? 6 : 3;
  const Eigen::Index vertex_count = static_cast<Eigen::Index>(header.vertex_count);
  MeshFileData data;
  PointCloud& vertices = data.vertices;
  vertices.points.resize(vertex_count, 3);
  if (header.has_normals) vertices.normals.resize(vertex_count, 3);
  std::vector<double> color_values;  // 4 per vertex: r g b a (a = -1 when absent)
  for (Eigen::Index vertex = 0; vertex < vertex_count; ++vertex) {
    if (!nextDataLine(reader, line, words)) {
      failInFile(
          path, "the file ended after " + std::to_string(vertex) + " of " + std::to_string(vertex_count) + " vertices");
    }
    const int line_number = reader.lineNumber();
    const bool count_ok = header.has_colors ? (words.size() == base_values + 3 || words.size() == base_values + 4)
                                            : words.size() == base_values;
    if (!count_ok) {
      failAtLine(path, line_number,
                 "vertex " + std::to_string(vertex) + " has " + std::to_string(words.size()) + " values, expected " +
                     std::to_string(base_values) + (header.has_colors ? " plus 3 or 4 colour values" : ""));
    }
    for (int axis = 0; axis < 3; ++axis) vertices.points(vertex, axis) = parseNumberAt(path, line_number, words[axis]);
    if (header.has_normals) {
      for (int axis = 0; axis < 3; ++axis)
        vertices.normals(vertex, axis) = parseNumberAt(path, line_number, words[3 + axis]);
    }
    if (header.has_colors) {
      for (std::size_t channel = 0; channel < 4; ++channel) {
        const std::size_t word = base_values + channel;
        color_values.push_back(word < words.size() ? parseNumberAt(path, line_number, words[word]) : -1.0);
      }
    }
  }
  if (header.has_colors) {
    // Colours are 0..255 integers (most writers) or 0..1 floats (Geomview), recognised by a
    // value (alpha included) above 1.
    const bool byte_range = vertex_count > 0 && *std::max_element(color_values.begin(), color_values.end()) > 1.0;
    vertices.colors.resize(vertex_count, 3);
    for (Eigen::Index vertex = 0; vertex < vertex_count; ++vertex) {
      for (int channel = 0; channel < 3; ++channel) {
        vertices.colors(vertex, channel) = colorByteFromText(color_values[4 * vertex + channel], byte_range);
      }
    }
  }

  TriangleBuilder triangles;
  std::vector<int> polygon;
  triangles.reserve(static_cast<Eigen::Index>(std::min<std::uintmax_t>(header.face_count, reader.fileSize() / 8)));
  for (long long face = 0; face < header.face_count; ++face) {
    if (!nextDataLine(reader, line, words)) {
      failInFile(
          path, "the file ended after " + std::to_string(face) + " of " + std::to_string(header.face_count) + " faces");
    }
    const int line_number = reader.lineNumber();
    long long corner_count;
    if (!parseInteger(words[0], corner_count)) {
      failAtLine(path, line_number,
                 "cannot parse " + quoted(words[0]) + " as the vertex count of face " + std::to_string(face));
    }
    if (corner_count < 3) {
      failAtLine(path, line_number,
                 "face " + std::to_string(face) + " has " + std::to_string(corner_count) +
                     " vertices; a face needs at least 3");
    }
    // The indices may be followed by a face colour of up to 4 values, which is ignored.
    const long long values_after = static_cast<long long>(words.size()) - 1 - corner_count;
    if (values_after < 0 || values_after > 4) {
      failAtLine(path, line_number,
                 "face " + std::to_string(face) + " declares " + std::to_string(corner_count) + " vertices but has " +
                     std::to_string(words.size() - 1) + " values after the count");
    }
    polygon.clear();
    for (long long corner = 0; corner < corner_count; ++corner) {
      long long index;
      if (!parseInteger(words[1 + corner], index)) {
        failAtLine(path, line_number,
                   "cannot parse " + quoted(words[1 + corner]) + " as a vertex index of face " + std::to_string(face));
      }
      if (index < 0 || index >= vertex_count) {
        failAtLine(path, line_number,
                   "face " + std::to_string(face) + " refers to vertex " + std::to_string(index) + " but there are " +
                       std::to_string(vertex_count) + " vertices");
      }
      polygon.push_back(static_cast<int>(index));
    }
    triangles.addPolygon(polygon.data(), polygon.size());
  }
  data.faces = triangles.finish();
  if (nextDataLine(reader, line, words)) {
    failAtLine(path, reader.lineNumber(),
               "extra data after the " + std::to_string(header.vertex_count) + " vertices and " +
                   std::to_string(header.face_count) + " faces the header declares");
  }
  return data;
}

bool offHasFaces(const std::string& path, FileReader& reader) { return parseOffHeader(path, reader).face_count > 0; }

void writeOff(const MeshFileView& mesh, const MeshWriteOptions& options, std::ostream& stream) {
  const bool with_normals = options.write_normals && mesh.normals.rows() > 0;
  const bool with_colors = options.write_colors && mesh.colors.rows() > 0;
  std::string text = std::string(with_colors ? "C" : "") + (with_normals ? "N" : "") + "OFF\n";
  appendInteger(text, mesh.vertices.rows());
  text += ' ';
  appendInteger(text, mesh.faces.rows());
  text += " 0\n";
  for (Eigen::Index row = 0; row < mesh.vertices.rows(); ++row) {
    appendRow(text, mesh.vertices, row, false);
    if (with_normals) appendRow(text, mesh.normals, row, true);
    if (with_colors) {
      appendColorRow(text, mesh.colors, row);
      text += " 255";
    }
    text += '\n';
    flushBuffer(stream, text, false);
  }
  appendTriangleLines(stream, text, mesh.faces);
  flushBuffer(stream, text, true);
}

}  // namespace humanfit::detail
