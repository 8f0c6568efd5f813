// PLY reader and writer (ascii, binary_little_endian, binary_big_endian). The reader reads
// the whole file once, parses the header, then decodes each element record by record
// straight from the buffer (memcpy plus byte swap for binary; std::from_chars for ascii).

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

#include "humanfit/core/error.h"
#include "mesh_formats.h"
#include "text_parsing.h"
#include "text_writing.h"

namespace humanfit::detail {
namespace {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

bool plyTypeFromName(std::string_view name, PlyType& type) {
  static const std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [type_name, value] : kNames) {
    if (type_name == name) {
      type = value;
      return true;
    }
  }
  return false;
}

std::size_t plyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

bool isIntegerType(PlyType type) { return type != PlyType::Float32 && type != PlyType::Float64; }

bool hostIsLittleEndian() {
  const std::uint16_t one = 1;
  unsigned char first_byte;
  std::memcpy(&first_byte, &one, 1);
  return first_byte == 1;
}

template <typename T>
T loadValue(const char* bytes, bool swap) {
  T value;
  if (swap) {
    char reversed[sizeof(T)];
    std::reverse_copy(bytes, bytes + sizeof(T), reversed);
    std::memcpy(&value, reversed, sizeof(T));
  } else {
    std::memcpy(&value, bytes, sizeof(T));
  }
  return value;
}

double decodeValue(const char* bytes, PlyType type, bool swap) {
  switch (type) {
    case PlyType::Int8:
      return loadValue<std::int8_t>(bytes, false);
    case PlyType::UInt8:
      return loadValue<std::uint8_t>(bytes, false);
    case PlyType::Int16:
      return loadValue<std::int16_t>(bytes, swap);
    case PlyType::UInt16:
      return loadValue<std::uint16_t>(bytes, swap);
    case PlyType::Int32:
      return loadValue<std::int32_t>(bytes, swap);
    case PlyType::UInt32:
      return loadValue<std::uint32_t>(bytes, swap);
    case PlyType::Float32:
      return loadValue<float>(bytes, swap);
    case PlyType::Float64:
      return loadValue<double>(bytes, swap);
  }
  return 0.0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  // the item type for a list
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
};

// "vertex 5", "face 17", "'edge' element 3".
// A value from the file, for a message: an integer as one, anything else (a fraction, NaN,
// a value beyond long long) as the stream writes it.
std::string numberText(double value) {
  if (std::abs(value) < 1e18 && value == std::floor(value)) return std::to_string(static_cast<long long>(value));
  std::ostringstream text;
  text << value;
  return text.str();
}

std::string recordName(const PlyElement& element, long long index) {
  if (element.name == "vertex" || element.name == "face") return element.name + " " + std::to_string(index);
  return "'" + element.name + "' element " + std::to_string(index);
}

// "100 vertices", "100 faces", "100 'edge' elements".
std::string recordCount(const PlyElement& element, long long count) {
  const std::string number = std::to_string(count);
  if (element.name == "vertex") return number + (count == 1 ? " vertex" : " vertices");
  if (element.name == "face") return number + (count == 1 ? " face" : " faces");
  return number + " '" + element.name + "' elements";
}

// Reads the header lines up to and including end_header; `file` is left at the body.
PlyHeader parsePlyHeader(const std::string& path, FileReader& reader) {
  std::string_view line;
  std::vector<std::string_view> words;
  if (!reader.nextLine(line) || (splitWords(line, words), words.size() != 1 || words[0] != "ply")) {
    failInFile(path, "not a PLY file: the first line is not 'ply'");
  }
  PlyHeader header;
  bool has_format = false;
  bool has_end = false;
  while (!has_end && reader.nextLine(line)) {
    splitWords(line, words);
    if (words.empty()) continue;
    const std::string_view keyword = words[0];
    const int line_number = reader.lineNumber();
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") {
      has_end = true;
    } else if (keyword == "format") {
      if (words.size() != 3) failAtLine(path, line_number, "expected 'format <encoding> 1.0'");
      if (words[1] == "ascii") {
        header.format = PlyFormat::Ascii;
      } else if (words[1] == "binary_little_endian") {
        header.format = PlyFormat::BinaryLittleEndian;
      } else if (words[1] == "binary_big_endian") {
        header.format = PlyFormat::BinaryBigEndian;
      } else {
        failAtLine(
            path, line_number,
            "unknown PLY format " + quoted(words[1]) + " (expected ascii, binary_little_endian or binary_big_endian)");
      }
      if (words[2] != "1.0" && words[2] != "1") {
        failAtLine(path, line_number, "unsupported PLY version " + quoted(words[2]) + " (expected 1.0)");
      }
      has_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      if (words.size() != 3 || !parseInteger(words[2], element.count) || element.count < 0) {
        failAtLine(path, line_number, "expected 'element <name> <count>' with a non-negative count");
      }
      element.name = std::string(words[1]);
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) failAtLine(path, line_number, "a property comes before any element");
      PlyProperty property;
      std::string_view type_name;
      if (words.size() >= 2 && words[1] == "list") {
        if (words.size() != 5)
          failAtLine(path, line_number, "expected 'property list <count type> <item type> <name>'");
        if (!plyTypeFromName(words[2], property.count_type) || !isIntegerType(property.count_type)) {
          failAtLine(path, line_number, "the list count type " + quoted(words[2]) + " is not a PLY integer type");
        }
        property.is_list = true;
        type_name = words[3];
        property.name = std::string(words[4]);
      } else {
        if (words.size() != 3) failAtLine(path, line_number, "expected 'property <type> <name>'");
        type_name = words[1];
        property.name = std::string(words[2]);
      }
      if (!plyTypeFromName(type_name, property.type)) {
        failAtLine(path, line_number, "unknown property type " + quoted(type_name));
      }
      PlyElement& element = header.elements.back();
      for (const PlyProperty& existing : element.properties) {
        if (existing.name == property.name) {
          failAtLine(path, line_number,
                     "element '" + element.name + "' has two properties named '" + property.name + "'");
        }
      }
      element.properties.push_back(std::move(property));
    } else {
      failAtLine(path, line_number, "unknown PLY header keyword " + quoted(keyword));
    }
  }
  if (!has_end) failInFile(path, "the PLY header has no 'end_header' line");
  if (!has_format) failInFile(path, "the PLY header has no 'format' line");
  return header;
}

enum class VertexRole { Coordinate, Normal, Red, Green, Blue, Scalar, Ignored };

// Where one vertex property goes: role, its type and size in a binary record, and for
// values that are stored as doubles, the first target entry and the step between rows.
struct VertexSlot {
  VertexRole role = VertexRole::Ignored;
  PlyType type = PlyType::Float32;
  std::size_t offset = 0;  // in a binary record, when all properties have a fixed size
  double* target = nullptr;
  Eigen::Index stride = 0;
};

// How the records of one element are used: vertex properties go to their slots, the face
// index list becomes polygons, anything else is skipped.
struct ElementPlan {
  enum class Kind { Vertex, Face, Skipped } kind = Kind::Skipped;
  std::vector<VertexSlot> slots;  // per property (Vertex)
  int face_index_property = -1;   // (Face)
  bool fixed_size = true;         // no list property
  std::size_t record_size = 0;    // bytes per binary record, when fixed_size
};

bool nextDataLine(FileReader& file, std::string_view& line) {
  while (file.nextLine(line)) {
    if (!isBlank(line)) return true;
  }
  return false;
}

// Decodes the body of a PLY file into MeshFileData.
class PlyBodyReader {
 public:
  PlyBodyReader(const std::string& path, const PlyHeader& header, std::uintmax_t file_size, MeshFileData& data)
      : path_(path), header_(header), file_size_(file_size), data_(data) {
    planElements();
  }

  void readBinary(FileReader& file) {
    const bool swap = (header_.format == PlyFormat::BinaryLittleEndian) != hostIsLittleEndian();
    for (std::size_t element_index = 0; element_index < header_.elements.size(); ++element_index) {
      const PlyElement& element = header_.elements[element_index];
      const ElementPlan& plan = plans_[element_index];
      if (plan.fixed_size) {
        readFixedSizeRecords(element, plan, file, swap);
      } else if (plan.kind == ElementPlan::Kind::Face && element.properties.size() == 1 &&
                 element.properties[0].count_type == PlyType::UInt8 &&
                 (element.properties[0].type == PlyType::Int32 || element.properties[0].type == PlyType::UInt32)) {
        readTypicalFaces(element, file, swap);
      } else {
        readVariableSizeRecords(element, plan, file, swap);
      }
    }
    const std::size_t extra = file.skipToEnd();
    if (extra > 0) {
      failInFile(path_, "has " + std::to_string(extra) +
                            " bytes of data after the last element the header declares (does a count in the header not "
                            "match the data?)");
    }
  }

  void readAscii(FileReader& file) {
    std::string_view line;
    std::vector<std::string_view> words;
    for (std::size_t element_index = 0; element_index < header_.elements.size(); ++element_index) {
      const PlyElement& element = header_.elements[element_index];
      const ElementPlan& plan = plans_[element_index];
      for (long long row = 0; row < element.count; ++row) {
        if (!nextDataLine(file, line)) {
          failInFile(path_, "the file ended after " + std::to_string(row) + " of " +
                                recordCount(element, element.count) + " (line " + std::to_string(file.lineNumber()) +
                                ")");
        }
        const int line_number = file.lineNumber();
        splitWords(line, words);
        std::size_t word = 0;
        polygon_.clear();
        for (std::size_t property_index = 0; property_index < element.properties.size(); ++property_index) {
          const PlyProperty& property = element.properties[property_index];
          if (!property.is_list) {
            const double value = parseAsciiValue(words, word, property, property.type, element, row, line_number);
            if (plan.kind == ElementPlan::Kind::Vertex) storeVertexValue(plan.slots[property_index], row, value);
            continue;
          }
          const double list_length =
              parseAsciiValue(words, word, property, property.count_type, element, row, line_number);
          if (list_length < 0) failAtLine(path_, line_number, recordName(element, row) + " has a negative list length");
          if (list_length > static_cast<double>(words.size() - word)) {
            failAtLine(path_, line_number,
                       recordName(element, row) + " has too few values (its list '" + property.name + "' declares " +
                           std::to_string(static_cast<long long>(std::min(list_length, 1e15))) + " items)");
          }
          const bool is_face_indices =
              plan.kind == ElementPlan::Kind::Face && static_cast<int>(property_index) == plan.face_index_property;
          for (long long item = 0; item < static_cast<long long>(list_length); ++item) {
            const double value = parseAsciiValue(words, word, property, property.type, element, row, line_number);
            if (is_face_indices) addCorner(value, row);
          }
        }
        if (word != words.size()) {
          failAtLine(path_, line_number,
                     recordName(element, row) + " has " + std::to_string(words.size() - word) +
                         " more values than its properties declare");
        }
        if (plan.kind == ElementPlan::Kind::Face) addPolygon(row);
      }
    }
    if (nextDataLine(file, line)) {
      failAtLine(path_, file.lineNumber(),
                 "extra data after the last element the header declares (does a count in the header not match the "
                 "data?)");
    }
  }

  // Moves the triangles into the output.
  void finish() { data_.faces = triangles_.finish(); }

 private:
  void planElements() {
    const PlyElement* vertex_element = nullptr;
    for (const PlyElement& element : header_.elements) {
      if (element.name == "vertex") {
        if (vertex_element) failInFile(path_, "the PLY header declares two 'vertex' elements");
        vertex_element = &element;
      }
    }
    if (!vertex_element) failInFile(path_, "the PLY header has no 'vertex' element");
    if (vertex_element->count > std::numeric_limits<int>::max()) {
      failInFile(path_, "has " + std::to_string(vertex_element->count) + " vertices, more than humanfit supports");
    }
    vertex_count_ = vertex_element->count;
    refuseCountsTheFileCannotHold(*vertex_element);
    bool has_face_element = false;
    for (const PlyElement& element : header_.elements) {
      ElementPlan plan;
      for (const PlyProperty& property : element.properties) {
        plan.fixed_size = plan.fixed_size && !property.is_list;
        plan.record_size += plyTypeSize(property.type);
      }
      if (&element == vertex_element) {
        planVertexElement(element, plan);
      } else if (element.name == "face" && !has_face_element) {
        has_face_element = true;
        plan.kind = ElementPlan::Kind::Face;
        for (std::size_t index = 0; index < element.properties.size(); ++index) {
          const PlyProperty& property = element.properties[index];
          if (property.name == "vertex_indices" || property.name == "vertex_index") {
            if (!property.is_list) failInFile(path_, "the 'face' property '" + property.name + "' is not a list");
            plan.face_index_property = static_cast<int>(index);
          }
        }
        if (plan.face_index_property < 0) {
          if (element.count > 0) failInFile(path_, "the 'face' element has no 'vertex_indices' list property");
          plan.kind = ElementPlan::Kind::Skipped;
        }
        // at least 4 bytes per face (a count and 3 one-byte indices)
        triangles_.reserve(static_cast<Eigen::Index>(std::min<std::uintmax_t>(element.count, file_size_ / 4)));
      }
      plans_.push_back(std::move(plan));
    }
  }

  // A corrupt count must not make us allocate far more than the file can hold. Before the
  // vertex arrays (8 bytes per vertex and property) are allocated, when they would take more
  // than kCheckedAllocation bytes, the records the header declares must fit in the file, each
  // taking at least its binary size (a list: its count alone) or, in ascii, 2 bytes per
  // property (one digit and a separator). Smaller files are read, and a truncated one is
  // reported at the record where it ends.
  void refuseCountsTheFileCannotHold(const PlyElement& vertex_element) const {
    constexpr long double kCheckedAllocation = 1 << 20;
    const long double vertex_bytes =
        static_cast<long double>(vertex_element.count) * 8 *
        static_cast<long double>(std::max<std::size_t>(3, vertex_element.properties.size()));
    if (vertex_bytes <= kCheckedAllocation) return;
    long double minimum_bytes = 0;
    for (const PlyElement& element : header_.elements) {
      std::size_t record_bytes = 0;
      for (const PlyProperty& property : element.properties) {
        if (header_.format == PlyFormat::Ascii) record_bytes += 2;
        else record_bytes += plyTypeSize(property.is_list ? property.count_type : property.type);
      }
      minimum_bytes += static_cast<long double>(element.count) * static_cast<long double>(record_bytes);
      if (minimum_bytes > static_cast<long double>(file_size_) + 1) {
        failInFile(path_,
                   "the header declares " + recordCount(element, element.count) + " but the file has only " +
                       std::to_string(file_size_) + " bytes, fewer than the " +
                       std::to_string(static_cast<unsigned long long>(std::min<long double>(minimum_bytes, 1e19L))) +
                       " its elements take at least (is it truncated, or a count wrong?)");
      }
    }
  }

  void planVertexElement(const PlyElement& element, ElementPlan& plan) {
    plan.kind = ElementPlan::Kind::Vertex;
    static const std::string_view kNames[] = {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"};
    int present[9];
    std::fill(present, present + 9, -1);  // the property index of each standard name
    for (std::size_t index = 0; index < element.properties.size(); ++index) {
      const PlyProperty& property = element.properties[index];
      for (int name = 0; name < 9; ++name) {
        if (property.name == kNames[name]) {
          if (property.is_list) failInFile(path_, "the vertex property '" + property.name + "' is a list");
          present[name] = static_cast<int>(index);
        }
      }
    }
    for (int name = 0; name < 3; ++name) {
      if (present[name] < 0) {
        failInFile(path_, "the 'vertex' element has no '" + std::string(kNames[name]) + "' property");
      }
    }
    const bool has_normals = present[3] >= 0 || present[4] >= 0 || present[5] >= 0;
    const bool has_colors = present[6] >= 0 || present[7] >= 0 || present[8] >= 0;
    if (has_normals && (present[3] < 0 || present[4] < 0 || present[5] < 0)) {
      failInFile(path_, "the 'vertex' element has some but not all of the normal properties nx, ny, nz");
    }
    if (has_colors && (present[6] < 0 || present[7] < 0 || present[8] < 0)) {
      failInFile(path_, "the 'vertex' element has some but not all of the colour properties red, green, blue");
    }
    const Eigen::Index rows = static_cast<Eigen::Index>(element.count);
    PointCloud& cloud = data_.vertices;
    cloud.points.resize(rows, 3);
    if (has_normals) cloud.normals.resize(rows, 3);
    if (has_colors) cloud.colors.resize(rows, 3);

    // Column c of a row-major #rows by 3 array; no pointer for no rows (data() is then null).
    auto column = [rows](double* data, int c) { return rows > 0 ? data + c : nullptr; };
    std::size_t offset = 0;
    for (std::size_t index = 0; index < element.properties.size(); ++index) {
      const PlyProperty& property = element.properties[index];
      VertexSlot slot;
      slot.type = property.type;
      slot.offset = offset;
      offset += plyTypeSize(property.type);
      const int name = static_cast<int>(std::find(present, present + 9, static_cast<int>(index)) - present);
      if (name < 3) {
        slot.role = VertexRole::Coordinate;
        slot.target = column(cloud.points.data(), name);
        slot.stride = 3;
      } else if (name < 6) {
        slot.role = VertexRole::Normal;
        slot.target = column(cloud.normals.data(), name - 3);
        slot.stride = 3;
      } else if (name < 9) {
        slot.role = name == 6 ? VertexRole::Red : name == 7 ? VertexRole::Green : VertexRole::Blue;
      } else if (!property.is_list) {
        slot.role = VertexRole::Scalar;
        Eigen::VectorXd& values = cloud.scalars[property.name];
        values.resize(rows);
        slot.target = values.data();
        slot.stride = 1;
      }
      plan.slots.push_back(slot);
    }
  }

  void readFixedSizeRecords(const PlyElement& element, const ElementPlan& plan, FileReader& file, bool swap) {
    const std::size_t record_size = plan.record_size;
    if (record_size == 0) return;
    const long long records_per_batch = std::max<long long>(1, static_cast<long long>((1 << 20) / record_size));
    for (long long row = 0; row < element.count;) {
      const long long batch = std::min(records_per_batch, element.count - row);
      const std::size_t bytes = static_cast<std::size_t>(batch) * record_size;
      const std::size_t available = file.request(bytes);
      if (available < bytes) failTruncated(element, row + static_cast<long long>(available / record_size));
      if (plan.kind == ElementPlan::Kind::Vertex) {
        const char* records = file.data();
        for (long long record = 0; record < batch; ++record) {
          const char* bytes_of_record = records + static_cast<std::size_t>(record) * record_size;
          for (const VertexSlot& slot : plan.slots) {
            storeVertexValue(slot, row + record, decodeValue(bytes_of_record + slot.offset, slot.type, swap));
          }
        }
      }
      file.consume(bytes);
      row += batch;
    }
  }

  void readVariableSizeRecords(const PlyElement& element, const ElementPlan& plan, FileReader& file, bool swap) {
    constexpr std::size_t kItemsPerRequest = 1 << 16;
    for (long long row = 0; row < element.count; ++row) {
      polygon_.clear();
      for (std::size_t property_index = 0; property_index < element.properties.size(); ++property_index) {
        const PlyProperty& property = element.properties[property_index];
        if (!property.is_list) {
          const std::size_t value_size = plyTypeSize(property.type);
          if (file.request(value_size) < value_size) failTruncated(element, row);
          if (plan.kind == ElementPlan::Kind::Vertex) {
            storeVertexValue(plan.slots[property_index], row, decodeValue(file.data(), property.type, swap));
          }
          file.consume(value_size);
          continue;
        }
        const std::size_t count_size = plyTypeSize(property.count_type);
        if (file.request(count_size) < count_size) failTruncated(element, row);
        const double list_length = decodeValue(file.data(), property.count_type, swap);
        file.consume(count_size);
        if (list_length < 0) failInFile(path_, recordName(element, row) + " has a negative list length");
        const bool is_face_indices =
            plan.kind == ElementPlan::Kind::Face && static_cast<int>(property_index) == plan.face_index_property;
        const std::size_t item_size = plyTypeSize(property.type);
        // Long lists are read in pieces so that a corrupt length cannot ask for a huge buffer.
        for (std::size_t left = static_cast<std::size_t>(list_length); left > 0;) {
          const std::size_t items = std::min(left, kItemsPerRequest);
          const std::size_t bytes = items * item_size;
          if (file.request(bytes) < bytes) failTruncated(element, row);
          if (is_face_indices) {
            for (std::size_t item = 0; item < items; ++item) {
              addCorner(decodeValue(file.data() + item * item_size, property.type, swap), row);
            }
          }
          file.consume(bytes);
          left -= items;
        }
      }
      if (plan.kind == ElementPlan::Kind::Face) addPolygon(row);
    }
  }

  // The common face layout, "property list uchar int vertex_indices" alone, decoded
  // without per-value dispatch (the same checks as readVariableSizeRecords).
  void readTypicalFaces(const PlyElement& element, FileReader& file, bool swap) {
    constexpr std::size_t kRequestSize = 1 << 20;  // far more than the largest face, 1 + 255 * 4 bytes
    const bool is_unsigned = element.properties[0].type == PlyType::UInt32;
    for (long long row = 0; row < element.count;) {
      const std::size_t available = file.request(kRequestSize);
      const char* bytes = file.data();
      std::size_t used = 0;
      for (; row < element.count && used < available; ++row) {
        const std::size_t corner_count = static_cast<unsigned char>(bytes[used]);
        const std::size_t record_size = 1 + 4 * corner_count;
        if (used + record_size > available) break;
        polygon_.clear();
        for (std::size_t corner = 0; corner < corner_count; ++corner) {
          const char* index_bytes = bytes + used + 1 + 4 * corner;
          addCorner(is_unsigned ? static_cast<double>(loadValue<std::uint32_t>(index_bytes, swap))
                                : static_cast<double>(loadValue<std::int32_t>(index_bytes, swap)),
                    row);
        }
        addPolygon(row);
        used += record_size;
      }
      file.consume(used);
      if (used == 0 && row < element.count) failTruncated(element, row);  // less than one face left
    }
  }

  [[noreturn]] void failTruncated(const PlyElement& element, long long complete_records) const {
    failInFile(path_, "the binary data ended after " + std::to_string(complete_records) + " of " +
                          recordCount(element, element.count) + " (the file is truncated)");
  }

  double parseAsciiValue(const std::vector<std::string_view>& words, std::size_t& word, const PlyProperty& property,
                         PlyType type, const PlyElement& element, long long row, int line_number) const {
    if (word >= words.size()) {
      failAtLine(path_, line_number,
                 recordName(element, row) + " has too few values (property '" + property.name + "' is missing)");
    }
    double value;
    if (!parseDouble(words[word], value)) {
      failAtLine(path_, line_number,
                 "cannot parse " + quoted(words[word]) + " as a number (" + recordName(element, row) + ", property '" +
                     property.name + "')");
    }
    if (isIntegerType(type) && value != std::floor(value)) {
      failAtLine(path_, line_number,
                 recordName(element, row) + " property '" + property.name + "' is " + quoted(words[word]) +
                     " but its type is an integer type");
    }
    ++word;
    return value;
  }

  void storeVertexValue(const VertexSlot& slot, long long row, double value) {
    switch (slot.role) {
      case VertexRole::Coordinate:
      case VertexRole::Normal:
      case VertexRole::Scalar:
        slot.target[row * slot.stride] = value;
        break;
      case VertexRole::Red:
        data_.vertices.colors(row, 0) = colorByte(value, slot.type, row, "red");
        break;
      case VertexRole::Green:
        data_.vertices.colors(row, 1) = colorByte(value, slot.type, row, "green");
        break;
      case VertexRole::Blue:
        data_.vertices.colors(row, 2) = colorByte(value, slot.type, row, "blue");
        break;
      case VertexRole::Ignored:
        break;
    }
  }

  // Integer colours hold 0..255; floating-point colours 0..1 (clamped).
  unsigned char colorByte(double value, PlyType type, long long row, const char* channel) const {
    if (isIntegerType(type)) {
      if (!(value >= 0 && value <= 255)) {
        failInFile(path_, "vertex " + std::to_string(row) + " has " + channel + " = " + numberText(value) +
                              ", outside 0..255");
      }
      return static_cast<unsigned char>(value);
    }
    if (!(value > 0)) return 0;
    if (value >= 1) return 255;
    return static_cast<unsigned char>(std::lround(value * 255.0));
  }

  // Adds a vertex index to the current face, checking its range.
  void addCorner(double index, long long face) {
    if (!(index >= 0 && index < static_cast<double>(vertex_count_))) {
      failInFile(path_, "face " + std::to_string(face) + " refers to vertex " + numberText(index) + " but there are " +
                            std::to_string(vertex_count_) + " vertices");
    }
    polygon_.push_back(static_cast<int>(index));
  }

  void addPolygon(long long face) {
    if (polygon_.size() < 3) {
      failInFile(path_, "face " + std::to_string(face) + " has " + std::to_string(polygon_.size()) +
                            " vertices; a face needs at least 3");
    }
    triangles_.addPolygon(polygon_.data(), polygon_.size());
  }

  const std::string& path_;
  const PlyHeader& header_;
  std::uintmax_t file_size_;
  MeshFileData& data_;
  std::vector<ElementPlan> plans_;
  long long vertex_count_ = 0;
  std::vector<int> polygon_;  // the current face's vertex indices
  TriangleBuilder triangles_;
};

// Writes values into a byte buffer in the file's byte order.
class BinaryWriter {
 public:
  explicit BinaryWriter(bool swap) : swap_(swap) {}
  template <typename T>
  void put(T value) {
    const std::size_t start = buffer_.size();
    buffer_.resize(start + sizeof(T));
    std::memcpy(&buffer_[start], &value, sizeof(T));
    if (swap_) std::reverse(buffer_.begin() + static_cast<std::ptrdiff_t>(start), buffer_.end());
  }
  std::string& buffer() { return buffer_; }

 private:
  bool swap_;
  std::string buffer_;
};

// Throws when a finite value does not fit a PLY float (it would become infinite).
float checkedFloat(double value, const char* what, Eigen::Index row) {
  if (std::isfinite(value) && std::abs(value) > std::numeric_limits<float>::max()) {
    throw Error(std::string(what) + " of vertex " + std::to_string(row) + " is " + std::to_string(value) +
                ", too large for a PLY float; write with PlyValueType::Float64");
  }
  return static_cast<float>(value);
}

}  // namespace

MeshFileData readPly(const std::string& path, FileReader& file) {
  const PlyHeader header = parsePlyHeader(path, file);
  MeshFileData data;
  PlyBodyReader reader(path, header, file.fileSize(), data);
  if (header.format == PlyFormat::Ascii) {
    reader.readAscii(file);
  } else {
    reader.readBinary(file);
  }
  reader.finish();
  return data;
}

bool plyHasFaces(const std::string& path, FileReader& file) {
  const PlyHeader header = parsePlyHeader(path, file);
  return std::any_of(header.elements.begin(), header.elements.end(),
                     [](const PlyElement& element) { return element.name == "face" && element.count > 0; });
}

void writePly(const MeshFileView& mesh, const MeshWriteOptions& options, std::ostream& stream) {
  const Eigen::Index rows = mesh.vertices.rows();
  const bool with_normals = options.write_normals && mesh.normals.rows() > 0;
  const bool with_colors = options.write_colors && mesh.colors.rows() > 0;
  const bool with_faces = mesh.faces.rows() > 0;
  const bool use_double = options.ply_value_type == PlyValueType::Float64;
  const char* value_type = use_double ? "double" : "float";

  std::string header = "ply\nformat ";
  switch (options.ply_encoding) {
    case PlyEncoding::Ascii:
      header += "ascii";
      break;
    case PlyEncoding::BinaryLittleEndian:
      header += "binary_little_endian";
      break;
    case PlyEncoding::BinaryBigEndian:
      header += "binary_big_endian";
      break;
  }
  header += " 1.0\ncomment written by humanfit\nelement vertex " + std::to_string(rows) + "\n";
  for (const char* name : {"x", "y", "z"}) header += std::string("property ") + value_type + " " + name + "\n";
  if (with_normals) {
    for (const char* name : {"nx", "ny", "nz"}) header += std::string("property ") + value_type + " " + name + "\n";
  }
  if (with_colors) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto& [name, values] : mesh.scalars) header += std::string("property ") + value_type + " " + name + "\n";
  if (with_faces)
    header += "element face " + std::to_string(mesh.faces.rows()) + "\nproperty list uchar int vertex_indices\n";
  header += "end_header\n";
  stream.write(header.data(), static_cast<std::streamsize>(header.size()));

  if (options.ply_encoding == PlyEncoding::Ascii) {
    std::string text;
    const auto appendValue = [&](double value, const char* what, Eigen::Index row) {
      if (use_double) {
        appendNumber(text, value);
      } else {
        appendNumber(text, checkedFloat(value, what, row));
      }
    };
    for (Eigen::Index row = 0; row < rows; ++row) {
      for (int axis = 0; axis < 3; ++axis) {
        if (axis > 0) text += ' ';
        appendValue(mesh.vertices(row, axis), "a coordinate", row);
      }
      if (with_normals) {
        for (int axis = 0; axis < 3; ++axis) {
          text += ' ';
          appendValue(mesh.normals(row, axis), "the normal", row);
        }
      }
      if (with_colors) {
        appendColorRow(text, mesh.colors, row);
      }
      for (const auto& [name, values] : mesh.scalars) {
        text += ' ';
        appendValue(values(row), "a scalar", row);
      }
      text += '\n';
      flushBuffer(stream, text, false);
    }
    appendTriangleLines(stream, text, mesh.faces);
    flushBuffer(stream, text, true);
    return;
  }

  const bool swap = (options.ply_encoding == PlyEncoding::BinaryLittleEndian) != hostIsLittleEndian();
  BinaryWriter writer(swap);
  const auto putValue = [&](double value, const char* what, Eigen::Index row) {
    if (use_double) {
      writer.put(value);
    } else {
      writer.put(checkedFloat(value, what, row));
    }
  };
  for (Eigen::Index row = 0; row < rows; ++row) {
    for (int axis = 0; axis < 3; ++axis) putValue(mesh.vertices(row, axis), "a coordinate", row);
    if (with_normals) {
      for (int axis = 0; axis < 3; ++axis) putValue(mesh.normals(row, axis), "the normal", row);
    }
    if (with_colors) {
      for (int channel = 0; channel < 3; ++channel) writer.put(mesh.colors(row, channel));
    }
    for (const auto& [name, values] : mesh.scalars) putValue(values(row), "a scalar", row);
    flushBuffer(stream, writer.buffer(), false);
  }
  for (Eigen::Index face = 0; face < mesh.faces.rows(); ++face) {
    writer.put(static_cast<std::uint8_t>(3));
    for (int corner = 0; corner < 3; ++corner) writer.put(static_cast<std::int32_t>(mesh.faces(face, corner)));
    flushBuffer(stream, writer.buffer(), false);
  }
  flushBuffer(stream, writer.buffer(), true);
}

}  // namespace humanfit::detail
