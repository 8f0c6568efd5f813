#pragma once
// Builds binary file content by hand (binary PLY bodies, .npy data) in a chosen byte order,
// independently of the code under test.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace humanfit::testing {

// Appends values in little- or big-endian byte order, whatever the host's order.
class ByteBuilder {
 public:
  explicit ByteBuilder(bool big_endian) : big_endian_(big_endian) {}
  template <typename T>
  ByteBuilder& put(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    const std::uint16_t one = 1;
    const bool host_little = *reinterpret_cast<const unsigned char*>(&one) == 1;
    if (big_endian_ == host_little) std::reverse(bytes, bytes + sizeof(T));
    bytes_.append(bytes, sizeof(T));
    return *this;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  bool big_endian_;
  std::string bytes_;
};

// The bytes of `values` one after the other in the given byte order.
template <typename T>
std::string bytesOf(const std::vector<T>& values, bool big_endian = false) {
  ByteBuilder builder(big_endian);
  for (T value : values) builder.put(value);
  return builder.bytes();
}

}  // namespace humanfit::testing
