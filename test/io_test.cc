#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "io/config_io.h"
#include "io/input_error.h"
#include "io/plan_io.h"
#include "io/png_encode.h"
#include "io/pose_convention.h"
#include "io/result_io.h"
#include "io/scans_io.h"
#include "io/scans_simdjson.h"
#include "io/sha256.h"
#include "io/verify_html.h"
#include "io/verify_io.h"
#include "model/simulator.h"
#include "test/same_scan_set.h"

namespace lpcal {
namespace {

ScanSet SmallScans() {
  ScanSet s;
  s.width = 4;
  s.height = 10;
  for (int k = 0; k < 2; ++k) {
    Scan scan;
    scan.id = "scan" + std::to_string(k);
    const double poses[2][6] = {{501.5, 2.25, -3.125, 10.0, -20.5, 179.9},
                                {0.1, 0.2, 300.3, 0.4, 0.5, 0.6}};
    for (const double* p : poses) {
      scan.base_from_flange.push_back(RigidFromConvention(PoseConvention::kXyzFixedDeg, p));
    }
    scan.v = {1.25, std::nan(""), 3.5, 4.0, 0.0, 9.123456, std::nan(""), 2.0};
    s.scans.push_back(scan);
  }
  return s;
}

std::string ToText(const ScanSet& s) {
  std::ostringstream os;
  WriteScans(s, os);
  return os.str();
}

TEST(ScansIoTest, RoundTrip) {
  const ScanSet a = SmallScans();
  const ScanSet b = ParseScans(ToText(a), "mem");
  ASSERT_EQ(b.width, 4);
  ASSERT_EQ(b.height, 10);
  ASSERT_EQ(b.scans.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(b.scans[k].id, a.scans[k].id);
    ASSERT_EQ(b.scans[k].NumProfiles(), a.scans[k].NumProfiles());
    for (size_t i = 0; i < a.scans[k].NumProfiles(); ++i) {
      const Rigid3<double>& pa = a.scans[k].base_from_flange[i];
      const Rigid3<double>& pb = b.scans[k].base_from_flange[i];
      // Translations are written as numbers with shortest round-trip digits: exact. The
      // rotation goes through its three angles (atan2) and back: a few ulps of each entry.
      for (int j = 0; j < 3; ++j) EXPECT_EQ(pb.t[j], pa.t[j]);
      for (int j = 0; j < 9; ++j) EXPECT_NEAR(pb.R[j], pa.R[j], 1e-15);
    }
    ASSERT_EQ(b.scans[k].v.size(), a.scans[k].v.size());
    for (size_t i = 0; i < a.scans[k].v.size(); ++i) {
      if (std::isnan(a.scans[k].v[i])) {
        EXPECT_TRUE(std::isnan(b.scans[k].v[i]));
      } else {
        EXPECT_NEAR(b.scans[k].v[i], a.scans[k].v[i], 5e-7);  // written with 6 decimals
      }
    }
  }
}

TEST(ScansIoTest, OptionalFieldsAndExtraKeys) {
  const ScanSet s = ParseScans(R"({"format": "lpcal-scans/1", "image": {"width": 2},
      "acquired_by": {"software": "x", "list": [1, 2]},
      "scans": [{"poses": [[500,0,300,0,0,0]], "profiles": [[1.5, null]], "note": "extra"}]})",
                               "mem");
  EXPECT_EQ(s.scans[0].id, "0");  // default id: the index
  EXPECT_EQ(s.height, 0);
}

// A sensor_xz file needs no image: one given is ignored whole (width and height 0), so the
// set written back reads the same (fuzz_scans found a height kept and then lost).
TEST(ScansIoTest, SensorXzIgnoresAnImageSection) {
  const char* text = R"({"format": "lpcal-scans/1", "image": {"width": 3, "height": 480},
      "points": "sensor_xz",
      "scans": [{"id": "a", "poses": [[500,0,300,0,0,180]], "profiles": [[[-1.5, 2.25]]]}]})";
  for (const ScanSet& s : {ParseScans(text, "mem"), ParseScansSax(text, "mem")}) {
    EXPECT_EQ(s.width, 0);
    EXPECT_EQ(s.height, 0);
    std::ostringstream out;
    WriteScans(s, out);
    const ScanSet again = ParseScans(out.str(), "again");
    EXPECT_EQ(again.width, s.width);
    EXPECT_EQ(again.height, s.height);
  }
}

// Each defect gives an InputError whose message names the place and the problem.
struct Defect {
  const char* name;
  const char* text;
  const char* expected;  // a part of the message
};

class ScansDefectTest : public ::testing::TestWithParam<Defect> {};

TEST_P(ScansDefectTest, ClearMessage) {
  const Defect& d = GetParam();
  std::string sax_message;  // the SAX reader's alone: the message of the reader in use too
  try {
    ParseScansSax(d.text, "bad.json");
  } catch (const InputError& e) {
    sax_message = e.what();
  }
  try {
    ParseScans(d.text, "bad.json");
    FAIL() << "no error for " << d.name;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find(d.expected), std::string::npos) << d.name << ": " << msg;
    EXPECT_EQ(msg, sax_message) << d.name;
  }
}

#define HEAD R"({"format": "lpcal-scans/1", "image": {"width": 3, "height": 10}, )"
INSTANTIATE_TEST_SUITE_P(
    Defects, ScansDefectTest,
    ::testing::Values(
        Defect{"not json", "this is not json", "not valid JSON"},
        Defect{"empty", "", "not valid JSON"},
        Defect{"truncated", HEAD R"("scans": [{"poses": [[0,0,0,0,0,0]], "profiles": [[1,2,)",
               "not valid JSON"},
        Defect{"array root", "[1, 2]", "must hold a JSON object"},
        Defect{"missing format", R"({"image": {"width": 3}, "scans": []})", "format: missing"},
        Defect{"wrong format",
               R"({"format": "lpcal-config/1", "image": {"width": 3}, "scans": []})",
               "expected \"lpcal-scans/1\""},
        Defect{"missing width", R"({"format": "lpcal-scans/1", "image": {}, "scans": []})",
               "image.width: missing"},
        Defect{"width not integer", R"({"format": "lpcal-scans/1", "image": {"width": 3.5}})",
               "image.width: must be a whole number"},
        Defect{"missing scans", R"({"format": "lpcal-scans/1", "image": {"width": 3}})",
               "scans: missing"},
        Defect{"no scans", HEAD R"("scans": []})", "scans: is empty"},
        Defect{"short row",
               HEAD R"("scans": [{"id": "a", "poses": [[0,0,0,0,0,0]], "profiles": [[1, 2]]}]})",
               "scans[0] (id \"a\"): profiles[0]: has 2 values, expected 3"},
        Defect{
            "long row",
            HEAD
            R"("scans": [{"poses": [[0,0,0,0,0,0],[0,0,0,0,0,0]], "profiles": [[1,2,3],[1,2,3,4]]}]})",
            "profiles[1]: has 4 values, expected 3"},
        Defect{"string in row",
               HEAD
               R"("scans": [{"id": "a", "poses": [[0,0,0,0,0,0]], "profiles": [[1, "x", 3]]}]})",
               "profiles[0][1]: must be a number"},
        Defect{"NaN token",
               HEAD R"("scans": [{"poses": [[0,0,0,0,0,0]], "profiles": [[1, NaN, 3]]}]})",
               "not valid JSON"},
        Defect{
            "unequal counts",
            HEAD
            R"("scans": [{"id": "a", "poses": [[0,0,0,0,0,0]], "profiles": [[1,2,3],[1,2,3]]}]})",
            "1 poses but 2 profiles"},
        Defect{"empty scan", HEAD R"("scans": [{"id": "e", "poses": [], "profiles": []}]})",
               "scans[0] (id \"e\"): is empty"},
        Defect{"no detection",
               HEAD R"("scans": [{"poses": [[0,0,0,0,0,0]], "profiles": [[null,null,null]]}]})",
               "has no detected point"},
        Defect{"short pose", HEAD R"("scans": [{"poses": [[0,0,0,0,0]], "profiles": [[1,2,3]]}]})",
               "poses[0]: has 5 values, expected 6"},
        Defect{"pose string",
               HEAD R"("scans": [{"poses": [[0,0,"a",0,0,0]], "profiles": [[1,2,3]]}]})",
               "poses[0][2]: a pose value must be a number"},
        Defect{"missing profiles", HEAD R"("scans": [{"id": "a", "poses": [[0,0,0,0,0,0]]}]})",
               "\"profiles\" is missing"},
        Defect{"v off image",
               HEAD R"("scans": [{"poses": [[0,0,0,0,0,0]], "profiles": [[1,20,3]]}]})",
               "profiles[0][1]: v = 20 lies outside the image"},
        Defect{"metres", HEAD R"("scans": [{"poses": [[0,0,1e5,0,0,0]], "profiles": [[1,2,3]]}]})",
               "must be in millimetres"},
        Defect{"radians?",
               HEAD R"("scans": [{"poses": [[0,0,0,0,0,400]], "profiles": [[1,2,3]]}]})",
               "must be in degrees"},
        Defect{"duplicate id",
               HEAD R"("scans": [{"id": "a", "poses": [[0,0,0,0,0,0]], "profiles": [[1,2,3]]},
                                              {"id": "a", "poses": [[0,0,0,0,0,0]], "profiles": [[1,2,3]]}]})",
               "id \"a\" is used by an earlier scan"},
        Defect{
            "duplicate key",
            HEAD
            R"("scans": [{"poses": [[0,0,0,0,0,0]], "poses": [[0,0,0,0,0,0]], "profiles": [[1,2,3]]}]})",
            "appears twice"},
        Defect{
            "unknown convention",
            HEAD
            R"("pose_convention": "zyx_euler_rad", "scans": [{"poses": [[0,0,0,0,0,0]], "profiles": [[1,2,3]]}]})",
            "unknown convention \"zyx_euler_rad\""},
        Defect{"profiles not array",
               HEAD R"("scans": [{"poses": [[0,0,0,0,0,0]], "profiles": 3}]})",
               "must be an array of rows"}),
    [](const ::testing::TestParamInfo<Defect>& info) {
      std::string n = info.param.name;
      for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return n;
    });
#undef HEAD

// The fast reader (io/scans_simdjson.h) against nlohmann's SAX reader on one text: whether
// it reads the text itself, and that the reader in use (ParseScans) gives the SAX reader's
// set to the bit, or its message.
bool FastReads(const std::string& text) {
  const std::string padded = text + std::string(kScansTextPadding, '\0');
  ScansContent content;
  return ParseScansFast(padded.data(), text.size(), &content);
}

void ExpectSaxResult(const std::string& text) {
  std::string sax_error, error;
  ScanSet sax, in_use;
  try {
    sax = ParseScansSax(text, "t.json");
  } catch (const InputError& e) {
    sax_error = e.what();
  }
  try {
    in_use = ParseScans(text, "t.json");
  } catch (const InputError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, sax_error) << text;
  if (sax_error.empty()) {
    EXPECT_EQ(ScanSetDifference(in_use, sax), "") << text;
  }
}

TEST(ScansIoTest, FastReaderReadsTheSimulatorsFiles) {
  // Both point forms as lpcal writes them, with an id, poses of every sign and NaN rows.
  SimulationOptions options = PresetOptions("detection-only");  // theta = 0: sensor_xz too
  options.profiles_per_scan = 3;
  options.seed = 7;
  const SimulationOutput simulated = Simulate(options);
  const ScanSet xz = SensorFrameScans(simulated.scans, options.truth, 0.0, 0.0);
  for (const ScanSet& set : {simulated.scans, xz, SmallScans()}) {
    const std::string text = ToText(set);
    EXPECT_TRUE(FastReads(text));
    ExpectSaxResult(text);
  }
}

TEST(ScansIoTest, FastReaderLeavesWhatItCannotReadAlikeToTheSaxReader) {
  const std::string head = R"({"format": "lpcal-scans/1", "image": {"width": 3}, )";
  const std::string pose = R"([[500,0,300,0,0,0]])";
  auto scans = [&](const std::string& row) {
    return head + R"("scans": [{"id": "a", "poses": )" + pose + R"(, "profiles": [)" + row + "]}]}";
  };
  // Read by the fast reader, the same as the SAX reader: integers and exponents, long decimals
  // (both round correctly), a value under an unknown key with every kind of JSON value.
  for (const std::string& text :
       {scans("[1, 2, 3]"), scans("[1E0, 2.5e-1, 0.125]"), scans("[1, null, 3]"),
        scans("[0, 0.0, 2]"),
        scans("[1, [2, 3], 3]"),  // a pair in image_v: both keep it, the one check refuses it
        scans("[-1.2345678901234567e-05, 0.12345678901234567, 2]"),  // 17 digits
        head +
            R"("extra": {"a": [true, false, null, -1.5, "s", {}], "a": 1}, "scans": [{"poses": )" +
            pose + R"(, "profiles": [[1, 2, 3]]}]})"}) {
    EXPECT_TRUE(FastReads(text)) << text;
    ExpectSaxResult(text);
  }
  // Left to the SAX reader (the header's list): its result or its message.
  for (const std::string& text :
       {scans("[-0, 1, 2]"),                                    // SAX: the integer 0
        scans("[-0.0, 1, 2]"),                                  // SAX: -0.0
        scans("[1e400, 1, 2]"),                                 // not finite
        scans("[1, 2, 3]") + " x",                              // text after the object
        scans("[1, 2, 3]") + scans("[1, 2, 3]"),                // two objects
        scans("[0.1000000000000000055511151231257827, 1, 2]"),  // 34 digits (FewDigits)
        scans("[0.95000000000000000000, 1, 2]"),
        head + R"("scans": [{"id": "\u0061", "poses": )" + pose + R"(, "profiles": [[1,2,3]]}]})",
        head + R"("scans": [{"id": "a", "id": "b", "poses": )" + pose +
            R"(, "profiles": [[1,2,3]]}]})",            // a key twice
        scans("[1, [2], 3]"),                           // a short pair
        scans("[1, true, 3]"), scans("[1, \"2\", 3]"),  // not a number
        scans("[1, 2, 3"),                              // truncated
        head + R"("extra": )" + std::string(70, '[') + std::string(70, ']') +
            R"(, "scans": [{"poses": )" + pose + R"(, "profiles": [[1, 2, 3]]}]})"}) {
    EXPECT_FALSE(FastReads(text)) << text;
    ExpectSaxResult(text);
  }
  // Either reader, the SAX reader's result: numbers at the ends of the double's range.
  for (const char* row : {"[1e-400, 1, 2]", "[2.2250738585072011e-308, 1, 2]", "[4.9e-324, 1, 2]",
                          "[1.7976931348623159e308, 1, 2]", "[18446744073709551616, 1, 2]",
                          "[9007199254740993, 1, 2]"}) {
    ExpectSaxResult(scans(row));
  }
  // The SAX reader reads "-0" as the integer 0: the set holds +0, as it always did.
  const ScanSet zero = ParseScans(scans("[-0, 1, 2]"), "t.json");
  EXPECT_FALSE(std::signbit(zero.scans[0].v[0]));
  // The decimal of the double nearest 0.1, to 34 digits, reads as that double (simdjson 3.0's
  // On-Demand reads 4.1e-16: left to the SAX reader).
  const ScanSet tenth = ParseScans(scans("[0.1000000000000000055511151231257827, 1, 2]"), "t.json");
  EXPECT_EQ(tenth.scans[0].v[0], 0.1);
  EXPECT_EQ(ParseScans(scans("[0.95000000000000000000, 1, 2]"), "t.json").scans[0].v[0], 0.95);
}

TEST(ScansIoTest, MissingFileNamesIt) {
  try {
    ReadScans("/nonexistent/dir/scans.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/scans.json: cannot be opened"),
              std::string::npos);
  }
}

TEST(ConfigIoTest, DefaultsAndRoundTrip) {
  const CalibrationOptions d =
      ParseConfig(nlohmann::ordered_json::parse(R"({"format": "lpcal-config/1"})"), "c");
  EXPECT_EQ(d.values, DefaultParamValues());
  EXPECT_EQ(d.optimize, DefaultOptimizeFlags());
  EXPECT_FALSE(d.optimize[kTheta]);
  EXPECT_TRUE(d.optimize[kF]);
  CalibrationOptions o;
  o.values[kF] = 8.123;
  o.optimize[kCU] = true;
  o.weight[kL] = 0.5;
  o.reduction.dN = 16;
  o.lm.blend_schedule_mm = {0.5, 0.05};
  o.gate.max_dzf = 3.0;
  o.method = SolverMethod::kPowell;
  o.powell.max_iterations = 7;
  o.powell.seed = 42;
  o.powell.max_dz_mm = 4.5;
  o.powell.search.line_tolerance = 2e-4;
  o.powell.search.max_evaluations = 12345;
  o.lm.min_stage_points = 500;
  o.lm.max_stage_points = 123456;
  o.plate.bow_mm = 0.012;
  o.uncertainty.u_plate_flatness_mm = 0.007;
  const CalibrationOptions b = ParseConfig(ConfigToJson(o), "c");
  EXPECT_EQ(b.plate.bow_mm, 0.012);
  EXPECT_EQ(b.uncertainty.u_plate_flatness_mm, 0.007);
  EXPECT_EQ(b.method, SolverMethod::kPowell);
  EXPECT_EQ(b.powell.max_iterations, 7);
  EXPECT_EQ(b.powell.seed, 42);
  EXPECT_EQ(b.powell.max_dz_mm, 4.5);
  EXPECT_EQ(b.powell.search.line_tolerance, 2e-4);
  EXPECT_EQ(b.powell.search.max_evaluations, 12345);
  EXPECT_EQ(b.lm.min_stage_points, 500);
  EXPECT_EQ(b.lm.max_stage_points, 123456);
  EXPECT_EQ(b.values, o.values);
  EXPECT_EQ(b.optimize, o.optimize);
  EXPECT_EQ(b.weight, o.weight);
  EXPECT_EQ(b.reduction.dN, 16);
  EXPECT_EQ(b.lm.blend_schedule_mm, o.lm.blend_schedule_mm);
  EXPECT_EQ(b.gate.max_dzf, 3.0);
}

// uncertainty.robot_model "arm" and its section (docs/formats.md): read, written back, and
// the rigid per-scan terms at 0 unless stated beside it.
TEST(ConfigIoTest, ArmRobotModel) {
  const CalibrationOptions a = ParseConfig(nlohmann::ordered_json::parse(R"({
    "format": "lpcal-config/1",
    "uncertainty": {"robot_model": "arm", "u_jitter_mm": 0.005,
      "arm": {"dh": [[150, -90, 450, 0], [610, 0, 0, -90], [20, -90, 0, 0],
                     [0, 90, 660, 0], [0, -90, 0, 0], [0, 0, 80, 0]],
              "u_joint_offset_deg": 0.02, "u_link_mm": 0.05, "u_twist_deg": 0.005,
              "u_joint_noise_deg": 0.001, "branch_deg": [-30, 30, 0, 50, 0]}}})"),
                                           "c");
  const UncertaintyOptions& u = a.uncertainty;
  EXPECT_EQ(u.robot_model, RobotErrorModel::kArm);
  EXPECT_EQ(u.u_robot_mm, 0.0);  // left out beside the arm: 0, not the rigid default 0.1
  EXPECT_EQ(u.u_robot_deg, 0.0);
  EXPECT_EQ(u.u_jitter_mm, 0.005);  // stated: kept
  EXPECT_EQ(u.arm[0].a_mm, 150.0);
  EXPECT_EQ(u.arm[1].offset_deg, -90.0);
  EXPECT_EQ(u.arm[3].d_mm, 660.0);
  EXPECT_EQ(u.arm[4].alpha_deg, -90.0);
  EXPECT_EQ(u.arm_errors.joint_offset_deg, 0.02);
  EXPECT_EQ(u.arm_errors.joint_noise_deg, 0.001);
  EXPECT_EQ(u.arm_branch[0], -30.0);
  const CalibrationOptions b = ParseConfig(ConfigToJson(a), "c");
  EXPECT_EQ(b.uncertainty.robot_model, RobotErrorModel::kArm);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(b.uncertainty.arm[i].a_mm, u.arm[i].a_mm);
    EXPECT_EQ(b.uncertainty.arm[i].alpha_deg, u.arm[i].alpha_deg);
    EXPECT_EQ(b.uncertainty.arm[i].d_mm, u.arm[i].d_mm);
    EXPECT_EQ(b.uncertainty.arm[i].offset_deg, u.arm[i].offset_deg);
  }
  EXPECT_EQ(b.uncertainty.arm_errors.twist_deg, 0.005);
  EXPECT_EQ(b.uncertainty.arm_branch, u.arm_branch);
  EXPECT_EQ(b.uncertainty.u_jitter_mm, 0.005);
  // The default: one rigid error per scan, the paper robot's figures.
  const CalibrationOptions d =
      ParseConfig(nlohmann::ordered_json::parse(R"({"format": "lpcal-config/1"})"), "c");
  EXPECT_EQ(d.uncertainty.robot_model, RobotErrorModel::kRigidPerScan);
  EXPECT_EQ(d.uncertainty.u_robot_mm, 0.1);
}

TEST(ConfigIoTest, ResultReadAsConfig) {
  ParamVector v = PaperTruth();
  ParamFlags f = DefaultOptimizeFlags();
  f[kCU] = true;
  const CalibrationOptions o = ParseConfig(ParametersResultJson(v, f, 0.05), "r");
  EXPECT_EQ(o.values, v);
  EXPECT_TRUE(o.optimize[kCU]);
}

void ExpectConfigError(const char* text, const char* expected) {
  try {
    ParseConfig(nlohmann::ordered_json::parse(text), "cfg.json");
    FAIL() << "no error for " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cfg.json"), std::string::npos) << e.what();
  }
}

TEST(ConfigIoTest, Defects) {
  ExpectConfigError(R"({"parameters": {}})", "format: missing");
  ExpectConfigError(R"({"format": "lpcal-scans/1"})", "this is a scans file");
  ExpectConfigError(R"({"format": "lpcal-config/1", "parameters": {"focal": {"value": 8}}})",
                    "parameters.focal: \"focal\" is not a parameter (did you mean \"f\"?)");
  ExpectConfigError(R"({"format": "lpcal-config/1", "parameters": {"rz_sz": {"value": 8}}})",
                    "did you mean \"RZ_SZ\"?");
  ExpectConfigError(R"({"format": "lpcal-config/1", "parameters": {"f": {"value": "8"}}})",
                    "parameters.f.value: must be a number");
  ExpectConfigError(R"({"format": "lpcal-config/1", "parameters": {"f": {"optimize": true}}})",
                    "parameters.f: \"value\" is missing");
  ExpectConfigError(
      R"({"format": "lpcal-config/1", "parameters": {"f": {"value": 8, "optimise": true}}})",
      "parameters.f.optimise: unknown key");
  ExpectConfigError(R"({"format": "lpcal-config/1", "parameters": {"f": {"value": -1}}})",
                    "f must be > 0");
  ExpectConfigError(R"({"format": "lpcal-config/1", "parameters": {"alpha": {"value": 95}}})",
                    "alpha must lie in (0, 90)");
  ExpectConfigError(R"({"format": "lpcal-config/1", "reduction": {"dN": 0}})",
                    "dN and dM must be >= 1");
  ExpectConfigError(R"({"format": "lpcal-config/1", "solver": {"methd": "lm"}})",
                    "solver.methd: unknown key");
  ExpectConfigError(R"({"format": "lpcal-config/1", "solver": {"method": "newton"}})",
                    "solver.method: must be \"lm\" or \"powell\" (is \"newton\")");
  ExpectConfigError(R"({"format": "lpcal-config/1", "solver": {"powell": {"max_iteration": 5}}})",
                    "solver.powell.max_iteration: unknown key");
  ExpectConfigError(R"({"format": "lpcal-config/1", "solver": {"powell": {"seed": 1.5}}})",
                    "solver.powell.seed: must be a whole number");
  ExpectConfigError(R"({"format": "lpcal-config/1", "solver": {"powell": {"line_tolerance": 0}}})",
                    "solver.powell.line_tolerance must be > 0");
  ExpectConfigError(R"({"format": "lpcal-config/1", "solver": {"powell": []}})",
                    "solver.powell: must be an object");
  ExpectConfigError(R"({"format": "lpcal-config/1", "plate": {"radius_mm": 3}})", "groove");
}

// "value": "auto" (../FORMATS.md): all six of a pose or none, only on pose parameters, only
// on free ones; written back as "auto".
TEST(ConfigIoTest, AutoStarts) {
  auto pose_text = [](int offset, int count, const char* extra) {
    std::string t = R"({"format": "lpcal-config/1", "parameters": {)";
    for (int i = offset; i < offset + count; ++i) {
      t += std::string(i > offset ? "," : "") + "\"" + ParamName(i) + "\": {\"value\": \"auto\"" +
           extra + "}";
    }
    return t + "}}";
  };
  const CalibrationOptions o =
      ParseConfig(nlohmann::ordered_json::parse(pose_text(kPlateOffset, kPoseSize, "")), "c");
  EXPECT_EQ(o.plate_start, StartSource::kAuto);
  EXPECT_EQ(o.hand_eye_start, StartSource::kGiven);
  const nlohmann::ordered_json back = ConfigToJson(o);
  EXPECT_EQ(back["parameters"]["RZ_BR"]["value"], "auto");
  EXPECT_TRUE(back["parameters"]["RZ_SZ"]["value"].is_number());
  EXPECT_EQ(ParseConfig(back, "c").plate_start, StartSource::kAuto);
  ExpectConfigError(pose_text(kHandEyeOffset, 5, "").c_str(),
                    "parameters.X_SZ.value: is \"auto\" but RZ_SZ is not: \"auto\" goes on all "
                    "six parameters of a pose or on none (X_SZ ... RZ_SZ)");
  ExpectConfigError(pose_text(kHandEyeOffset, kPoseSize, ", \"optimize\": false").c_str(),
                    "parameter X_SZ is \"auto\" but not optimized");
  ExpectConfigError(R"({"format": "lpcal-config/1", "parameters": {"f": {"value": "auto"}}})",
                    "parameters.f.value: must be a number");
}

TEST(ConfigIoTest, NothingFree) {
  std::string text = R"({"format": "lpcal-config/1", "parameters": {)";
  for (int i = 0; i < kNumParams; ++i) {
    text += std::string(i ? "," : "") + "\"" + ParamName(i) +
            "\": {\"value\": " + std::to_string(DefaultParamValues()[i]) + ", \"optimize\": false}";
  }
  text += "}}";
  ExpectConfigError(text.c_str(), "nothing to calibrate");
  // Applying a calibration (reconstruct, compare, --truth) needs values, not a free parameter.
  const ParamVector v = ParseParameterValues(nlohmann::ordered_json::parse(text), "fixed.json");
  EXPECT_EQ(v, DefaultParamValues());
}

// FIPS 180-4's published examples (and the NIST one-million-'a' vector).
TEST(Sha256Test, StandardVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Fed in uneven pieces, the same digest (the block buffering).
  Sha256 h;
  const std::string text(1000, 'x');
  for (size_t i = 0, n = 1; i < text.size(); i += n, n = n % 97 + 13) {
    h.Update(text.data() + i, std::min(n, text.size() - i));
  }
  EXPECT_EQ(Sha256::Hex(h.Finish()), Sha256Hex(text));
}

TEST(Sha256Test, FileDigestAndMissingFile) {
  const std::string path = testing::TempDir() + "/sha_test.txt";
  {
    std::ofstream out(path, std::ios::binary);
    out << "abc";
  }
  EXPECT_EQ(Sha256OfFile(path), Sha256Hex("abc"));
  EXPECT_THROW(Sha256OfFile(path + ".missing"), InputError);
}

}  // namespace
}  // namespace lpcal

namespace lpcal {
namespace {

// RFC 4648's test vectors.
TEST(PngTest, Base64Vectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
}

// The PNG signature and the IHDR chunk's size and colour type (RGBA, 8 bits), big-endian.
TEST(PngTest, HeaderOfAnEncodedImage) {
  std::vector<uint8_t> rgba(3 * 2 * 4, 128);
  const std::string png = EncodePng(rgba, 3, 2);
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(static_cast<uint8_t>(png[19]), 3);              // width
  EXPECT_EQ(static_cast<uint8_t>(png[23]), 2);              // height
  EXPECT_EQ(static_cast<uint8_t>(png[24]), 8);              // bit depth
  EXPECT_EQ(static_cast<uint8_t>(png[25]), 6);              // RGBA
  EXPECT_THROW(EncodePng(rgba, 4, 2), std::runtime_error);  // the buffer does not match
}

}  // namespace
}  // namespace lpcal

namespace lpcal {
namespace {

// A result written by ResultToJson reads back typed with the values, std, warnings and
// history that went in (set by hand here), and a malformed section is an error naming the
// file and the place.
TEST(ResultIoTest, RecordReadsBackWhatWasWritten) {
  CalibrationOptions options;
  CalibrationResult r;
  r.converged = true;
  r.warnings = {"first", "second"};
  r.values = options.values;
  r.values[kF] = 8.25;
  r.initial = options.values;
  r.optimized = options.optimize;
  r.dev_mm = 0.0512;
  r.dev_initial_mm = std::nan("");  // written as null
  r.gate_mm = 0.256;
  r.points_used = 1234;
  IterationRecord it;
  it.stage = 2;
  it.iteration = 7;
  it.cost = 3.5;
  it.dev_mm = 0.06;
  r.history = {it};
  GaugeHold hold;  // solver/gauge.h
  hold.param = kTheta;
  hold.value = 0.25;
  hold.relative = 2.5e-16;
  hold.null = true;
  hold.components = {{kTheta, 0.73}, {kRZSZ, -0.66}};
  r.gauge = {hold};
  StageRecord wide, last;  // the final stage's floors per profile summarized (formats.md)
  last.loss = LossType::kHuber;
  last.loss_profile_floor_mm =
      std::make_shared<const std::vector<double>>(std::vector<double>{0.3, 0.1, 0.5, 0.2, 0.4});
  r.stages = {wide, last};
  const nlohmann::ordered_json written = ResultToJson(r, options, Provenance{});
  EXPECT_TRUE(written["solver"]["stages"][0]["loss_floor_profiles_mm"].is_null());
  const nlohmann::ordered_json& floors = written["solver"]["stages"][1]["loss_floor_profiles_mm"];
  EXPECT_EQ(floors["min"], 0.1);
  EXPECT_EQ(floors["median"], 0.3);
  EXPECT_EQ(floors["max"], 0.5);
  const ResultRecord back = ParseResultRecord(written, "mem.json");
  EXPECT_TRUE(back.converged);
  EXPECT_EQ(back.warnings, r.warnings);
  EXPECT_EQ(back.configuration.values[kF], 8.25);
  EXPECT_EQ(back.dev_mm, 0.0512);
  EXPECT_TRUE(std::isnan(back.dev_initial_mm));
  EXPECT_EQ(back.gate_mm, 0.256);
  EXPECT_EQ(back.points_used, 1234u);
  EXPECT_TRUE(std::isnan(back.std[kF]));  // no covariance was computed
  ASSERT_EQ(back.history.size(), 1u);
  EXPECT_EQ(back.history[0].stage, 2);
  EXPECT_EQ(back.history[0].iteration, 7);
  EXPECT_EQ(back.history[0].dev_mm, 0.06);
  EXPECT_FALSE(back.uncertainty.computed);
  EXPECT_FALSE(back.gum.computed);
  ASSERT_EQ(back.gauge.size(), 1u);
  EXPECT_EQ(back.gauge[0].param, kTheta);
  EXPECT_EQ(back.gauge[0].value, 0.25);
  EXPECT_EQ(back.gauge[0].relative, 2.5e-16);
  EXPECT_TRUE(back.gauge[0].null);
  EXPECT_EQ(back.gauge[0].components, hold.components);

  nlohmann::ordered_json bad = ResultToJson(r, options, Provenance{});
  bad["uncertainty"] = {{"computed", true}, {"parameters", {"f", "L"}}, {"correlation", {{1, 0}}}};
  try {
    ParseResultRecord(bad, "bad.json");
    FAIL() << "no error for a 1-row correlation over 2 parameters";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: uncertainty.correlation"), std::string::npos)
        << e.what();
  }
  bad = ResultToJson(r, options, Provenance{});
  bad["solver"]["gauge"][0]["parameter"] = "thetta";
  try {
    ParseResultRecord(bad, "bad.json");
    FAIL() << "no error for a misspelt held parameter";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: solver.gauge[0].parameter"), std::string::npos)
        << e.what();
  }
  bad = ResultToJson(r, options, Provenance{});
  bad["solver"]["method"] = "newton";
  try {
    ParseResultRecord(bad, "bad.json");
    FAIL() << "no error for an unknown method";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.method: must be \"lm\" or \"powell\""),
              std::string::npos)
        << e.what();
  }
}

// A plan written and read back: poses in a convention with its own numbers (kuka_abc:
// Rz(A) Ry(B) Rx(C)), each to 1e-12 mm and 1e-12 (rotation matrix entries), the std per
// free parameter, null where undetermined; a malformed pose names its place.
TEST(PlanIoTest, WritesAndReadsBack) {
  PlanRecord p;
  p.convention = PoseConvention::kKukaAbc;
  p.scan_ids = {"a", "b"};
  const double pose[6] = {100.0, 1200.5, -30.25, 12.0, -7.5, 170.0};
  const Rigid3<double> T = RigidFromPose(pose);
  p.poses = {{T, T}, {T}};
  p.predicted_std.fill(std::nan(""));
  p.predicted_std_robot = p.predicted_std_independent = p.predicted_std;
  p.predicted_std[kF] = p.predicted_std_robot[kF] = 0.08;
  p.predicted_std_independent[kF] = 0.0007;
  p.undetermined = {"theta"};
  p.sigma_v_px = 0.1;
  p.expected_dev_mm = 0.127;
  p.warnings = {"w"};
  p.robot_model = RobotErrorModel::kArm;
  p.arm_errors.link_mm = 0.05;
  const std::string path = testing::TempDir() + "/plan_test.json";
  WritePlanFile(p, path);
  const PlanRecord back = ReadPlanFile(path);
  EXPECT_EQ(back.convention, PoseConvention::kKukaAbc);
  EXPECT_EQ(back.scan_ids, p.scan_ids);
  ASSERT_EQ(back.poses.size(), 2u);
  ASSERT_EQ(back.poses[0].size(), 2u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(back.poses[1][0].t[k], T.t[k], 1e-12);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(back.poses[1][0].R[k], T.R[k], 1e-12);
  EXPECT_EQ(back.predicted_std[kF], 0.08);
  EXPECT_EQ(back.predicted_std_independent[kF], 0.0007);
  EXPECT_TRUE(std::isnan(back.predicted_std[kTheta]));  // written null: undetermined
  EXPECT_TRUE(std::isnan(back.predicted_std[kL]));      // not free: not written
  EXPECT_EQ(back.expected_dev_mm, 0.127);
  EXPECT_EQ(back.warnings, p.warnings);
  EXPECT_EQ(back.robot_model, RobotErrorModel::kArm);
  EXPECT_EQ(back.arm_errors.link_mm, 0.05);
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"theta\": null"), std::string::npos);
  const std::string bad_path = testing::TempDir() + "/plan_bad.json";
  {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
    j["scans"][1]["poses"][0].erase(5);  // five numbers
    std::ofstream(bad_path) << j.dump();
  }
  try {
    ReadPlanFile(bad_path);
    FAIL() << "no error for a five-number pose";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scans[1].poses[0]"), std::string::npos) << e.what();
  }
}

TEST(VerifyIoTest, WritesAndReadsBack) {
  VerifyRecord v;
  v.holds = false;
  v.cause = LikelyCause::kHandEye;
  v.false_alarm = 0.01;
  v.calibration_path = "result.json";
  v.calibration_sha256 = "abc";
  v.dev_mm = 0.041;
  v.calibration_dev_mm = std::nan("");  // none in the calibration's file
  v.alpha_consistency = 0.005;
  v.points = 1234;
  v.statistic_mm2 = 2010.5;
  v.expected_mm2 = 490.25;
  v.threshold_mm2 = 552.0;
  v.p_value = 0.0;
  v.consistent = false;
  v.scans = {{"d075_level", 100, 21.0, 14.0, 16.0, 0.12, true}};
  v.parameters = {{kF, kHandEyeOffset}, 2, 40.0, 10.6, 2e-9, false};
  v.hand_eye = {{kHandEyeOffset}, 1, 39.0, 7.9, 4e-10, false};
  v.parameter_shift.fill(std::nan(""));
  v.parameter_shift_std = v.parameter_shift;
  v.parameter_shift[kHandEyeOffset] = 0.997;
  v.parameter_shift_std[kHandEyeOffset] = 0.0023;
  v.plate_shift = {0.98, 0, 0, 0, 0, 0.01};
  v.reasons = {"most likely the hand-eye moved"};
  const std::string path = testing::TempDir() + "/verify_test.json";
  WriteVerifyFile(v, path);
  const VerifyRecord back = ReadVerifyFile(path);
  EXPECT_FALSE(back.holds);
  EXPECT_EQ(back.cause, LikelyCause::kHandEye);
  EXPECT_EQ(back.points, 1234u);
  EXPECT_EQ(back.statistic_mm2, 2010.5);
  EXPECT_TRUE(std::isnan(back.calibration_dev_mm));
  ASSERT_EQ(back.scans.size(), 1u);
  EXPECT_TRUE(back.scans[0].disagrees);
  EXPECT_EQ(back.parameters.dof, 2);
  EXPECT_EQ(back.parameters.params, v.parameters.params);
  EXPECT_FALSE(back.hand_eye.passed);
  EXPECT_EQ(back.parameter_shift[kHandEyeOffset], 0.997);
  EXPECT_TRUE(std::isnan(back.parameter_shift[kF]));  // not written: not tested
  EXPECT_EQ(back.plate_shift[0], 0.98);
  EXPECT_EQ(back.reasons, v.reasons);
  // The page holds its sections and the reasons.
  const std::string html = VerifyHtml(back);
  for (const char* id : {"decision", "tests", "scans", "parameters", "plate"}) {
    EXPECT_NE(html.find(std::string("<section id=\"") + id + "\">"), std::string::npos) << id;
  }
  EXPECT_NE(html.find("most likely the hand-eye moved"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  // A malformed file: the place named.
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string bad_path = testing::TempDir() + "/verify_bad.json";
  {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
    j["consistency"]["scans"][0]["disagrees"] = "yes";
    std::ofstream(bad_path) << j.dump();
  }
  try {
    ReadVerifyFile(bad_path);
    FAIL() << "no error for a string as a bool";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("consistency.scans[0].disagrees"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace lpcal
