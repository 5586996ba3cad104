// The basin benchmark (solver/basin_benchmark.h): the starts lie within the spreads around the
// truth, and each run is classified by the reported std.
#include "solver/basin_benchmark.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "model/simulator.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

TEST(BasinBenchmarkTest, StartsWithinTheSpreadsAndRunsClassifiedByTheirStd) {
  SimulationOptions so = SmallSimulation("detection-only", 16);
  so.seed = 5;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  HoldFixedAtTruth(so.truth, &o);
  o.lm.dev_every_iteration = false;
  BasinOptions b;
  b.starts = 2;
  // Near starts: the plan converges from them (far ones are measured by `lpcal bench --basin`,
  // docs/benchmarks.md, not here: each costs up to a minute).
  b.rotation_spread_deg = 2.0;
  b.translation_spread_mm = 3.0;
  b.seed = 3;
  const BasinReport report = RunBasinBenchmark(sim.scans, o, so.truth, b);
  ASSERT_EQ(report.runs.size(), 2u);
  EXPECT_EQ(report.Count(BasinOutcome::kReached), 2);
  EXPECT_EQ(
      report.Count(BasinOutcome::kNotConverged) + report.Count(BasinOutcome::kConvergedElsewhere),
      0);
  for (const BasinRun& r : report.runs) {
    for (int i = 0; i < kNumParams; ++i) {
      const bool pose = i >= kHandEyeOffset;
      const double spread = (i - kHandEyeOffset) % kPoseSize < 3 ? 3.0 : 2.0;
      if (pose) {
        EXPECT_LE(std::abs(r.start[i] - so.truth[i]), spread) << ParamName(i);
        EXPECT_NE(r.start[i], so.truth[i]) << ParamName(i);  // drawn, not left at the truth
      } else {
        EXPECT_EQ(r.start[i], o.values[i]) << ParamName(i);  // the intrinsics as configured
      }
    }
    // At the right minimum the farthest free parameter lies a fraction of a std to ~3 std out
    // (measured here: 0.23 std, RZ_BR); a ratio of 1e-3 would mean the std is 1000x too large.
    std::printf("start %d: %s %.2f std off\n", r.index + 1,
                r.worst_param >= 0 ? ParamName(r.worst_param) : "-", r.worst_std_ratio);
    EXPECT_GT(r.worst_std_ratio, 1e-3);
    EXPECT_LE(r.worst_std_ratio, 3.0);
  }
  EXPECT_NE(report.runs[0].start[kXSZ], report.runs[1].start[kXSZ]);
  // The same fit judged against a bound no fit with noise meets is "converged elsewhere".
  b.starts = 1;
  b.max_std_ratio = 1e-6;
  const BasinReport strict = RunBasinBenchmark(sim.scans, o, so.truth, b);
  EXPECT_EQ(strict.Count(BasinOutcome::kConvergedElsewhere), 1);
  EXPECT_EQ(strict.runs[0].start, report.runs[0].start);  // the same seed, the same start
}

}  // namespace
}  // namespace lpcal
