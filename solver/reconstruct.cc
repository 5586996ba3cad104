#include "solver/reconstruct.h"

#include <cmath>

#include "model/transform_chain.h"

namespace lpcal {

std::vector<ReconstructedPoint> Reconstruct(const ScanSet& scans, const ParamVector& params,
                                            Frame frame) {
  std::vector<ReconstructedPoint> out;
  out.reserve(scans.NumPoints());
  const double* intr = params.data() + kIntrinsicOffset;
  const SensorTrig<double> trig = SensorTrigOf(intr);
  const Rigid3<double> flange_from_sensor = RigidFromPose(params.data() + kHandEyeOffset);
  const Rigid3<double> plate_from_base = Inverse(RigidFromPose(params.data() + kPlateOffset));
  for (size_t s = 0; s < scans.scans.size(); ++s) {
    const Scan& scan = scans.scans[s];
    for (size_t i = 0; i < scan.NumProfiles(); ++i) {
      Rigid3<double> to_out =
          Compose(scan.base_from_flange[i], flange_from_sensor);  // base_from_sensor
      if (frame == Frame::kPlate) to_out = Compose(plate_from_base, to_out);
      if (scans.SensorXz()) {
        for (uint32_t k = scan.point_begin[i]; k < scan.point_begin[i + 1]; ++k) {
          ReconstructedPoint rp;
          SensorPointFromXz(intr, scan.x[k], scan.v[k], rp.p.data());
          rp.u = scan.x[k];
          rp.v = scan.v[k];
          rp.range_mm = std::hypot(rp.p[0], rp.p[1], rp.p[2]);
          Apply(to_out, rp.p.data(), rp.p.data());
          rp.scan = static_cast<int>(s);
          out.push_back(rp);
        }
        continue;
      }
      const double* row = scan.Profile(i, scans.width);
      for (int u = 0; u < scans.width; ++u) {
        if (std::isnan(row[u])) continue;
        ReconstructedPoint rp;
        SensorPointFromPixel(intr, trig, static_cast<double>(u), row[u], rp.p.data());
        rp.u = u;
        rp.v = row[u];
        rp.range_mm = std::hypot(rp.p[0], rp.p[1], rp.p[2]);
        Apply(to_out, rp.p.data(), rp.p.data());
        rp.scan = static_cast<int>(s);
        out.push_back(rp);
      }
    }
  }
  return out;
}

}  // namespace lpcal
