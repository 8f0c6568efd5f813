// XYZ point-cloud reader and writer: one point per line, "x y z" or "x y z nx ny nz".

#include <vector>

#include "humanfit/core/error.h"
#include "mesh_formats.h"
#include "text_parsing.h"
#include "text_writing.h"

namespace humanfit::detail {
MeshFileData readXyz(const std::string& path, FileReader& file) {
  std::string_view line;
  std::vector<std::string_view> words;
  RowAppender<Points> positions;
  RowAppender<Points> normals;
  double values[6];
  std::size_t values_per_line = 0;  // 3 or 6, set by the first point
  int first_point_line = 0;
  while (file.nextLine(line)) {
    splitWords(stripComment(line), words);
    if (words.empty()) continue;
    const int line_number = file.lineNumber();
    if (values_per_line == 0) {
      if (words.size() != 3 && words.size() != 6) {
        failAtLine(path, line_number,
                   "expected 3 values (x y z) or 6 (x y z nx ny nz) per point, found " + std::to_string(words.size()));
      }
      values_per_line = words.size();
      first_point_line = line_number;
    } else if (words.size() != values_per_line) {
      failAtLine(path, line_number,
                 "expected " + std::to_string(values_per_line) + " values as on line " +
                     std::to_string(first_point_line) + ", found " + std::to_string(words.size()));
    }
    for (std::size_t index = 0; index < values_per_line; ++index) {
      values[index] = parseNumberAt(path, line_number, words[index]);
    }
    positions.append(values[0], values[1], values[2]);
    if (values_per_line == 6) normals.append(values[3], values[4], values[5]);
  }
  MeshFileData data;
  data.vertices.points = positions.finish();
  if (values_per_line == 6) data.vertices.normals = normals.finish();
  return data;
}

void writeXyz(const MeshFileView& mesh, const MeshWriteOptions& options, std::ostream& stream) {
  const bool with_normals = options.write_normals && mesh.normals.rows() > 0;
  std::string text;
  for (Eigen::Index row = 0; row < mesh.vertices.rows(); ++row) {
    appendRow(text, mesh.vertices, row, false);
    if (with_normals) appendRow(text, mesh.normals, row, true);
    text += '\n';
    flushBuffer(stream, text, false);
  }
  flushBuffer(stream, text, true);
}

}  // namespace humanfit::detail
