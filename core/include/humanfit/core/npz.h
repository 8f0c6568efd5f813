#pragma once
// Reading and writing NumPy arrays: .npy members of .npz zip archives (np.savez,
// np.savez_compressed). Format reference: numpy/lib/format.py ("NEP 1", the .npy format).
//
// Read: npy format versions 1.0, 2.0 and 3.0; little- and big-endian; C and Fortran order
// (Fortran arrays are converted to C order); dtypes bool, int8..int64, uint8..uint64,
// float32, float64, unicode `<U n` (UTF-32, converted to UTF-8) and bytes `|S n`; zip
// members stored or deflated. Members whose names do not end in ".npy" are skipped.
// Write: every dtype above, little-endian, C order, npy version 1.0 (2.0 if the header is
// too long for 1.0), stored or deflated, atomically.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace humanfit {

// One array in C (row-major) order. Numeric dtypes keep their values in `numbers` (as
// doubles: every float32/float64 value and every integer of magnitude up to 2^53 is
// exact; larger 64-bit integers are rounded), string dtypes in `strings` (UTF-8).
struct NpyArray {
  enum class Type {
    Bool,
    Int8,
    Int16,
    Int32,
    Int64,
    UInt8,
    UInt16,
    UInt32,
    UInt64,
    Float32,
    Float64,
    Unicode,  // numpy '<U n': fixed-length UTF-32 strings
    Bytes,    // numpy '|S n': fixed-length byte strings
  };

  // Dimensions, outermost first; empty for a 0-d (scalar) array.
  std::vector<std::size_t> shape;
  // The dtype the array was read with, or is to be written with.
  Type type = Type::Float64;
  // For Unicode and Bytes: characters per element as in the file ('<U12' -> 12). When
  // writing, 0 means "the longest string's length" (at least 1).
  std::size_t string_length = 0;
  // size() values when type is numeric (Bool: 0 or 1), empty otherwise.
  std::vector<double> numbers;
  // size() strings when type is Unicode or Bytes, empty otherwise.
  std::vector<std::string> strings;

  // Number of elements: the product of shape (1 for a 0-d array).
  std::size_t size() const;
  bool isString() const { return type == Type::Unicode || type == Type::Bytes; }
};

// NumPy's name of a dtype: "float64", "uint32", "bool", "unicode", "bytes".
std::string npyTypeName(NpyArray::Type type);

// A shape as "6890x3x10" ("scalar" for a 0-d array).
std::string npyShapeString(const std::vector<std::size_t>& shape);

// All .npy members of the archive at `path`, keyed by member name without ".npy".
// Throws humanfit::Error naming the file (and member) when the file is missing, is not a
// zip archive, or a member is not a valid .npy of a supported dtype.
std::map<std::string, NpyArray> readNpz(const std::string& path);

// Writes `arrays` to `path` as an .npz (member "<name>.npy" per entry), deflated when
// `compress`, else stored. Each array is written with its own `type`; numbers must be
// representable in it (integral and in range for integer types). Writes a temporary
// file in the same folder and renames it over `path`, so a failure leaves neither a
// partial `path` nor the temporary. Throws humanfit::Error naming the file and member.
void writeNpz(const std::string& path, const std::map<std::string, NpyArray>& arrays, bool compress = true);

// The bytes of one .npy file holding `array` (used by writeNpz; `name` is for messages).
std::string encodeNpy(const NpyArray& array, const std::string& name);

// Parses the bytes of one .npy file; `context` (e.g. "model.npz: member 'f'") prefixes
// error messages.
NpyArray decodeNpy(const std::string& bytes, const std::string& context);

}  // namespace humanfit
