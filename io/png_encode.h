// PNG images in memory (libpng, Debian's libpng-dev), and base64 for data: URIs, so that the
// HTML report holds its raster images inline and opens without any other file.
#ifndef LPCAL_IO_PNG_ENCODE_H_
#define LPCAL_IO_PNG_ENCODE_H_

#include <cstdint>
#include <string>
#include <vector>

namespace lpcal {

// rgba: width * height * 4 bytes, rows top to bottom. Throws std::runtime_error on failure.
std::string EncodePng(const std::vector<uint8_t>& rgba, int width, int height);

std::string Base64(const std::string& bytes);

}  // namespace lpcal

#endif  // LPCAL_IO_PNG_ENCODE_H_
