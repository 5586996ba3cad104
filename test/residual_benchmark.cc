// Micro-benchmarks of the residual kernel (Google Benchmark; figures are printed, never
// asserted). Points per second for the residual alone and with the Jacobian, one profile
// block at a time, and a whole Ceres evaluation with one block per profile against one block
// per point.
//   build/test/residual_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <Eigen/QR>
#include <memory>
#include <random>
#include <vector>

#include "model/simulator.h"
#include "solver/observations.h"
#include "solver/point_residual.h"
#include "solver/profile_cost.h"
#include "solver/triangular_factor.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

struct Data {
  Data() {
    SimulationOptions o = SmallSimulation("detection-only", 40);
    sim = Simulate(o);
    obs = BuildObservations(sim.scans, {}, {});
    truth = o.truth;
    params = o.truth;
    params[kXSZ] += 0.2;  // off the optimum, as during a fit
  }
  SimulationOutput sim;
  Observations obs;
  ParamVector truth, params;
  PlateGeometry plate;
};

const Data& GetData() {
  static const Data* data = new Data();
  return *data;
}

// The height form, or the detection form (scales at the truth, evaluated off it).
void ProfileKernel(benchmark::State& state, bool jacobian, bool detection) {
  const Data& d = GetData();
  std::vector<std::unique_ptr<ProfileCost>> costs;
  static const std::vector<double>* scales = [&d] {
    auto* s = new std::vector<double>(d.obs.NumPoints());
    const ParamVector& t = d.truth;
    const double* at[3] = {t.data(), t.data() + kHandEyeOffset, t.data() + kPlateOffset};
    for (const ProfileObservation& p : d.obs.profiles) {
      ProfileCost(d.plate, p.base_from_flange, d.obs.u.data() + p.begin, d.obs.v.data() + p.begin,
                  p.end - p.begin, 0.05)
          .DetectionScales(at, s->data() + p.begin);
    }
    return s;
  }();
  for (const ProfileObservation& p : d.obs.profiles) {
    costs.emplace_back(new ProfileCost(d.plate, p.base_from_flange, d.obs.u.data() + p.begin,
                                       d.obs.v.data() + p.begin, p.end - p.begin, 0.05,
                                       PointLoss::Huber(0.15),
                                       detection ? scales->data() + p.begin : nullptr));
  }
  ParamVector params = d.params;
  const double* blocks[3] = {params.data(), params.data() + kHandEyeOffset,
                             params.data() + kPlateOffset};
  std::vector<double> r(2000), j0(2000 * kNumIntrinsics), j1(2000 * 6), j2(2000 * 6);
  double* jac[3] = {j0.data(), j1.data(), j2.data()};
  for (auto _ : state) {
    for (const auto& c : costs) c->Evaluate(blocks, r.data(), jacobian ? jac : nullptr);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * d.obs.NumPoints());
  state.counters["points"] = static_cast<double>(d.obs.NumPoints());
}

void BM_ResidualOnly(benchmark::State& state) { ProfileKernel(state, false, false); }
void BM_ResidualAndJacobian(benchmark::State& state) { ProfileKernel(state, true, false); }
void BM_DetectionResidualOnly(benchmark::State& state) { ProfileKernel(state, false, true); }
void BM_DetectionResidualAndJacobian(benchmark::State& state) { ProfileKernel(state, true, true); }
BENCHMARK(BM_ResidualOnly)->Unit(benchmark::kMillisecond)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_ResidualAndJacobian)
    ->Unit(benchmark::kMillisecond)
    ->Threads(1)
    ->Threads(2)
    ->UseRealTime();
BENCHMARK(BM_DetectionResidualOnly)->Unit(benchmark::kMillisecond)->Threads(1)->UseRealTime();
BENCHMARK(BM_DetectionResidualAndJacobian)
    ->Unit(benchmark::kMillisecond)
    ->Threads(1)
    ->UseRealTime();

// One Ceres evaluation (residuals + Jacobian) of the whole problem, blocks per profile (arg 0)
// or per point (arg 1), on `threads` threads (arg 2).
void BM_CeresEvaluate(benchmark::State& state) {
  const Data& d = GetData();
  const bool per_point = state.range(0) == 1;
  ParamVector params = d.params;
  ceres::Problem problem;
  for (const ProfileObservation& p : d.obs.profiles) {
    if (per_point) {
      for (uint32_t i = p.begin; i < p.end; ++i) {
        problem.AddResidualBlock(PointResidual::Create(d.plate, p.base_from_flange, d.obs.u[i],
                                                       d.obs.v[i], PlateSurface(0.05)),
                                 nullptr, params.data(), params.data() + kHandEyeOffset,
                                 params.data() + kPlateOffset);
      }
    } else {
      problem.AddResidualBlock(
          new ProfileCost(d.plate, p.base_from_flange, d.obs.u.data() + p.begin,
                          d.obs.v.data() + p.begin, p.end - p.begin, 0.05),
          nullptr, params.data(), params.data() + kHandEyeOffset, params.data() + kPlateOffset);
    }
  }
  ceres::Problem::EvaluateOptions eo;
  eo.num_threads = static_cast<int>(state.range(1));
  double cost;
  ceres::CRSMatrix jacobian;
  for (auto _ : state) {
    problem.Evaluate(eo, &cost, nullptr, nullptr, &jacobian);
    benchmark::DoNotOptimize(cost);
  }
  state.SetItemsProcessed(state.iterations() * d.obs.NumPoints());
}
BENCHMARK(BM_CeresEvaluate)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"per_point", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The triangular factor of one profile's block (650 rows; 19 columns: the compressed cost's
// [J_m | r], 28: the covariance's [J_q | L | r]): Eigen's HouseholderQR of the whole block
// against solver/triangular_factor.h's chunks, side by side. Items: rows.
Eigen::MatrixXd RandomBlock(int rows, int cols) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) a(i, j) = normal(rng);
  }
  return a;
}
void BM_EigenHouseholderQR(benchmark::State& state) {
  const Eigen::MatrixXd a = RandomBlock(650, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
    benchmark::DoNotOptimize(qr.matrixQR().data());
  }
  state.SetItemsProcessed(state.iterations() * a.rows());
}
void BM_TriangularFactor(benchmark::State& state) {
  const Eigen::MatrixXd a = RandomBlock(650, static_cast<int>(state.range(0)));
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = a;
  TriangularFactor f(static_cast<int>(a.cols()));
  for (auto _ : state) {
    f.Reset(static_cast<int>(a.cols()));
    for (Eigen::Index i = 0; i < rows.rows(); ++i) f.AddRow(rows.row(i).data());
    benchmark::DoNotOptimize(f.R().data());
  }
  state.SetItemsProcessed(state.iterations() * a.rows());
}
BENCHMARK(BM_EigenHouseholderQR)->Arg(13)->Arg(19)->Arg(28)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TriangularFactor)->Arg(13)->Arg(19)->Arg(28)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace lpcal

BENCHMARK_MAIN();
