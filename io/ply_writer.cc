#include "io/ply_writer.h"

#include <cmath>
#include <cstring>

#include "io/atomic_file.h"

namespace lpcal {

std::array<uint8_t, 3> ScanColour(int scan) {
  // Hues spaced by the golden angle, full saturation.
  const double h = std::fmod(scan * 137.508, 360.0) / 60.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = 1;
      g = x;
      break;
    case 1:
      r = x;
      g = 1;
      break;
    case 2:
      g = 1;
      b = x;
      break;
    case 3:
      g = x;
      b = 1;
      break;
    case 4:
      r = x;
      b = 1;
      break;
    default:
      r = 1;
      b = x;
      break;
  }
  return {static_cast<uint8_t>(40 + 215 * r), static_cast<uint8_t>(40 + 215 * g),
          static_cast<uint8_t>(40 + 215 * b)};
}

void WritePly(const std::vector<PlyPoint>& points, const std::string& path,
              const std::string& comment) {
  static_assert(sizeof(float) == 4, "PLY float is 4 bytes");
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\n";
    if (!comment.empty()) out << "comment " << comment << "\n";
    out << "element vertex " << points.size() << "\n"
        << "property float x\nproperty float y\nproperty float z\n"
        << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        << "property uchar scan\nend_header\n";
    std::vector<char> buf;
    buf.reserve(16 * 65536);
    for (size_t i = 0; i < points.size(); ++i) {
      const PlyPoint& p = points[i];
      char rec[16];
      std::memcpy(rec, &p.x, 4);  // x86-64 and aarch64 are little-endian
      std::memcpy(rec + 4, &p.y, 4);
      std::memcpy(rec + 8, &p.z, 4);
      rec[12] = static_cast<char>(p.r);
      rec[13] = static_cast<char>(p.g);
      rec[14] = static_cast<char>(p.b);
      rec[15] = static_cast<char>(p.scan);
      buf.insert(buf.end(), rec, rec + 16);
      if (buf.size() >= 16 * 65536 || i + 1 == points.size()) {
        out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
        buf.clear();
      }
    }
  });
}

}  // namespace lpcal
