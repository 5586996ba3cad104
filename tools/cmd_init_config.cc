#include <cstdio>
#include <string>

#include "io/result_io.h"
#include "solver/data_checks.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

int RunInitConfig(int argc, char** argv) {
  Args args("init-config",
            "Writes a complete configuration (lpcal-config/1) with every default: the paper's\n"
            "Table A1 initial values, weights and randomization intervals, the paper's fixed\n"
            "parameters, plate, gate, clipping, reduction and solver settings. Edit it for your\n"
            "sensor and cell.",
            {{"out", "FILE", "configuration to write", ""},
             {"points", "FORM",
              "image_v (a camera + laser: the camera's intrinsics free as in the paper) or "
              "sensor_xz (a factory-calibrated profilometer: no camera; sx, sz fixed at 1)",
              "image_v"},
             {"auto-start", "POSES",
              "write \"value\": \"auto\" for these poses, found from the scans "
              "(docs/model.md, Automatic starts): hand-eye, plate, both or none",
              "none"}});
  if (!args.Parse(argc, argv)) return 0;
  const std::string out = args.Required("out");
  const PointForm points = ParseChoice("--points", args.Get("points"), PointForm::kImageV);
  CalibrationOptions options;
  const std::string auto_start = args.Get("auto-start");
  if (auto_start != "none" && auto_start != "hand-eye" && auto_start != "plate" &&
      auto_start != "both") {
    throw UsageError("--auto-start must be hand-eye, plate, both or none, is \"" + auto_start +
                     "\"");
  }
  if (auto_start == "hand-eye" || auto_start == "both") {
    options.hand_eye_start = StartSource::kAuto;
  }
  if (auto_start == "plate" || auto_start == "both") options.plate_start = StartSource::kAuto;
  // Written as held, so that the file says so (solver/data_checks.h, AdaptToPointForm).
  AdaptToPointForm(points, &options);
  // The principal point left out: it takes the scans' image centre (AdaptToScans).
  if (points == PointForm::kImageV)
    options.value_left_out[kCU] = options.value_left_out[kCV] = true;
  WriteConfigFile(options,
                  points == PointForm::kSensorXz
                      ? "for sensor_xz scans: the camera's parameters f ... dV do not apply and "
                        "are held; free sx and sz to check the sensor's factory scale"
                      : "cU and cV are left out: they take the scans' image centre, ((width - 1) "
                        "/ 2, (height - 1) / 2) with pixel centres at integers, held fixed; add "
                        "them (\"cU\": {\"value\": ..., \"optimize\": false, \"u\": ...}) to "
                        "state your sensor's principal point and its uncertainty",
                  out);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

}  // namespace lpcal
