#include "model/plate.h"

#include <sstream>

namespace lpcal {

std::string PlateGeometry::Check() const {
  std::ostringstream err;
  auto positive = [&](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      err << name << " must be a positive number (is " << v << "); ";
  };
  positive(length_x, "plate.length_x_mm");
  positive(width_y, "plate.width_y_mm");
  positive(pitch, "plate.pitch_mm");
  positive(radius, "plate.radius_mm");
  positive(depth, "plate.depth_mm");
  positive(central_radius, "plate.central_radius_mm");
  positive(central_depth, "plate.central_depth_mm");
  if (!std::isfinite(bow_mm) || std::abs(bow_mm) > 1.0)
    err << "plate.bow_mm must be a number within +-1 mm (is " << bow_mm << "); ";
  if (!err.str().empty()) return err.str();
  for (bool central : {false, true}) {
    const double r = central ? central_radius : radius;
    const double h = central ? central_depth : depth;
    const char* which = central ? "central groove" : "groove";
    if (r - h <= kCircleExtension) {
      err << which << ": radius - depth must exceed " << kCircleExtension
          << " mm (a groove deeper than its radius less 2 mm is not modelled); ";
      continue;
    }
    const double root_e = r - h - kCircleExtension;
    const double d_e = std::sqrt(r * r - root_e * root_e);
    if (d_e > 0.5 * pitch) {
      err << which << " is too wide for the pitch (grooves would overlap); ";
    }
  }
  if (GrooveHalfWidth(true) + GrooveHalfWidth(false) >= pitch) {
    err << "central and neighbouring grooves overlap; ";
  }
  return err.str();
}

}  // namespace lpcal
