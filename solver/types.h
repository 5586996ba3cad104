// Every choice a calibration is told, as an enum with its ToString / FromString pair (the
// pattern of Ceres' types.cc). The names are those of the configuration file
// (docs/formats.md); io/ parses them once, at the file's edge, and solver/ compares only enums.
// Choices(E) lists the names for a message: "\"lm\" or \"powell\"".
#ifndef LPCAL_SOLVER_TYPES_H_
#define LPCAL_SOLVER_TYPES_H_

#include <string>

namespace lpcal {

// solver.method: Ceres' Levenberg-Marquardt, or the paper's Powell method.
enum class SolverMethod { kLm, kPowell };

// solver.loss: the loss of the stages before the final one (solver/point_loss.h), and of the
// final one when it is not gated.
enum class LossType { kCauchy, kHuber, kNone };

// solver.final_stage_residual (solver/profile_cost.h): the height deviation e, or the
// deviation along the detected row v.
enum class ResidualForm { kHeight, kDetection };

// solver.linear_solver: the Ceres linear solvers lpcal allows (ceres::LinearSolverType names).
enum class LinearSolver { kDenseNormalCholesky, kDenseQr, kCgnr, kSparseNormalCholesky };

// uncertainty.estimate (solver/covariance.h): which covariance the result's std is.
enum class CovarianceType { kRobot, kIndependent };

// uncertainty.robot_model (solver/covariance.h): how the robot errs in the robot estimate: one
// rigid error per scan (u_robot_mm, u_robot_deg, u_jitter_mm), or through a 6-axis arm's
// kinematics (uncertainty.arm: errors of its joint zeros, links and twists shared by every
// scan, joint noise per pose; model/arm.h).
enum class RobotErrorModel { kRigidPerScan, kArm };

// lpcal montecarlo --mode (solver/monte_carlo.h).
enum class MonteCarloMode { kNoise, kStarts, kHandEye, kStated };

// Where a pose's starting values come from: the configuration's numbers, or the data
// ("value": "auto", solver/auto_start.h). The names are those of the result's record.
enum class StartSource { kGiven, kAuto };
// lpcal verify's answer to what moved when a calibration no longer holds (solver/verify.h).
enum class LikelyCause { kNone, kHandEye, kIntrinsics, kPlate, kUnknown };

const char* ToString(SolverMethod value);
const char* ToString(LossType value);
const char* ToString(ResidualForm value);
const char* ToString(LinearSolver value);
const char* ToString(CovarianceType value);
const char* ToString(RobotErrorModel value);
const char* ToString(MonteCarloMode value);
const char* ToString(StartSource value);
const char* ToString(LikelyCause value);

// false (and *value unchanged) when `name` is none of the choices.
bool FromString(const std::string& name, SolverMethod* value);
bool FromString(const std::string& name, LossType* value);
bool FromString(const std::string& name, ResidualForm* value);
bool FromString(const std::string& name, LinearSolver* value);
bool FromString(const std::string& name, CovarianceType* value);
bool FromString(const std::string& name, RobotErrorModel* value);
bool FromString(const std::string& name, MonteCarloMode* value);
bool FromString(const std::string& name, StartSource* value);
bool FromString(const std::string& name, LikelyCause* value);

// The names of every choice of the enum of `any`, quoted: "\"a\", \"b\" or \"c\"".
std::string Choices(SolverMethod any);
std::string Choices(LossType any);
std::string Choices(ResidualForm any);
std::string Choices(LinearSolver any);
std::string Choices(CovarianceType any);
std::string Choices(RobotErrorModel any);
std::string Choices(MonteCarloMode any);
std::string Choices(StartSource any);
std::string Choices(LikelyCause any);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_TYPES_H_
