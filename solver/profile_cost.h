// All residuals of one profile as one Ceres residual block (one robot pose per profile).
//
//   e_i = Ref_b(X_R,i, Y_R,i) - Z_R,i,   i = 0 .. n-1     (PointResidual, per point)
//   r_i = sign(e_i) sqrt(rho(e_i^2))                        (the point's loss, point_loss.h)
//
// Blocks: intrinsics [12], flange_from_sensor [6], base_from_plate [6]; n residuals (mm).
// The Jacobian is autodiff, composed by the chain rule at the frame boundary so that the
// Jets stay narrow:
//   plate_from_sensor(hand-eye, plate)   once per profile, Jet<12> over the 12 pose numbers;
//   P_S(intrinsics; u_i, v_i)            per point, Jet<12> over the intrinsics;
//   grad Ref_b(X_R, Y_R)                 per point, Jet<2>;
//   de/dintr = w^T R dP_S/dintr,   de/dpose = w^T (dR P_S + dt),   w = (dRef/dX, dRef/dY, -1).
// One block per profile is about 2x faster and 3x leaner than one per point at 4 M points.
#ifndef LPCAL_SOLVER_PROFILE_COST_H_
#define LPCAL_SOLVER_PROFILE_COST_H_

#include <ceres/cost_function.h>

#include <cstdint>

#include "model/plate.h"
#include "model/pose.h"
#include "solver/point_loss.h"

namespace lpcal {

class ProfileCost : public ceres::CostFunction {
 public:
  // u, v point into storage that outlives the cost function.
  ProfileCost(const PlateGeometry& plate, const Rigid3<double>& base_from_flange, const uint16_t* u,
              const double* v, int num_points, const PlateSurface& surface,
              const PointLoss& loss = PointLoss::Squared());

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const PlateGeometry plate_;
  const Rigid3<double> base_from_flange_;
  const uint16_t* const u_;
  const double* const v_;
  const int n_;
  const PlateSurface surface_;
  const PointLoss loss_;
};

}  // namespace lpcal

#endif  // LPCAL_SOLVER_PROFILE_COST_H_
