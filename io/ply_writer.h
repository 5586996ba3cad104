// Binary little-endian PLY point clouds (x, y, z as float, an RGB colour, the scan index),
// as CloudCompare and MeshLab read them.
#ifndef LPCAL_IO_PLY_WRITER_H_
#define LPCAL_IO_PLY_WRITER_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace lpcal {

struct PlyPoint {
  float x, y, z;
  uint8_t r, g, b;
  uint8_t scan;
};

// Atomically (io/atomic_file.h); throws std::runtime_error on failure.
void WritePly(const std::vector<PlyPoint>& points, const std::string& path,
              const std::string& comment);

// A distinct colour per scan index.
std::array<uint8_t, 3> ScanColour(int scan);

}  // namespace lpcal

#endif  // LPCAL_IO_PLY_WRITER_H_
