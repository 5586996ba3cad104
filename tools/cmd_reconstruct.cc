#include <cstdio>
#include <string>

#include "io/config_io.h"
#include "io/ply_writer.h"
#include "io/scans_io.h"
#include "solver/reconstruct.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

int RunReconstruct(int argc, char** argv) {
  Args args("reconstruct",
            "Applies a calibration: every detected point of the scans through the model into\n"
            "the robot base frame (or the plate frame), written as a binary PLY point cloud\n"
            "(coloured by scan; opens in CloudCompare and MeshLab).",
            {{"scans", "FILE", "scans (lpcal-scans/1)", ""},
             {"calibration", "FILE", "calibration result (lpcal-result/1) or configuration", ""},
             {"out", "FILE", "point cloud (.ply)", ""},
             {"frame", "NAME", "base | plate", "base"}});
  if (!args.Parse(argc, argv)) return 0;
  const std::string scans_path = args.Required("scans");
  const std::string calib_path = args.Required("calibration");
  const std::string out_path = args.Required("out");
  RefuseOverwrite(out_path, scans_path);
  RefuseOverwrite(out_path, calib_path);
  const std::string frame_name = args.Get("frame");
  if (frame_name != "base" && frame_name != "plate") {
    throw UsageError("--frame must be base or plate, got '" + frame_name + "'");
  }
  const ParamVector params = ReadParameterValues(calib_path);
  const ScanSet scans = ReadScans(scans_path);
  const std::vector<ReconstructedPoint> points =
      Reconstruct(scans, params, frame_name == "base" ? Frame::kBase : Frame::kPlate);
  std::vector<PlyPoint> ply;
  ply.reserve(points.size());
  for (const ReconstructedPoint& p : points) {
    const auto c = ScanColour(p.scan);
    ply.push_back({static_cast<float>(p.p[0]), static_cast<float>(p.p[1]),
                   static_cast<float>(p.p[2]), c[0], c[1], c[2],
                   static_cast<uint8_t>(p.scan & 0xff)});
  }
  WritePly(ply, out_path, "lpcal reconstruct, frame " + frame_name + ", mm");
  std::printf("wrote %zu points in the %s frame to %s\n", ply.size(), frame_name.c_str(),
              out_path.c_str());
  return 0;
}

}  // namespace lpcal
