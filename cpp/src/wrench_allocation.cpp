#include "gtmr/wrench_allocation.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "detail/dense_qp.hpp"
#include "detail/exact_programs.hpp"
#include "detail/invalid_argument.hpp"
#include "detail/option_table.hpp"
#include "gtmr/allocation.hpp"
#include "gtmr/hover.hpp"
#include "gtmr/polytope.hpp"

namespace gtmr {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// Tikhonov weight of the effort in the closest-wrench QP (docs/model.md 14): it picks one
// input among those that produce the closest wrench and moves that wrench by O(1e-10).
constexpr double kClosestRegularization = 1e-10;
// An interior-point solution counts when its largest residual is below this (normalized).
constexpr double kQpAccept = 1e-8;
}  // namespace

const char* allocation_status_name(AllocationStatus s) {
  switch (s) {
    case AllocationStatus::feasible_unique:
      return "feasible_unique";
    case AllocationStatus::feasible:
      return "feasible";
    case AllocationStatus::infeasible:
      return "infeasible";
  }
  return "infeasible";
}

const OptionLimits& allocation_option_limits() {
  using namespace detail;
  static const OptionLimits table = {
      positive("effort_weights", "1", "weight R_i of (u_i - u_ref,i)^2 in the effort (one per rotor)"),
      finite("reference", "unit input", "reference input u_ref,i of the effort (one per rotor)"),
      positive("wrench_weights", "1/N^2, 1/(N m)^2",
               "weight q_k of the wrench error (fx, fy, fz, tx, ty, tz) when the wrench is not attainable"),
  };
  return table;
}

struct WrenchAllocator::Impl {
  int n = 0, nw = 0, rank = 0;
  std::vector<int> work;
  detail::Normalized q;
  Vec6 unit;       // physical units of the normalized wrench components
  Mat6X W;         // normalized, working columns (6 x nw)
  MatX E;          // rank x nw: orthonormal rows spanning Im W^T (the rank-decided equalities)
  MatX E_full;     // the same over all n inputs (zeros on failed rotors)
  MatX from_rows;  // rank x 6: W u = w gives E u = from_rows w
  MatX span;       // 6 x rank: orthonormal basis of Im W
  MatX kernel;     // nw x (nw - rank): orthonormal basis of Ker W
  VecX R, u_ref;   // normalized effort weights and reference (working rotors)
  VecX R_full, u_ref_full, u_max_w;
  MatX WtQ;  // W^T Q (nw x 6)
  bool margin = true;
  double effort_scale = 1.0;  // sqrt(max R): R is stored divided by its largest entry
  double tol = 0.0;           // the feasibility tolerance on the margin (normalized)
  detail::DenseQp eq_qp, closest_qp;
  // Per-call buffers.
  VecX b, g, v;

  Impl(const Platform& p, const AllocationOptions& o, detail::Normalized nq, std::vector<int> w, int r_rank)
      : n(static_cast<int>(p.rotors.size())),
        nw(static_cast<int>(w.size())),
        rank(r_rank),
        work(std::move(w)),
        q(std::move(nq)),
        margin(o.margin),
        eq_qp(static_cast<int>(work.size()), r_rank),
        closest_qp(static_cast<int>(work.size()), 0) {}
};

namespace {

VecX option_vector(const VecX& given, int size, double fill, const OptionLimit& limit, const std::string& what) {
  if (given.size() == 0) return VecX::Constant(size, fill);
  if (given.size() != size)
    detail::invalid(limit.name + " with " + std::to_string(given.size()) + " entries",
                    std::to_string(size) + " entries (" + what + ")");
  for (int i = 0; i < size; ++i) check(limit, given[i], limit.name + "[" + std::to_string(i) + "]");
  return given;
}

// The rank decision of W over the working rotors of a normalized platform.
RowSpace wrench_row_space(const detail::Normalized& q, const std::vector<int>& work, Mat6X& W) {
  W.resize(6, static_cast<Eigen::Index>(work.size()));
  for (std::size_t j = 0; j < work.size(); ++j) {
    W.col(static_cast<Eigen::Index>(j)) << q.F.col(work[j]), q.M.col(work[j]);
  }
  return row_space(W, kRankTolerance, 1.0);
}

}  // namespace

WrenchAllocator::WrenchAllocator(const Platform& p, const AllocationOptions& o) {
  validate(p);
  const int n = static_cast<int>(p.rotors.size());
  const OptionLimits& limits = allocation_option_limits();
  const VecX R = option_vector(o.effort_weights, n, 1.0, find_limit(limits, "effort_weights"), "one per rotor");
  const VecX u_ref = option_vector(o.reference, n, 0.0, find_limit(limits, "reference"), "one per rotor");
  const double l = characteristic_length(p) > 0.0 ? characteristic_length(p) : 1.0;
  VecX qdefault(6);
  qdefault << 1.0, 1.0, 1.0, 1.0 / (l * l), 1.0 / (l * l), 1.0 / (l * l);
  const VecX qw =
      option_vector(o.wrench_weights, 6, 0.0, find_limit(limits, "wrench_weights"), "fx, fy, fz, tx, ty, tz");
  const VecX qphys = o.wrench_weights.size() == 0 ? qdefault : qw;

  detail::Normalized nq = detail::normalize_validated(p, o.failed);
  std::vector<int> work;
  for (int i = 0; i < n; ++i)
    if (nq.u_max[i] > 0.0) work.push_back(i);
  if (work.empty()) throw std::invalid_argument("failed: every rotor is off; expected at least one working rotor");
  Mat6X W;
  const RowSpace rs = wrench_row_space(nq, work, W);
  impl_ = std::make_unique<Impl>(p, o, std::move(nq), std::move(work), rs.rank);
  Impl& I = *impl_;
  const double fs = I.q.scales.force, ls = I.q.scales.length, us = I.q.scales.input;
  I.unit << fs, fs, fs, fs * ls, fs * ls, fs * ls;
  I.W = W;
  I.E = rs.basis;
  I.from_rows = rs.from_rows;
  I.span = rs.U.leftCols(rs.rank);
  I.kernel = kernel_of(rs);
  I.E_full = MatX::Zero(I.rank, n);
  I.R_full = VecX::Zero(n);
  I.u_ref_full = VecX::Zero(n);
  I.R.resize(I.nw);
  I.u_ref.resize(I.nw);
  I.u_max_w.resize(I.nw);
  const double Rmax = R.maxCoeff();
  I.effort_scale = std::sqrt(Rmax);
  for (int j = 0; j < I.nw; ++j) {
    const int i = I.work[static_cast<std::size_t>(j)];
    I.E_full.col(i) = I.E.col(j);
    I.R[j] = R[i] / Rmax;  // the minimiser does not depend on a common factor
    I.u_ref[j] = u_ref[i] / us;
    I.u_max_w[j] = I.q.u_max[i];
    I.R_full[i] = I.R[j];
    I.u_ref_full[i] = I.u_ref[j];
  }
  for (int i = 0; i < n; ++i)
    if (I.q.u_max[i] <= 0.0) I.R_full[i] = 1.0;  // fixed at 0 anyway
  // Wrench weights on the normalized components, scaled to a largest weight of 1.
  Vec6 Q = qphys.array() * I.unit.array().square();
  Q /= Q.maxCoeff();
  I.WtQ = I.W.transpose() * Q.asDiagonal();
  I.tol = kGeometryTolerance * (I.nw > 0 ? I.u_max_w.maxCoeff() : 1.0);
  if (I.nw > 0) {
    const VecX lb = VecX::Zero(I.nw);
    I.eq_qp.set_H(MatX(I.R.asDiagonal()));
    I.eq_qp.set_g(-I.R.cwiseProduct(I.u_ref));
    I.eq_qp.set_A(I.E);
    I.eq_qp.set_bounds(lb, I.u_max_w);
    I.closest_qp.set_H(MatX(I.WtQ * I.W) + MatX((kClosestRegularization * I.R).asDiagonal()));
    I.closest_qp.set_bounds(lb, I.u_max_w);
  }
  I.b.resize(I.rank);
  I.g.resize(I.nw);
  I.v.resize(I.nw);
}

WrenchAllocator::~WrenchAllocator() = default;
WrenchAllocator::WrenchAllocator(WrenchAllocator&&) noexcept = default;
WrenchAllocator& WrenchAllocator::operator=(WrenchAllocator&&) noexcept = default;

int WrenchAllocator::rotors() const { return impl_->n; }

AllocationResult WrenchAllocator::allocate(const Vec6& wrench) {
  AllocationResult r;
  allocate(wrench, r);
  return r;
}

void WrenchAllocator::allocate(const Vec6& wrench, AllocationResult& out) {
  static const char* names[] = {"fx", "fy", "fz", "tx", "ty", "tz"};
  for (int k = 0; k < 6; ++k)
    if (!std::isfinite(wrench[k]))
      detail::invalid(std::string("wrench ") + names[k], detail::number_text(wrench[k]),
                      k < 3 ? "a finite force [N]" : "a finite moment [N m]");
  Impl& I = *impl_;
  const Vec6 w = wrench.cwiseQuotient(I.unit);  // normalized
  out.input.setZero(I.n);
  out.margin = I.margin ? -kInf : kNaN;
  out.qp_status = 0;
  out.qp_iterations = 0;
  // w outside Im W (beyond the rank tolerance) is unattainable whatever the bounds.
  const bool in_span = I.nw > 0 && (w - I.span * (I.span.transpose() * w)).norm() <= 1e-9 * std::max(1.0, w.norm());
  bool feasible = false;
  if (in_span) I.b.noalias() = I.from_rows * w;
  VecX u_lp;
  if (in_span && I.margin) {
    double t = 0.0;
    if (detail::margin_lp(I.E_full, I.b, I.q.u_max, t, u_lp)) {
      out.margin = t;
      feasible = t >= -I.tol;
    }
  }
  bool solved = false;
  if (in_span && (feasible || !I.margin)) {
    // Least effort among the exact solutions: HPIPM, or CGAL's exact QP when the
    // interior-point method does not converge (a solution set on the boundary of W U).
    I.eq_qp.set_b(I.b);
    const detail::DenseQpOutcome qo = I.eq_qp.solve();
    out.qp_status = qo.status;
    out.qp_iterations = qo.iterations;
    if (qo.status == 0 && qo.residual <= kQpAccept) {
      I.eq_qp.get_v(I.v);
      for (int j = 0; j < I.nw; ++j) out.input[I.work[static_cast<std::size_t>(j)]] = I.v[j];
      solved = feasible = true;
    } else if (I.margin) {
      VecX u;
      double objective;
      if (detail::least_effort_qp(I.E_full, I.b, I.q.u_max, I.R_full, I.u_ref_full, u, objective)) {
        out.input = u;
        out.qp_status = -1;
        solved = true;
      } else {
        // Feasible only within the tolerance (a wrench on the boundary of W U, its data
        // rounded just outside): the exact QP has no solution, the LP's input is the answer.
        out.input = u_lp.cwiseMax(0.0).cwiseMin(I.q.u_max);
        out.qp_status = -2;
        solved = true;
      }
    }
  }
  if (!solved) {
    // The attainable wrench closest to w: min |W u - w|_Q^2 (+ a 1e-10 effort term) over the box.
    feasible = false;
    if (I.nw > 0) {
      I.g.noalias() = -(I.WtQ * w);
      I.g -= kClosestRegularization * I.R.cwiseProduct(I.u_ref);
      I.closest_qp.set_g(I.g);
      const detail::DenseQpOutcome qo = I.closest_qp.solve();
      out.qp_status = qo.status;
      out.qp_iterations += qo.iterations;
      I.closest_qp.get_v(I.v);
      for (int j = 0; j < I.nw; ++j)
        out.input[I.work[static_cast<std::size_t>(j)]] = std::min(std::max(I.v[j], 0.0), I.u_max_w[j]);
    }
  }
  if (!feasible) {
    out.status = AllocationStatus::infeasible;
  } else if (I.rank == I.nw) {
    out.status = AllocationStatus::feasible_unique;
  } else if (!I.margin || out.margin > I.tol) {
    out.status = AllocationStatus::feasible;  // an interior point: the kernel moves it
  } else {
    // On the boundary of W U: a single input exactly when the solution set has no width
    // along any kernel direction (two exact LPs per direction).
    bool point = true;
    for (Eigen::Index k = 0; k < I.kernel.cols() && point; ++k) {
      VecX c = VecX::Zero(I.n);
      for (int j = 0; j < I.nw; ++j) c[I.work[static_cast<std::size_t>(j)]] = I.kernel(j, k);
      double lo, hi;
      point = !detail::linear_range(I.E_full, I.b, I.q.u_max, c, lo, hi) || hi - lo <= I.tol;
    }
    out.status = point ? AllocationStatus::feasible_unique : AllocationStatus::feasible;
  }
  // Back to physical units.
  const double us = I.q.scales.input;
  Vec6 achieved = Vec6::Zero();
  for (int j = 0; j < I.nw; ++j) achieved += I.W.col(j) * out.input[I.work[static_cast<std::size_t>(j)]];
  out.wrench = achieved.cwiseProduct(I.unit);
  out.residual = wrench - out.wrench;
  double effort = 0.0;
  for (int j = 0; j < I.nw; ++j) {
    const double d = out.input[I.work[static_cast<std::size_t>(j)]] - I.u_ref[j];
    effort += I.R[j] * d * d;
  }
  out.input *= us;
  out.effort = std::sqrt(effort) * us * I.effort_scale;
  if (I.margin) out.margin *= us;
}

AllocationResult allocate(const Platform& platform, const Vec6& wrench, const AllocationOptions& options) {
  return WrenchAllocator(platform, options).allocate(wrench);
}

Vec6 hover_wrench(const Platform& platform, double roll, double pitch) {
  detail::check_finite(roll, "roll", "a finite angle [rad]");
  detail::check_finite(pitch, "pitch", "a finite angle [rad]");
  Vec6 w = Vec6::Zero();
  w.head<3>() = hover_force(platform) *
                Vec3(-std::sin(pitch), std::sin(roll) * std::cos(pitch), std::cos(roll) * std::cos(pitch));
  return w;
}

}  // namespace gtmr
