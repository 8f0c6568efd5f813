// XYZ point-cloud reader and writer: one point per line, "x y z" or "x y z nx ny nz".

#include <vector>

#include "humanfit/core/error.h"
#include "mesh_formats.h"
#include "text_parsing.h"

namespace humanfit::detail {
namespace {

[[noreturn]] void failAtLine(const std::string& path, int line, const std::string& message) {
  throw Error(path + ": line " + std::to_string(line) + ": " + message);
}

}  // namespace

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
      double value;
      if (!parseDouble(words[index], value)) {
        failAtLine(path, line_number, "cannot parse " + quoted(words[index]) + " as a number");
      }
      values[index] = value;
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
    for (int axis = 0; axis < 3; ++axis) {
      if (axis > 0) text += ' ';
      appendNumber(text, mesh.vertices(row, axis));
    }
    if (with_normals) {
      for (int axis = 0; axis < 3; ++axis) {
        text += ' ';
        appendNumber(text, mesh.normals(row, axis));
      }
    }
    text += '\n';
    if (text.size() > (1 << 20)) {
      stream.write(text.data(), static_cast<std::streamsize>(text.size()));
      text.clear();
    }
  }
  stream.write(text.data(), static_cast<std::streamsize>(text.size()));
}

}  // namespace humanfit::detail
