#include "text_writing.h"

#include "text_parsing.h"

namespace humanfit::detail {

void appendRow(std::string& text, const Points& matrix, Eigen::Index row, bool leading_space) {
  for (int column = 0; column < 3; ++column) {
    if (column > 0 || leading_space) text += ' ';
    appendNumber(text, matrix(row, column));
  }
}

void appendColorRow(std::string& text, const Colors& colors, Eigen::Index row) {
  for (int channel = 0; channel < 3; ++channel) {
    text += ' ';
    appendInteger(text, colors(row, channel));
  }
}

void appendTriangleLines(std::ostream& stream, std::string& text, const Triangles& faces) {
  for (Eigen::Index face = 0; face < faces.rows(); ++face) {
    text += '3';
    for (int corner = 0; corner < 3; ++corner) {
      text += ' ';
      appendInteger(text, faces(face, corner));
    }
    text += '\n';
    flushBuffer(stream, text, false);
  }
}

void flushBuffer(std::ostream& stream, std::string& buffer, bool always) {
  if (always || buffer.size() > (1 << 20)) {
    stream.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    buffer.clear();
  }
}

}  // namespace humanfit::detail
