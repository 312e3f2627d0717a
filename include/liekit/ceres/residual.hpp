// Any optim::ResidualFunction (a marginalization prior, a posegraph factor) as a Ceres cost
// function, so the same block serves both solvers, and a whole optim::Problem copied into a
// ceres::Problem (same variables in place, same blocks, losses as ceres::LossFunction).  Needs
// the `ceres` and `optim` components (the Ceres layer's adaptor of optim's types).
//
//   ceres_problem.AddResidualBlock(new liekit::optim::CeresResidual(m.prior, {&manifold_se3, ...}),
//                                  nullptr, blocks...);
//   liekit::optim::to_ceres(problem, ceres_problem, [&](int) { return &manifold_se3; });
//   liekit::optim::to_ceres<SE3d>(problem, ceres_problem);  // every variable an SE3d
//
// The function gives right Jacobians J_r (tangent); Ceres wants them in the ambient coefficients
// and multiplies by PlusJacobian, so the block returns J_r * MinusJacobian(x), which Ceres maps
// back to J_r exactly (MinusJacobian * PlusJacobian = I for liekit::CeresManifold; see
// detail::write_jacobian in ceres/manifold.hpp).
#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "../optim/problem.hpp"
#include "manifold.hpp"

namespace liekit::optim {

class CeresResidual final : public ceres::CostFunction {
 public:
  // manifolds[i] is the manifold of parameter block i (not owned; it must outlive this).
  CeresResidual(std::shared_ptr<const ResidualFunction> function,
                std::vector<const ceres::Manifold*> manifolds)
      : function_(std::move(function)), manifolds_(std::move(manifolds)) {
    liekit::detail::require(function_ != nullptr, "optim::CeresResidual", "null function");
    const auto& sizes = function_->tangent_sizes();
    liekit::detail::require(sizes.size() == manifolds_.size(), "optim::CeresResidual",
                            "one manifold per variable");
    set_num_residuals(function_->num_residuals());
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      liekit::detail::require(manifolds_[i] != nullptr && manifolds_[i]->TangentSize() == sizes[i],
                              "optim::CeresResidual", "manifold ", i, " does not match");
      mutable_parameter_block_sizes()->push_back(manifolds_[i]->AmbientSize());
    }
  }

  // Allocates its tangent Jacobians per call: Ceres may evaluate blocks from several threads.
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    const auto& sizes = function_->tangent_sizes();
    const int m = num_residuals();
    std::vector<double*> js(sizes.size(), nullptr);  // the function wants an array of nulls
    if (J == nullptr) return function_->evaluate(x, r, js.data());
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Jt(
        sizes.size());
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      if (J[i] == nullptr) continue;
      Jt[i].resize(m, sizes[i]);
      js[i] = Jt[i].data();
    }
    if (!function_->evaluate(x, r, js.data())) return false;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      if (J[i] == nullptr) continue;
      const int d = sizes[i], a = manifolds_[i]->AmbientSize();
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(d, a);
      if (!manifolds_[i]->MinusJacobian(x[i], M.data())) return false;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          J[i], m, a) = Jt[i] * M;
    }
    return true;
  }

 private:
  std::shared_ptr<const ResidualFunction> function_;
  std::vector<const ceres::Manifold*> manifolds_;
};

// An optim::Loss for Ceres (which applies its own second-order correction: same objective).
class CeresLoss final : public ceres::LossFunction {
 public:
  explicit CeresLoss(std::shared_ptr<const Loss> loss) : loss_(std::move(loss)) {}
  void Evaluate(double s, double rho[3]) const override { loss_->evaluate(s, rho); }

 private:
  std::shared_ptr<const Loss> loss_;
};

// Adds every variable and block of `problem` to `out` (which must take ownership of cost and
// loss functions, the default); manifold(i) is the ceres::Manifold of variable i (not owned:
// use Problem::Options::manifold_ownership = DO_NOT_TAKE_OWNERSHIP when it is shared).
template <class ManifoldOf>
void to_ceres(const Problem& problem, ceres::Problem& out, ManifoldOf&& manifold) {
  std::vector<const ceres::Manifold*> manifolds;
  for (int i = 0; i < problem.num_variables(); ++i) {
    const Problem::Variable& v = problem.variable(i);
    manifolds.push_back(manifold(i));
    out.AddParameterBlock(v.data, v.ambient_size, const_cast<ceres::Manifold*>(manifolds.back()));
  }
  for (int k = 0; k < problem.num_residual_blocks(); ++k) {
    const Problem::Block& b = problem.block(k);
    std::vector<const ceres::Manifold*> ms;
    std::vector<double*> blocks;
    for (const int i : b.variables) {
      ms.push_back(manifolds[static_cast<std::size_t>(i)]);
      blocks.push_back(problem.variable(i).data);
    }
    out.AddResidualBlock(new CeresResidual(b.function, std::move(ms)),
                         b.loss ? new CeresLoss(b.loss) : nullptr, blocks);
  }
  for (int i = 0; i < problem.num_variables(); ++i) {
    if (problem.variable(i).constant) out.SetParameterBlockConstant(problem.variable(i).data);
  }
}

// The same for a problem whose variables are all elements of G (a pose graph): one
// CeresManifold<G> for all of them, owned by `out`, which must take ownership of manifolds (the
// default; Ceres deletes a manifold shared by several blocks once).
template <class G>
void to_ceres(const Problem& problem, ceres::Problem& out) {
  if (problem.num_variables() == 0) return;
  const auto* manifold = new CeresManifold<G>;
  to_ceres(problem, out, [manifold](int) { return manifold; });
}

}  // namespace liekit::optim
