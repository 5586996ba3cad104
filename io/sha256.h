// SHA-256 (FIPS 180-4), for the provenance of a result: the digest of every input file.
// Written from the standard; checked against its published test vectors (test/io_test.cc).
#ifndef LPCAL_IO_SHA256_H_
#define LPCAL_IO_SHA256_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace lpcal {

class Sha256 {
 public:
  Sha256();
  void Update(const void* data, size_t size);
  std::array<uint8_t, 32> Finish();  // the object is spent afterwards
  static std::string Hex(const std::array<uint8_t, 32>& digest);

 private:
  void Block(const uint8_t* p);
  std::array<uint32_t, 8> h_;
  std::array<uint8_t, 64> buffer_{};
  size_t buffered_ = 0;
  uint64_t length_ = 0;  // bytes
};

std::string Sha256Hex(const std::string& bytes);

// The hex digest of a file's contents; throws InputError when it cannot be read.
std::string Sha256OfFile(const std::string& path);

}  // namespace lpcal

#endif  // LPCAL_IO_SHA256_H_
