// Encoding and decoding single .npy files (numpy/lib/format.py describes the format):
//   "\x93NUMPY", major, minor, header length (uint16 LE for 1.0, uint32 LE for 2.0/3.0),
//   an ASCII (3.0: UTF-8) Python dict literal {'descr': '<f8', 'fortran_order': False,
//   'shape': (2, 3), } padded with spaces and '\n' so the data starts at a multiple of 64,
//   then the raw element bytes.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>

#include "humanfit/core/error.h"
#include "humanfit/core/npz.h"

namespace humanfit {
namespace {

const char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicLength = 6;

bool hostIsLittleEndian() {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

// ---- header parsing: a tiny reader of the Python literals numpy writes -------------

struct Literal {
  enum class Kind { String, Boolean, Integer, Sequence, None } kind = Kind::None;
  std::string text;
  long long integer = 0;
  bool boolean = false;
  std::vector<Literal> items;
};

class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& context) : text_(text), context_(context) {}

  std::map<std::string, Literal> parseDict() {
    std::map<std::string, Literal> entries;
    expect('{');
    while (true) {
      skipSpaces();
      if (peek() == '}') {
        ++position_;
        break;
      }
      Literal key = parseValue();
      if (key.kind != Literal::Kind::String) fail("a dict key that is not a string");
      expect(':');
      entries[key.text] = parseValue();
      skipSpaces();
      if (peek() == ',') {
        ++position_;
      } else if (peek() != '}') {
        fail("no ',' or '}' after the value of '" + key.text + "'");
      }
    }
    return entries;
  }

 private:
  Literal parseValue() {
    skipSpaces();
    Literal value;
    const char c = peek();
    if (c == '\'' || c == '"') {
      value.kind = Literal::Kind::String;
      ++position_;
      while (position_ < text_.size() && text_[position_] != c) value.text += text_[position_++];
      if (position_ >= text_.size()) fail("an unterminated string");
      ++position_;
    } else if (c == '(' || c == '[') {
      const char close = c == '(' ? ')' : ']';
      value.kind = Literal::Kind::Sequence;
      ++position_;
      while (true) {
        skipSpaces();
        if (peek() == close) {
          ++position_;
          break;
        }
        value.items.push_back(parseValue());
        skipSpaces();
        if (peek() == ',') {
          ++position_;
        } else if (peek() != close) {
          fail(std::string("no ',' or '") + close + "' in a sequence");
        }
      }
    } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '-') {
      value.kind = Literal::Kind::Integer;
      std::size_t end = position_ + 1;
      while (end < text_.size() && std::isdigit(static_cast<unsigned char>(text_[end]))) ++end;
      try {
        value.integer = std::stoll(text_.substr(position_, end - position_));
      } catch (const std::exception&) {
        fail("an integer out of range");
      }
      position_ = end;
      // Python 2 era files may write long integers as "3L".
      if (peek() == 'L') ++position_;
    } else if (text_.compare(position_, 4, "True") == 0) {
      value.kind = Literal::Kind::Boolean;
      value.boolean = true;
      position_ += 4;
    } else if (text_.compare(position_, 5, "False") == 0) {
      value.kind = Literal::Kind::Boolean;
      position_ += 5;
    } else {
      fail(std::string("an unexpected character '") + c + "'");
    }
    return value;
  }

  void skipSpaces() {
    while (position_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[position_]))) {
      ++position_;
    }
  }
  char peek() const { return position_ < text_.size() ? text_[position_] : '\0'; }
  void expect(char c) {
    skipSpaces();
    if (peek() != c) fail(std::string("no '") + c + "'");
    ++position_;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(context_ + ": the npy header has " + what + " at character " + std::to_string(position_) + ": " +
                text_);
  }

  const std::string& text_;
  const std::string& context_;
  std::size_t position_ = 0;
};

// ---- dtypes --------------------------------------------------------------------------

struct Dtype {
  NpyArray::Type type = NpyArray::Type::Float64;
  std::size_t item_size = 8;      // bytes per element
  std::size_t string_length = 0;  // characters per element for Unicode/Bytes
  bool big_endian = false;
};

Dtype parseDtype(const std::string& descr, const std::string& context) {
  auto unsupported = [&](const std::string& why) -> Error {
    return Error(context + ": unsupported dtype '" + descr + "'" + why +
                 " (supported: bool, int8..int64, uint8..uint64, float32, float64, "
                 "unicode <U n, bytes |S n)");
  };
  if (descr.size() < 2) throw unsupported("");
  Dtype dtype;
  std::size_t position = 0;
  const char order = descr[0];
  if (order == '<' || order == '>' || order == '|' || order == '=') {
    dtype.big_endian = order == '>' || (order == '=' && !hostIsLittleEndian());
    position = 1;
  }
  const char kind = descr[position];
  if (kind == 'O') throw unsupported(" (Python objects, which need pickle)");
  if (kind == 'c') throw unsupported(" (complex)");
  if (kind == 'M' || kind == 'm') throw unsupported(" (datetime)");
  const std::string digits = descr.substr(position + 1);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) {
    throw unsupported("");
  }
  // More digits than any item size numpy writes (strings of up to 10^9 - 1 characters).
  if (digits.size() > 9) throw unsupported(" (an item size of " + digits + ")");
  const std::size_t count = std::stoul(digits);
  using Type = NpyArray::Type;
  switch (kind) {
    case 'b':
      if (count != 1) throw unsupported("");
      dtype.type = Type::Bool;
      break;
    case '?':
      dtype.type = Type::Bool;
      break;
    case 'i':
    case 'u': {
      const bool is_signed = kind == 'i';
      if (count == 1) dtype.type = is_signed ? Type::Int8 : Type::UInt8;
      else if (count == 2) dtype.type = is_signed ? Type::Int16 : Type::UInt16;
      else if (count == 4) dtype.type = is_signed ? Type::Int32 : Type::UInt32;
      else if (count == 8) dtype.type = is_signed ? Type::Int64 : Type::UInt64;
      else throw unsupported("");
      break;
    }
    case 'f':
      if (count == 4) dtype.type = Type::Float32;
      else if (count == 8) dtype.type = Type::Float64;
      else throw unsupported(count == 2 ? " (float16)" : "");
      break;
    case 'U':
      dtype.type = Type::Unicode;
      dtype.string_length = count;
      dtype.item_size = 4 * count;
      return dtype;
    case 'S':
    case 'a':
      dtype.type = Type::Bytes;
      dtype.string_length = count;
      dtype.item_size = count;
      return dtype;
    default:
      throw unsupported("");
  }
  dtype.item_size = kind == '?' ? 1 : count;
  return dtype;
}

std::string dtypeDescr(const NpyArray& array, std::size_t string_length) {
  using Type = NpyArray::Type;
  switch (array.type) {
    case Type::Bool:
      return "|b1";
    case Type::Int8:
      return "|i1";
    case Type::Int16:
      return "<i2";
    case Type::Int32:
      return "<i4";
    case Type::Int64:
      return "<i8";
    case Type::UInt8:
      return "|u1";
    case Type::UInt16:
      return "<u2";
    case Type::UInt32:
      return "<u4";
    case Type::UInt64:
      return "<u8";
    case Type::Float32:
      return "<f4";
    case Type::Float64:
      return "<f8";
    case Type::Unicode:
      return "<U" + std::to_string(string_length);
    case Type::Bytes:
      return "|S" + std::to_string(string_length);
  }
  return "";
}

std::size_t numericItemSize(NpyArray::Type type) {
  using Type = NpyArray::Type;
  switch (type) {
    case Type::Bool:
    case Type::Int8:
    case Type::UInt8:
      return 1;
    case Type::Int16:
    case Type::UInt16:
      return 2;
    case Type::Int32:
    case Type::UInt32:
    case Type::Float32:
      return 4;
    default:
      return 8;
  }
}

std::string dtypeDisplayName(const Dtype& dtype) {
  if (dtype.type == NpyArray::Type::Unicode) return "unicode U" + std::to_string(dtype.string_length);
  if (dtype.type == NpyArray::Type::Bytes) return "bytes S" + std::to_string(dtype.string_length);
  return npyTypeName(dtype.type);
}

// ---- element conversion --------------------------------------------------------------

// Copies `size` bytes from `source` into `target` in host byte order.
void copyInHostOrder(const char* source, std::size_t size, bool big_endian, unsigned char* target) {
  std::memcpy(target, source, size);
  if (big_endian == hostIsLittleEndian()) {
    for (std::size_t i = 0; i < size / 2; ++i) std::swap(target[i], target[size - 1 - i]);
  }
}

template <typename T>
double readAs(const char* source, bool big_endian) {
  unsigned char buffer[sizeof(T)];
  copyInHostOrder(source, sizeof(T), big_endian, buffer);
  T value;
  std::memcpy(&value, buffer, sizeof(T));
  return static_cast<double>(value);
}

double readNumber(const char* source, const Dtype& dtype) {
  using Type = NpyArray::Type;
  switch (dtype.type) {
    case Type::Bool:
      return *source != 0 ? 1.0 : 0.0;
    case Type::Int8:
      return readAs<std::int8_t>(source, false);
    case Type::Int16:
      return readAs<std::int16_t>(source, dtype.big_endian);
    case Type::Int32:
      return readAs<std::int32_t>(source, dtype.big_endian);
    case Type::Int64:
      return readAs<std::int64_t>(source, dtype.big_endian);
    case Type::UInt8:
      return readAs<std::uint8_t>(source, false);
    case Type::UInt16:
      return readAs<std::uint16_t>(source, dtype.big_endian);
    case Type::UInt32:
      return readAs<std::uint32_t>(source, dtype.big_endian);
    case Type::UInt64:
      return readAs<std::uint64_t>(source, dtype.big_endian);
    case Type::Float32:
      return readAs<float>(source, dtype.big_endian);
    case Type::Float64:
      return readAs<double>(source, dtype.big_endian);
    default:
      return 0.0;
  }
}

void appendUtf8(std::uint32_t code_point, std::string& text) {
  if (code_point < 0x80) {
    text += static_cast<char>(code_point);
  } else if (code_point < 0x800) {
    text += static_cast<char>(0xC0 | (code_point >> 6));
    text += static_cast<char>(0x80 | (code_point & 0x3F));
  } else if (code_point < 0x10000) {
    text += static_cast<char>(0xE0 | (code_point >> 12));
    text += static_cast<char>(0x80 | ((code_point >> 6) & 0x3F));
    text += static_cast<char>(0x80 | (code_point & 0x3F));
  } else {
    text += static_cast<char>(0xF0 | (code_point >> 18));
    text += static_cast<char>(0x80 | ((code_point >> 12) & 0x3F));
    text += static_cast<char>(0x80 | ((code_point >> 6) & 0x3F));
    text += static_cast<char>(0x80 | (code_point & 0x3F));
  }
}

std::string readString(const char* source, const Dtype& dtype, std::size_t index, const std::string& context) {
  std::string text;
  if (dtype.type == NpyArray::Type::Bytes) {
    text.assign(source, dtype.string_length);
  } else {
    for (std::size_t c = 0; c < dtype.string_length; ++c) {
      unsigned char buffer[4];
      copyInHostOrder(source + 4 * c, 4, dtype.big_endian, buffer);
      std::uint32_t code_point;
      std::memcpy(&code_point, buffer, 4);
      if (code_point > 0x10FFFF || (code_point >= 0xD800 && code_point <= 0xDFFF)) {
        throw Error(context + ": element " + std::to_string(index) + " holds an invalid unicode code point " +
                    std::to_string(code_point));
      }
      if (code_point == 0) break;  // numpy pads with NULs
      appendUtf8(code_point, text);
    }
  }
  // numpy strips trailing NULs from fixed-length strings.
  const std::size_t end = text.find_last_not_of('\0');
  text.resize(end == std::string::npos ? 0 : end + 1);
  return text;
}

// Decodes UTF-8 to code points; throws on malformed input.
std::vector<std::uint32_t> utf8CodePoints(const std::string& text, const std::string& context) {
  std::vector<std::uint32_t> code_points;
  for (std::size_t i = 0; i < text.size();) {
    const auto lead = static_cast<unsigned char>(text[i]);
    std::size_t length = lead < 0x80           ? 1
                         : (lead >> 5) == 0x6  ? 2
                         : (lead >> 4) == 0xE  ? 3
                         : (lead >> 3) == 0x1E ? 4
                                               : 0;
    if (length == 0 || i + length > text.size()) throw Error(context + " is not valid UTF-8");
    std::uint32_t code_point = length == 1 ? lead : lead & (0x7F >> length);
    for (std::size_t k = 1; k < length; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      if ((next & 0xC0) != 0x80) throw Error(context + " is not valid UTF-8");
      code_point = (code_point << 6) | (next & 0x3F);
    }
    code_points.push_back(code_point);
    i += length;
  }
  return code_points;
}

// The C-order index of each Fortran-order element position.
std::vector<std::size_t> fortranToCOrder(const std::vector<std::size_t>& shape, std::size_t size) {
  std::vector<std::size_t> c_index(size);
  std::vector<std::size_t> c_strides(shape.size(), 1);
  for (std::size_t d = shape.size(); d-- > 1;) c_strides[d - 1] = c_strides[d] * shape[d];
  std::vector<std::size_t> counter(shape.size(), 0);
  for (std::size_t f = 0; f < size; ++f) {
    std::size_t index = 0;
    for (std::size_t d = 0; d < shape.size(); ++d) index += counter[d] * c_strides[d];
    c_index[f] = index;
    // Fortran order: the first dimension varies fastest.
    for (std::size_t d = 0; d < shape.size(); ++d) {
      if (++counter[d] < shape[d]) break;
      counter[d] = 0;
    }
  }
  return c_index;
}

template <typename T>
void appendAs(double value, std::string& bytes) {
  const T typed = static_cast<T>(value);
  char buffer[sizeof(T)];
  std::memcpy(buffer, &typed, sizeof(T));
  if (!hostIsLittleEndian()) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(buffer[i], buffer[sizeof(T) - 1 - i]);
  }
  bytes.append(buffer, sizeof(T));
}

// Throws unless `value` is an integer in [low, high].
void checkIntegral(double value, double low, double high, std::size_t index, const NpyArray& array,
                   const std::string& name) {
  if (!(value >= low && value <= high) || std::floor(value) != value) {
    std::ostringstream message;
    message.precision(17);
    message << "array '" << name << "': value " << value << " at element " << index << " is not representable as "
            << npyTypeName(array.type);
    throw Error(message.str());
  }
}

void appendNumber(double value, std::size_t index, const NpyArray& array, const std::string& name, std::string& bytes) {
  using Type = NpyArray::Type;
  constexpr double kTwo63 = 9223372036854775808.0;
  constexpr double kTwo64 = 18446744073709551616.0;
  switch (array.type) {
    case Type::Bool:
      if (value != 0.0 && value != 1.0) checkIntegral(value, 0, 1, index, array, name);
      bytes += static_cast<char>(value != 0.0 ? 1 : 0);
      return;
    case Type::Int8:
      checkIntegral(value, -128, 127, index, array, name);
      appendAs<std::int8_t>(value, bytes);
      return;
    case Type::Int16:
      checkIntegral(value, -32768, 32767, index, array, name);
      appendAs<std::int16_t>(value, bytes);
      return;
    case Type::Int32:
      checkIntegral(value, -2147483648.0, 2147483647.0, index, array, name);
      appendAs<std::int32_t>(value, bytes);
      return;
    case Type::Int64:
      // The largest double below 2^63 is the top of the exactly convertible range.
      checkIntegral(value, -kTwo63, std::nextafter(kTwo63, 0.0), index, array, name);
      appendAs<std::int64_t>(value, bytes);
      return;
    case Type::UInt8:
      checkIntegral(value, 0, 255, index, array, name);
      appendAs<std::uint8_t>(value, bytes);
      return;
    case Type::UInt16:
      checkIntegral(value, 0, 65535, index, array, name);
      appendAs<std::uint16_t>(value, bytes);
      return;
    case Type::UInt32:
      checkIntegral(value, 0, 4294967295.0, index, array, name);
      appendAs<std::uint32_t>(value, bytes);
      return;
    case Type::UInt64:
      checkIntegral(value, 0, std::nextafter(kTwo64, 0.0), index, array, name);
      appendAs<std::uint64_t>(value, bytes);
      return;
    case Type::Float32:
      appendAs<float>(value, bytes);
      return;
    case Type::Float64:
      appendAs<double>(value, bytes);
      return;
    default:
      return;
  }
}

}  // namespace

std::size_t NpyArray::size() const {
  std::size_t count = 1;
  for (std::size_t dimension : shape) count *= dimension;
  return count;
}

std::string npyTypeName(NpyArray::Type type) {
  using Type = NpyArray::Type;
  switch (type) {
    case Type::Bool:
      return "bool";
    case Type::Int8:
      return "int8";
    case Type::Int16:
      return "int16";
    case Type::Int32:
      return "int32";
    case Type::Int64:
      return "int64";
    case Type::UInt8:
      return "uint8";
    case Type::UInt16:
      return "uint16";
    case Type::UInt32:
      return "uint32";
    case Type::UInt64:
      return "uint64";
    case Type::Float32:
      return "float32";
    case Type::Float64:
      return "float64";
    case Type::Unicode:
      return "unicode";
    case Type::Bytes:
      return "bytes";
  }
  return "unknown";
}

std::string npyShapeString(const std::vector<std::size_t>& shape) {
  if (shape.empty()) return "scalar";
  std::string text;
  for (std::size_t d = 0; d < shape.size(); ++d) {
    if (d > 0) text += "x";
    text += std::to_string(shape[d]);
  }
  return text;
}

NpyArray decodeNpy(const std::string& bytes, const std::string& context) {
  if (bytes.size() < kMagicLength + 4 || bytes.compare(0, kMagicLength, kMagic, kMagicLength) != 0) {
    throw Error(context +
                ": not a .npy array (bad magic: the data does not start with "
                "\"\\x93NUMPY\")");
  }
  const auto major = static_cast<unsigned char>(bytes[6]);
  const auto minor = static_cast<unsigned char>(bytes[7]);
  std::size_t header_length = 0;
  std::size_t header_start = 0;
  auto byteAt = [&](std::size_t i) { return static_cast<std::size_t>(static_cast<unsigned char>(bytes[i])); };
  if (major == 1) {
    header_length = byteAt(8) | (byteAt(9) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw Error(context + ": the .npy data ends inside its header");
    header_length = byteAt(8) | (byteAt(9) << 8) | (byteAt(10) << 16) | (byteAt(11) << 24);
    header_start = 12;
  } else {
    throw Error(context + ": unsupported .npy format version " + std::to_string(major) + "." + std::to_string(minor) +
                " (supported: 1.0, 2.0, 3.0)");
  }
  if (header_start + header_length > bytes.size()) {
    throw Error(context + ": the .npy header says it is " + std::to_string(header_length) +
                " bytes long but the member has only " + std::to_string(bytes.size() - header_start) +
                " bytes after the preamble");
  }
  const std::string header = bytes.substr(header_start, header_length);
  std::map<std::string, Literal> entries = HeaderParser(header, context).parseDict();

  auto entry = [&](const std::string& key) -> const Literal& {
    auto found = entries.find(key);
    if (found == entries.end()) throw Error(context + ": the npy header has no '" + key + "': " + header);
    return found->second;
  };
  const Literal& descr = entry("descr");
  if (descr.kind != Literal::Kind::String) {
    throw Error(context +
                ": unsupported dtype (a structured dtype with fields); only plain "
                "numeric and string arrays are supported");
  }
  const Literal& fortran_order = entry("fortran_order");
  const Literal& shape_literal = entry("shape");
  if (fortran_order.kind != Literal::Kind::Boolean) {
    throw Error(context + ": the npy header's 'fortran_order' is not True or False: " + header);
  }
  if (shape_literal.kind != Literal::Kind::Sequence) {
    throw Error(context + ": the npy header's 'shape' is not a tuple: " + header);
  }
  const Dtype dtype = parseDtype(descr.text, context);

  NpyArray array;
  array.type = dtype.type;
  array.string_length = dtype.string_length;
  for (const Literal& dimension : shape_literal.items) {
    if (dimension.kind != Literal::Kind::Integer || dimension.integer < 0) {
      throw Error(context +
                  ": the npy header's 'shape' holds something other than a "
                  "non-negative integer: " +
                  header);
    }
    array.shape.push_back(static_cast<std::size_t>(dimension.integer));
  }

  // The element count, refused when it overflows (it then cannot fit in memory, and a
  // wrapped product could match the data's length); a zero dimension makes it 0 whatever
  // the others are.
  const bool empty = std::find(array.shape.begin(), array.shape.end(), 0) != array.shape.end();
  std::size_t product = 1;
  for (std::size_t dimension : array.shape) {
    if (!empty && product > std::numeric_limits<std::size_t>::max() / dimension) {
      throw Error(context + ": the npy header's shape " + npyShapeString(array.shape) +
                  " has more elements than a computer's memory can hold");
    }
    product *= dimension;
  }
  const std::size_t size = array.size();
  // Strings of no characters take no bytes, so the data's length cannot bound their count.
  if (dtype.item_size == 0 && size > 0) {
    throw Error(context + ": unsupported dtype '" + descr.text + "' (strings of no characters) for " +
                std::to_string(size) + " elements");
  }
  const std::size_t data_start = header_start + header_length;
  const std::size_t data_length = bytes.size() - data_start;
  // Guard the multiplication against overflow from absurd shapes.
  const bool too_big = dtype.item_size != 0 && size > std::numeric_limits<std::size_t>::max() / dtype.item_size;
  const std::size_t expected = too_big ? 0 : size * dtype.item_size;
  if (too_big || expected != data_length) {
    throw Error(context + ": header says " + npyShapeString(array.shape) + " " + dtypeDisplayName(dtype) + " = " +
                (too_big ? std::string("too many") : std::to_string(expected)) + " bytes but the member has " +
                std::to_string(data_length) + " bytes");
  }

  std::vector<std::size_t> target_index;
  if (fortran_order.boolean && array.shape.size() > 1) target_index = fortranToCOrder(array.shape, size);
  auto targetOf = [&](std::size_t i) { return target_index.empty() ? i : target_index[i]; };

  const char* data = bytes.data() + data_start;
  if (array.isString()) {
    array.strings.resize(size);
    for (std::size_t i = 0; i < size; ++i) {
      array.strings[targetOf(i)] = readString(data + i * dtype.item_size, dtype, i, context);
    }
  } else {
    array.numbers.resize(size);
    for (std::size_t i = 0; i < size; ++i) {
      array.numbers[targetOf(i)] = readNumber(data + i * dtype.item_size, dtype);
    }
  }
  return array;
}

std::string encodeNpy(const NpyArray& array, const std::string& name) {
  const std::size_t size = array.size();
  const std::size_t count = array.isString() ? array.strings.size() : array.numbers.size();
  if (count != size) {
    throw Error("array '" + name + "': shape " + npyShapeString(array.shape) + " has " + std::to_string(size) +
                " elements but " + std::to_string(count) + (array.isString() ? " strings" : " numbers") +
                " were given");
  }
  if (array.isString() && !array.numbers.empty()) {
    throw Error("array '" + name + "' is of type " + npyTypeName(array.type) + " but holds numbers");
  }
  if (!array.isString() && !array.strings.empty()) {
    throw Error("array '" + name + "' is of type " + npyTypeName(array.type) + " but holds strings");
  }

  // Unicode elements are converted once to code points, which also fixes the length.
  std::vector<std::vector<std::uint32_t>> code_points;
  std::size_t string_length = array.string_length;
  if (array.isString()) {
    std::size_t longest = 1;
    for (std::size_t i = 0; i < size; ++i) {
      std::size_t length = array.strings[i].size();
      if (array.type == NpyArray::Type::Unicode) {
        code_points.push_back(utf8CodePoints(array.strings[i], "array '" + name + "': string " + std::to_string(i)));
        length = code_points.back().size();
      }
      longest = std::max(longest, length);
    }
    if (string_length == 0) {
      string_length = longest;
    } else if (longest > string_length) {
      throw Error("array '" + name + "': a string of " + std::to_string(longest) +
                  " characters does not fit the declared length " + std::to_string(string_length));
    }
  }

  std::string header = "{'descr': '" + dtypeDescr(array, string_length) + "', 'fortran_order': False, 'shape': (";
  for (std::size_t dimension : array.shape) header += std::to_string(dimension) + ", ";
  if (array.shape.size() > 1) header.resize(header.size() - 2);  // (2, 3) but (2,)
  else if (array.shape.size() == 1) header.resize(header.size() - 1);
  header += "), }";
  // Version 1.0 has a 16-bit header length; longer headers need 2.0.
  std::size_t preamble = kMagicLength + 2 + 2;
  const std::size_t padded_1 = (preamble + header.size() + 1 + 63) / 64 * 64 - preamble;
  const bool version_2 = padded_1 > 65535;
  if (version_2) preamble += 2;
  const std::size_t padded = (preamble + header.size() + 1 + 63) / 64 * 64 - preamble;
  header.append(padded - header.size() - 1, ' ');
  header += '\n';

  std::string bytes(kMagic, kMagicLength);
  bytes += static_cast<char>(version_2 ? 2 : 1);
  bytes += static_cast<char>(0);
  for (std::size_t b = 0; b < (version_2 ? 4u : 2u); ++b) {
    bytes += static_cast<char>((header.size() >> (8 * b)) & 0xFF);
  }
  bytes += header;

  if (array.type == NpyArray::Type::Unicode) {
    bytes.reserve(bytes.size() + size * 4 * string_length);
    for (const auto& element : code_points) {
      for (std::size_t c = 0; c < string_length; ++c) {
        appendAs<std::uint32_t>(c < element.size() ? element[c] : 0, bytes);
      }
    }
  } else if (array.type == NpyArray::Type::Bytes) {
    for (const std::string& element : array.strings) {
      bytes += element;
      bytes.append(string_length - element.size(), '\0');
    }
  } else {
    bytes.reserve(bytes.size() + size * numericItemSize(array.type));
    for (std::size_t i = 0; i < size; ++i) appendNumber(array.numbers[i], i, array, name, bytes);
  }
  return bytes;
}

}  // namespace humanfit
