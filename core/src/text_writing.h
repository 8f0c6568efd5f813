#pragma once
// Internal helpers of the text mesh writers (OBJ, OFF, XYZ, ASCII PLY): rows of numbers,
// triangle lines, and output in blocks so that a large file is never built in memory whole.

#include <ostream>
#include <string>

#include "humanfit/core/mesh.h"

namespace humanfit::detail {

// Appends the 3 values of row `row` of `matrix` (#R by 3), shortest round-trip, separated
// by spaces, with a space before the first one too when `leading_space`.
void appendRow(std::string& text, const Points& matrix, Eigen::Index row, bool leading_space);

// Appends " r g b" (0..255 integers) for row `row` of `colors` (#R by 3).
void appendColorRow(std::string& text, const Colors& colors, Eigen::Index row);

// Appends "3 a b c\n" for every row of `faces` (#F by 3, 0-based indices), the face lines
// of OFF and ASCII PLY, passing `text` to flushBuffer() after each line.
void appendTriangleLines(std::ostream& stream, std::string& text, const Triangles& faces);

// Writes `buffer` to `stream` and clears it when it holds more than 1 MiB, or whenever
// `always` (at the end of the file). Text and binary bodies alike.
void flushBuffer(std::ostream& stream, std::string& buffer, bool always);

}  // namespace humanfit::detail
