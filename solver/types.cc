#include "solver/types.h"

#include <iterator>

namespace lpcal {

namespace {

template <typename E>
struct Named {
  E value;
  const char* name;
};

constexpr Named<SolverMethod> kSolverMethods[] = {{SolverMethod::kLm, "lm"},
                                                  {SolverMethod::kPowell, "powell"}};
constexpr Named<LossType> kLossTypes[] = {
    {LossType::kCauchy, "cauchy"}, {LossType::kHuber, "huber"}, {LossType::kNone, "none"}};
constexpr Named<ResidualForm> kResidualForms[] = {{ResidualForm::kHeight, "height"},
                                                  {ResidualForm::kDetection, "detection"}};
constexpr Named<LinearSolver> kLinearSolvers[] = {
    {LinearSolver::kDenseNormalCholesky, "DENSE_NORMAL_CHOLESKY"},
    {LinearSolver::kDenseQr, "DENSE_QR"},
    {LinearSolver::kCgnr, "CGNR"},
    {LinearSolver::kSparseNormalCholesky, "SPARSE_NORMAL_CHOLESKY"}};
constexpr Named<CovarianceType> kCovarianceTypes[] = {
    {CovarianceType::kRobot, "robot"}, {CovarianceType::kIndependent, "independent"}};
constexpr Named<RobotErrorModel> kRobotErrorModels[] = {
    {RobotErrorModel::kRigidPerScan, "rigid_per_scan"}, {RobotErrorModel::kArm, "arm"}};
constexpr Named<MonteCarloMode> kMonteCarloModes[] = {{MonteCarloMode::kNoise, "noise"},
                                                      {MonteCarloMode::kStarts, "starts"},
                                                      {MonteCarloMode::kHandEye, "hand-eye"},
                                                      {MonteCarloMode::kStated, "stated"}};
constexpr Named<StartSource> kStartSources[] = {{StartSource::kGiven, "given"},
                                                {StartSource::kAuto, "auto"}};
constexpr Named<LikelyCause> kLikelyCauses[] = {{LikelyCause::kNone, "none"},
                                                {LikelyCause::kHandEye, "hand_eye"},
                                                {LikelyCause::kIntrinsics, "intrinsics"},
                                                {LikelyCause::kPlate, "plate"},
                                                {LikelyCause::kUnknown, "unknown"}};

template <typename E, size_t N>
const char* NameOf(const Named<E> (&table)[N], E value) {
  for (const Named<E>& n : table) {
    if (n.value == value) return n.name;
  }
  return "unknown";
}

template <typename E, size_t N>
bool ValueOf(const Named<E> (&table)[N], const std::string& name, E* value) {
  for (const Named<E>& n : table) {
    if (name == n.name) {
      *value = n.value;
      return true;
    }
  }
  return false;
}

template <typename E, size_t N>
std::string ListOf(const Named<E> (&table)[N]) {
  std::string s;
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) s += i + 1 == N ? " or " : ", ";
    s += std::string("\"") + table[i].name + "\"";
  }
  return s;
}

}  // namespace

#define LPCAL_ENUM_STRINGS(Type, table)                                                         \
  const char* ToString(Type value) { return NameOf(table, value); }                             \
  bool FromString(const std::string& name, Type* value) { return ValueOf(table, name, value); } \
  std::string Choices(Type) { return ListOf(table); }

LPCAL_ENUM_STRINGS(SolverMethod, kSolverMethods)
LPCAL_ENUM_STRINGS(LossType, kLossTypes)
LPCAL_ENUM_STRINGS(ResidualForm, kResidualForms)
LPCAL_ENUM_STRINGS(LinearSolver, kLinearSolvers)
LPCAL_ENUM_STRINGS(CovarianceType, kCovarianceTypes)
LPCAL_ENUM_STRINGS(RobotErrorModel, kRobotErrorModels)
LPCAL_ENUM_STRINGS(MonteCarloMode, kMonteCarloModes)
LPCAL_ENUM_STRINGS(StartSource, kStartSources)
LPCAL_ENUM_STRINGS(LikelyCause, kLikelyCauses)

#undef LPCAL_ENUM_STRINGS

}  // namespace lpcal
