#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <sstream>
#include <utility>

#include "io/atomic_file.h"
#include "io/config_io.h"
#include "io/input_error.h"
#include "io/result_io.h"
#include "io/scans_io.h"
#include "io/sha256.h"
#include "solver/data_checks.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

const char* LpcalVersionString() {
  static const std::string s = std::string(LpcalVersion()) + " (" + LpcalGitRevision() + ")";
  return s.c_str();
}

void PrintParameterTable(std::FILE* out, const CalibrationResult& r, const ParamVector* truth) {
  std::fprintf(out, "%-7s %-4s %14s %14s %10s", "param", "unit", "initial", "final", "std");
  if (truth) std::fprintf(out, " %14s %12s", "truth", "final-truth");
  std::fprintf(out, "\n");
  for (int i = 0; i < kNumParams; ++i) {
    std::fprintf(out, "%-7s %-4s %14.6f %14.6f", ParamName(i), ParamTable()[i].unit, r.initial[i],
                 r.values[i]);
    const double std = r.covariance.Std(i);  // the result's estimate (uncertainty.std_is)
    if (std::isfinite(std)) {
      std::fprintf(out, " %10.3g", std);
    } else {
      std::fprintf(out, " %10s", r.optimized[i] ? "-" : "");
    }
    if (truth) {
      std::fprintf(out, " %14.6f %12.6f", (*truth)[i], r.values[i] - (*truth)[i]);
    }
    bool held = false;  // by the solve, for a (nearly) null direction (solver/gauge.h)
    for (const GaugeHold& h : r.gauge) held |= h.param == i;
    std::fprintf(out, "  %s\n", r.optimized[i] ? "free" : held ? "held" : "fixed");
  }
}

void PrintRobotFrames(std::FILE* out, const RobotFrames& f) {
  const int n = PoseNumbers(f.convention);
  std::fprintf(out,
               "\nrobot frames in %s (tool: the sensor in the flange; plate: the user frame / "
               "work object in the base):\n%-6s",
               ToString(f.convention), "");
  for (int i = 0; i < n; ++i) std::fprintf(out, " %13s", PoseNumberName(f.convention, i));
  std::fprintf(out, "\n");
  for (const auto& [label, frame] :
       {std::pair<const char*, const RobotFrame*>{"tool", &f.tool}, {"plate", &f.plate}}) {
    std::fprintf(out, "%-6s", label);
    for (int i = 0; i < n; ++i) std::fprintf(out, " %13.6f", frame->numbers[i]);
    std::fprintf(out, "\n%-6s", "  std");
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(frame->std[i])) {
        std::fprintf(out, " %13.3g", frame->std[i]);
      } else {
        std::fprintf(out, " %13s", "-");
      }
    }
    std::fprintf(out, "\n");
  }
  for (const std::string& line : ControllerLines(f)) std::fprintf(out, "%s\n", line.c_str());
}

void PrintProgress(const IterationRecord& r) {
  if (r.method ==
      SolverMethod::kPowell) {  // the coarse start's merit is a Huber RMS on the blurred plate
    std::fprintf(stderr,
                 "powell local minimization %d/%d  sweep %3d  %s %.5f mm  %ld evaluations  "
                 "%.1f s\n",
                 r.stage + 1, r.stages, r.iteration, r.blur_mm > 0.0 ? "coarse merit" : "DEV",
                 r.dev_mm, r.evaluations, r.seconds);
    return;
  }
  char surface[32];
  if (r.blur_mm > 0.0) {
    std::snprintf(surface, sizeof(surface), "blur %.1f mm ", r.blur_mm);
  } else {
    std::snprintf(surface, sizeof(surface), "blend %.3f mm", r.blend_mm);
  }
  char dev[48] = "-";
  if (std::isfinite(r.dev_mm)) {
    if (r.dev_thin > 1) {  // over a share of the stage's points (solver/calibration_result.h)
      std::snprintf(dev, sizeof(dev), "%.5f mm (1/%d of the points)", r.dev_mm, r.dev_thin);
    } else {
      std::snprintf(dev, sizeof(dev), "%.5f mm", r.dev_mm);
    }
  }
  std::fprintf(stderr, "stage %d/%d  %s  iter %3d  cost %.6e  DEV %s  %.1f s\n", r.stage + 1,
               r.stages, surface, r.iteration, r.cost, dev, r.seconds);
}

std::vector<std::string> CommaItems(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

std::vector<double> ParseNumberList(const std::string& text, const std::string& flag) {
  std::vector<double> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    char* stop = nullptr;
    const double v = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || !std::isfinite(v)) {
      throw UsageError(flag + ": '" + item + "' is not a number (expected e.g. 1,2.5,-3)");
    }
    out.push_back(v);
    start = end + 1;
  }
  return out;
}

ReductionOptions ParseReduction(const std::string& text) {
  int n = 0, m = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &n, &x, &m, &extra) != 3 || (x != 'x' && x != 'X') ||
      n < 1 || m < 1) {
    throw UsageError("--reduction must look like 16x8 (dN x dM, both >= 1), got '" + text + "'");
  }
  return {n, m};
}

void CheckCalibrationInputs(const ScanSet& scans, const CalibrationOptions& options,
                            const std::string& scans_path, const std::string& config_path) {
  const std::vector<DataProblem> problems = CalibrationDataErrors(scans, options);
  if (problems.empty()) return;
  const DataProblem& p = problems.front();
  const bool in_config = p.place.rfind("parameters", 0) == 0;
  throw InputError(in_config ? config_path : scans_path, p.place, p.what);
}

void RefuseOverwrite(const std::string& out, const std::string& input) {
  if (!input.empty() && (out == input || SameFile(out, input))) {
    throw UsageError("refusing to write " + out + ": it is an input of this run");
  }
}

CommandInputs ReadCommandInputs(const Args& args, const std::vector<std::string>& outputs,
                                const InputFlags& flags) {
  CommandInputs in;
  in.scans_path = args.Required("scans");
  in.config_path = flags.default_config.empty() || args.Has("config") ? args.Required("config")
                                                                      : flags.default_config;
  for (const std::string& out : outputs) {
    if (out.empty()) continue;
    RefuseOverwrite(out, in.scans_path);
    RefuseOverwrite(out, in.config_path);
    if (!flags.default_config.empty()) RefuseOverwrite(out, flags.default_config);
    if (args.Has("truth")) RefuseOverwrite(out, args.Get("truth"));
  }
  in.options = ParseConfig(ReadJsonFile(in.config_path), in.config_path, flags.require_free);
  if (args.Has("threads")) in.options.lm.threads = args.GetInt("threads");
  if (args.Has("reduction")) in.options.reduction = ParseReduction(args.Get("reduction"));
  if (args.Has("solver")) {
    in.options.method = ParseChoice("--solver", args.Get("solver"), in.options.method);
  }
  const std::string error = in.options.Check(flags.require_free);
  if (!error.empty()) throw UsageError(error);
  if (args.Has("truth")) in.truth = ReadParameterValues(args.Get("truth"));
  // A regular file is hashed beside the parse (the reader is single-threaded); a pipe only
  // once it is read (ProvenanceOf), never by two readers.
  struct stat st {};
  std::future<std::string> scans_hash;
  if (flags.hash_scans && ::stat(in.scans_path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
    scans_hash = std::async(std::launch::async, Sha256OfFile, in.scans_path);
  }
  in.scans = ReadScans(in.scans_path);
  if (scans_hash.valid()) in.scans_sha256 = scans_hash.get();
  if (flags.check_data) CheckCalibrationInputs(in.scans, in.options, in.scans_path, in.config_path);
  // The parameters the scans' kind does not have held fixed (solver/data_checks.h); one
  // stated free was reported just above.
  if (!AdaptToPointForm(in.scans.points, &in.options) && in.scans.SensorXz()) {
    std::fprintf(stderr,
                 "note: sensor_xz scans: the camera intrinsics f ... dV do not apply (held "
                 "fixed, their values unused); sx, sz scale the sensor's x and z\n");
  }
  std::fprintf(stderr, "%zu scans, %zu profiles, %zu points\n", in.scans.scans.size(),
               in.scans.NumProfiles(), in.scans.NumPoints());
  return in;
}

Provenance ProvenanceOf(const CommandInputs& in, const char* command, int argc, char** argv) {
  return {in.scans_path,
          in.config_path,
          CommandLine(command, argc, argv),
          in.scans_sha256.empty() ? Sha256OfFile(in.scans_path) : in.scans_sha256,
          Sha256OfFile(in.config_path),
          in.scans.pose_convention};
}

int ReportInterrupted(const char* command, const std::string& out_path) {
  std::fprintf(stderr, "lpcal %s: interrupted; nothing written%s\n", command,
               out_path.empty() ? "" : (" (" + out_path + " is unchanged)").c_str());
  return kExitInterrupted;
}

namespace {
std::atomic<bool> g_interrupted{false};
struct sigaction g_old_int, g_old_term;

extern "C" void OnInterrupt(int) {
  g_interrupted.store(true);
  // A second signal ends the process the usual way.
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
}
}  // namespace

InterruptGuard::InterruptGuard() {
  g_interrupted.store(false);
  struct sigaction sa {};
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

const std::atomic<bool>* InterruptGuard::flag() const { return &g_interrupted; }

std::string CommandLine(const char* command, int argc, char** argv) {
  std::string s = std::string("lpcal ") + command;
  for (int i = 0; i < argc; ++i) s += std::string(" ") + argv[i];
  return s;
}

}  // namespace lpcal
