// Reads a calibration result and maps one detected pixel of one robot pose into the base
// frame: what a robot cell's own software does with lpcal's output.
#include <cstdio>

#include "io/config_io.h"
#include "io/input_error.h"
#include "model/transform_chain.h"

int main(int argc, char** argv) {
  lpcal::ParamVector p = lpcal::DefaultParamValues();
  try {
    if (argc > 1) p = lpcal::ReadParameterValues(argv[1]);
  } catch (const lpcal::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const double robot_pose[6] = {100.0, 1100.0, 50.0, 180.0, 0.0, 0.0};
  double point_in_sensor[3], point_in_base[3];
  lpcal::SensorPointFromPixel<double>(p.data(), 329.0, 247.0, point_in_sensor);
  const auto base_from_sensor = lpcal::Compose(
      lpcal::RigidFromPose(robot_pose), lpcal::RigidFromPose(p.data() + lpcal::kHandEyeOffset));
  lpcal::Apply(base_from_sensor, point_in_sensor, point_in_base);
  std::printf("%.6f %.6f %.6f\n", point_in_base[0], point_in_base[1], point_in_base[2]);
  return 0;
}
