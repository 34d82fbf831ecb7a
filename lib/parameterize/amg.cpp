/// \file amg.cpp
/// Smoothed-aggregation AMG preconditioned conjugate gradients (see amg.hpp).

#include "amg.hpp"
#include "sparse_position.hpp"

#include <algorithm>
#include <cmath>

namespace diskify::param {
namespace {

using Matrix = AmgSolver::Matrix;

/// j is a strong neighbour of i on level l when |a_ij| >= kStrength 2^-l sqrt(a_ii a_jj) (Vanek et
/// al.'s epsilon for 2D problems).
constexpr double kStrength = 0.08;
/// Levels stop coarsening at this many unknowns (then one direct factorization) ...
constexpr int kCoarsest = 400;
/// ... or when a level keeps more than this fraction of its unknowns, or at this many levels.
constexpr double kMinCoarsening = 0.5;
constexpr int kMaxLevels = 25;
/// coarse_enough(): a coarsest level of at most this many unknowns.
constexpr int kCoarsestAccepted = 2000;
/// A level that stops coarsening is aggregated again with every connection strong when the
/// system has at least this many unknowns. Smaller ones are factored faster: slim on
/// beast_quads' 33k-vertex disk took 2.8 s that way against 1.0 s factored. stanford-bunny at
/// level 1 (disks of 106k and 129k vertices) took 5.0 s against 12.4 s.
constexpr Eigen::Index kPlainAggregationMin = 65536;
/// Power iterations that estimate the spectral radius of D^-1 A for the prolongator's smoothing.
constexpr int kPowerIterations = 12;

/// Aggregates of the strongly connected unknowns of a (full symmetric), Vanek et al.'s three
/// passes: whole strong neighbourhoods first, then each left-over unknown joins the aggregate it
/// is most strongly connected to, then what remains forms aggregates with its free neighbours.
/// Returns the number of aggregates; agg[i] is unknown i's.
int aggregate(const Matrix& a, const Eigen::VectorXd& diagonal, double strength,
              std::vector<int>& agg) {
  const int n = static_cast<int>(a.rows());
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  const double* value = a.valuePtr();
  auto strong = [&](int i, int k) {
    const int j = inner[k];
    return j != i &&
           std::abs(value[k]) >= strength * std::sqrt(std::abs(diagonal[i] * diagonal[j]));
  };
  agg.assign(static_cast<std::size_t>(n), -1);
  int count = 0;
  // Pass 1: an unknown whose strong neighbours are all free takes them into a new aggregate.
  for (int i = 0; i < n; ++i) {
    if (agg[i] >= 0) continue;
    bool free = true;
    for (int k = outer[i]; k < outer[i + 1] && free; ++k)
      if (strong(i, k) && agg[inner[k]] >= 0) free = false;
    if (!free) continue;
    agg[i] = count;
    for (int k = outer[i]; k < outer[i + 1]; ++k)
      if (strong(i, k)) agg[inner[k]] = count;
    ++count;
  }
  // Pass 2: the others join the pass-1 aggregate of their strongest aggregated neighbour.
  std::vector<int> first = agg;
  for (int i = 0; i < n; ++i) {
    if (first[i] >= 0) continue;
    double best = 0.0;
    for (int k = outer[i]; k < outer[i + 1]; ++k) {
      if (!strong(i, k) || first[inner[k]] < 0) continue;
      const double s = std::abs(value[k]);
      if (s > best) {
        best = s;
        agg[i] = first[inner[k]];
      }
    }
  }
  // Pass 3: what is still free (no strong neighbour in an aggregate) forms aggregates with its
  // free strong neighbours.
  for (int i = 0; i < n; ++i) {
    if (agg[i] >= 0) continue;
    agg[i] = count;
    for (int k = outer[i]; k < outer[i + 1]; ++k)
      if (strong(i, k) && agg[inner[k]] < 0) agg[inner[k]] = count;
    ++count;
  }
  return count;
}

Eigen::VectorXd diagonal_of(const Matrix& a) {
  Eigen::VectorXd d = a.diagonal();
  // A zero diagonal (an unknown without a stiffness) would make the smoother divide by zero;
  // such a matrix is not SPD, and its factorization reports it at the coarsest level.
  for (Eigen::Index i = 0; i < d.size(); ++i)
    if (!(d[i] > 0.0)) d[i] = 1.0;
  return d;
}

/// The largest eigenvalue of D^-1 A (power iteration from a fixed vector: deterministic).
double spectral_radius(const Matrix& a, const Eigen::VectorXd& inverse_diagonal) {
  const Eigen::Index n = a.rows();
  Eigen::VectorXd v(n), w(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = 1.0 + static_cast<double>(i % 7) / 7.0;
  v.normalize();
  double rho = 1.0;
  for (int it = 0; it < kPowerIterations; ++it) {
    w.noalias() = a * v;
    w = w.cwiseProduct(inverse_diagonal);
    rho = w.norm();
    if (!(rho > 0.0) || !std::isfinite(rho)) return 1.0;
    v = w / rho;
  }
  return rho;
}

using Block = AmgSolver::Block;

/// out.row(i) = sum over column i of m of m(j, i) in.row(j): m x for a symmetric m, m^T x for
/// any m (column-major storage, so each output row is one gather).
void gather(const Matrix& m, const Block& in, Block& out) {
  const int cols = static_cast<int>(m.cols());
  const int* outer = m.outerIndexPtr();
  const int* inner = m.innerIndexPtr();
  const double* value = m.valuePtr();
  const double* x = in.data();
  out.resize(cols, 2);
  double* y = out.data();
  for (int i = 0; i < cols; ++i) {
    double s0 = 0.0, s1 = 0.0;
    for (int k = outer[i]; k < outer[i + 1]; ++k) {
      const double v = value[k];
      const int j = inner[k];
      s0 += v * x[2 * j];
      s1 += v * x[2 * j + 1];
    }
    y[2 * i] = s0;
    y[2 * i + 1] = s1;
  }
}

/// Gauss-Seidel sweep on a x = b, both columns (a full symmetric, so column i is row i), in the
/// residual form x_i += (b_i - (a x)_i) / a_ii: the row's sum includes the diagonal, so the loop
/// has no branch.
void gauss_seidel(const Matrix& a, const Eigen::VectorXd& inverse_diagonal, const Block& b,
                  Block& x, bool forward) {
  const int n = static_cast<int>(a.rows());
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  const double* value = a.valuePtr();
  const double* rhs = b.data();
  double* y = x.data();
  auto relax = [&](int i) {
    double s0 = rhs[2 * i], s1 = rhs[2 * i + 1];
    for (int k = outer[i]; k < outer[i + 1]; ++k) {
      const int j = inner[k];
      s0 -= value[k] * y[2 * j];
      s1 -= value[k] * y[2 * j + 1];
    }
    y[2 * i] += s0 * inverse_diagonal[i];
    y[2 * i + 1] += s1 * inverse_diagonal[i];
  };
  if (forward)
    for (int i = 0; i < n; ++i) relax(i);
  else
    for (int i = n - 1; i >= 0; --i) relax(i);
}

/// c = a b numerically, c's pattern already that of the product (set by multiply() from the
/// same patterns): one dense accumulator column at a time, cleared through c's own pattern, so
/// nothing is allocated or sorted.
void multiply_into(const Matrix& a, const Matrix& b, Matrix& c, std::vector<double>& acc) {
  acc.assign(static_cast<std::size_t>(a.rows()), 0.0);
  const int *a_outer = a.outerIndexPtr(), *a_inner = a.innerIndexPtr();
  const int *b_outer = b.outerIndexPtr(), *b_inner = b.innerIndexPtr();
  const int *c_outer = c.outerIndexPtr(), *c_inner = c.innerIndexPtr();
  const double *a_value = a.valuePtr(), *b_value = b.valuePtr();
  double* c_value = c.valuePtr();
  for (int j = 0; j < static_cast<int>(b.cols()); ++j) {
    for (int k = b_outer[j]; k < b_outer[j + 1]; ++k) {
      const double bv = b_value[k];
      const int col = b_inner[k];
      for (int m = a_outer[col]; m < a_outer[col + 1]; ++m) acc[a_inner[m]] += a_value[m] * bv;
    }
    for (int e = c_outer[j]; e < c_outer[j + 1]; ++e) {
      c_value[e] = acc[c_inner[e]];
      acc[c_inner[e]] = 0.0;
    }
  }
}

/// c = a b: the pattern by one pass with a marker per row (each column's rows sorted), then the
/// values by multiply_into. Replaces Eigen's conservative product, which sorts through a
/// temporary and copies it into c.
void multiply(const Matrix& a, const Matrix& b, Matrix& c, std::vector<double>& acc,
              std::vector<int>& marker, std::vector<int>& rows) {
  const int m = static_cast<int>(a.rows()), cols = static_cast<int>(b.cols());
  const int *a_outer = a.outerIndexPtr(), *a_inner = a.innerIndexPtr();
  const int *b_outer = b.outerIndexPtr(), *b_inner = b.innerIndexPtr();
  marker.assign(static_cast<std::size_t>(m), -1);
  std::vector<int> outer(static_cast<std::size_t>(cols) + 1, 0);
  rows.clear();
  for (int j = 0; j < cols; ++j) {
    const std::size_t begin = rows.size();
    for (int k = b_outer[j]; k < b_outer[j + 1]; ++k) {
      const int col = b_inner[k];
      for (int e = a_outer[col]; e < a_outer[col + 1]; ++e) {
        const int row = a_inner[e];
        if (marker[row] != j) {
          marker[row] = j;
          rows.push_back(row);
        }
      }
    }
    std::sort(rows.begin() + static_cast<std::ptrdiff_t>(begin), rows.end());
    outer[j + 1] = static_cast<int>(rows.size());
  }
  c.resize(m, cols);
  c.resizeNonZeros(static_cast<Eigen::Index>(rows.size()));
  std::copy(outer.begin(), outer.end(), c.outerIndexPtr());
  std::copy(rows.begin(), rows.end(), c.innerIndexPtr());
  multiply_into(a, b, c, acc);
}

}  // namespace

void AmgSolver::copy_lower(const Matrix& lower) {
  const double* from = lower.valuePtr();
  double* to = levels_[0].a.valuePtr();
  for (std::size_t e = 0; e < full_source_.size(); ++e) to[e] = from[full_source_[e]];
}

bool AmgSolver::setup(const Matrix& lower) {
  levels_.clear();
  // Never reallocated: Level's Eigen members are not nothrow-movable, so growing the vector
  // would copy every level built so far.
  levels_.reserve(kMaxLevels);
  levels_.emplace_back();
  levels_[0].a = lower.selfadjointView<Eigen::Lower>();
  levels_[0].a.makeCompressed();
  {  // where each entry of the full matrix comes from in the lower triangle
    const Matrix& a = levels_[0].a;
    full_source_.resize(static_cast<std::size_t>(a.nonZeros()));
    const int *outer = a.outerIndexPtr(), *inner = a.innerIndexPtr();
    for (int j = 0; j < static_cast<int>(a.cols()); ++j)
      for (int e = outer[j]; e < outer[j + 1]; ++e)
        full_source_[e] = value_position(lower, std::max(inner[e], j), std::min(inner[e], j));
  }
  ap_.clear();
  ap_.reserve(kMaxLevels);
  std::vector<int> agg;
  while (static_cast<int>(levels_.size()) < kMaxLevels) {
    Level& fine = levels_.back();
    const int n = static_cast<int>(fine.a.rows());
    if (n <= kCoarsest) break;
    const Eigen::VectorXd diagonal = diagonal_of(fine.a);
    fine.inverse_diagonal = diagonal.cwiseInverse();
    // Vanek et al.'s threshold, halved at every coarser level.
    const double strength = kStrength * std::ldexp(1.0, -static_cast<int>(levels_.size() - 1));
    int nc = aggregate(fine.a, diagonal, strength, agg);
    // Weights that vary by orders of magnitude (slim's proxy at a squeezed start) leave most
    // unknowns without a strong neighbour, and the level stops coarsening: then, for a large
    // system, every connection counts (plain aggregation by the matrix graph: a weaker but
    // valid preconditioner) rather than handing the whole chart to a factorization.
    if (nc >= kMinCoarsening * n && levels_[0].a.rows() >= kPlainAggregationMin)
      nc = aggregate(fine.a, diagonal, 0.0, agg);
    if (nc >= kMinCoarsening * n || nc < 1) break;
    // Tentative prolongator: 1 at (i, agg[i]); smoothed, P = (I - omega D^-1 A) P0 with
    // omega = 4 / (3 rho(D^-1 A)).
    Matrix p0(n, nc);
    {
      std::vector<Eigen::Triplet<double>> t;
      t.reserve(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) t.emplace_back(i, agg[i], 1.0);
      p0.setFromTriplets(t.begin(), t.end());
    }
    const double omega = 4.0 / (3.0 * spectral_radius(fine.a, fine.inverse_diagonal));
    // A P0 holds P0's pattern (a_ii is in it), so P is A P0's pattern with new values (built
    // in place: Eigen's sparse difference would insert entry by entry).
    multiply(fine.a, p0, fine.p, accumulator_, marker_, rows_);
    for (int c = 0; c < nc; ++c)
      for (Matrix::InnerIterator e(fine.p, c); e; ++e)
        e.valueRef() =
            (agg[e.row()] == c ? 1.0 : 0.0) - omega * fine.inverse_diagonal[e.row()] * e.value();
    fine.p.prune(0.0);
    fine.p.makeCompressed();
    fine.r = fine.p.transpose();
    fine.r.makeCompressed();
    Level coarse;
    ap_.emplace_back();
    multiply(fine.a, fine.p, ap_.back(), accumulator_, marker_, rows_);
    multiply(fine.r, ap_.back(), coarse.a, accumulator_, marker_, rows_);
    levels_.push_back(std::move(coarse));
  }
  return finish_hierarchy();
}

bool AmgSolver::update(const Matrix& lower) {
  if (levels_.empty()) return setup(lower);
  copy_lower(lower);
  for (std::size_t l = 0; l + 1 < levels_.size(); ++l) {
    multiply_into(levels_[l].a, levels_[l].p, ap_[l], accumulator_);
    multiply_into(levels_[l].r, ap_[l], levels_[l + 1].a, accumulator_);
  }
  return finish_hierarchy();
}

bool AmgSolver::coarse_enough() const {
  return !levels_.empty() && levels_.back().a.rows() <= kCoarsestAccepted;
}

bool AmgSolver::finish_hierarchy() {
  for (Level& lv : levels_) {
    lv.inverse_diagonal = diagonal_of(lv.a).cwiseInverse();
    lv.x.resize(lv.a.rows(), 2);
    lv.b.resize(lv.a.rows(), 2);
    lv.residual.resize(lv.a.rows(), 2);
  }
  coarsest_.compute(levels_.back().a);
  return coarsest_.info() == Eigen::Success;
}

void AmgSolver::cycle(int l) {
  Level& lv = levels_[l];
  if (l + 1 == static_cast<int>(levels_.size())) {
    lv.x.resize(lv.b.rows(), 2);
    for (int k = 0; k < 2; ++k) lv.x.col(k) = coarsest_.solve(lv.b.col(k));
    return;
  }
  lv.x.setZero(lv.b.rows(), 2);
  gauss_seidel(lv.a, lv.inverse_diagonal, lv.b, lv.x, true);
  gather(lv.a, lv.x, lv.residual);
  lv.residual = lv.b - lv.residual;
  Level& next = levels_[l + 1];
  gather(lv.p, lv.residual, next.b);  // P^T r
  cycle(l + 1);
  gather(lv.r, next.x, lv.residual);  // P x_coarse
  lv.x += lv.residual;
  gauss_seidel(lv.a, lv.inverse_diagonal, lv.b, lv.x, false);
}

void AmgSolver::precondition(const Block& r, Block& z) {
  levels_[0].b = r;
  cycle(0);
  z = levels_[0].x;
}

int AmgSolver::solve_nonsymmetric(const Matrix& a_t, const Block& b, Block& x, double tolerance,
                                  int max_iterations) {
  const Eigen::Index n = a_t.rows();
  x.setZero(n, 2);
  const Eigen::RowVector2d b_norm = b.colwise().norm();
  const Eigen::RowVector2d target = tolerance * b_norm;
  bool done[2] = {!(b_norm[0] > 0.0), !(b_norm[1] > 0.0)};
  if (done[0] && done[1]) return 0;
  r_ = b;
  r0_ = b;
  p_.setZero(n, 2);
  q_.setZero(n, 2);  // v
  double rho[2] = {1.0, 1.0}, alpha[2] = {1.0, 1.0}, omega[2] = {1.0, 1.0};
  for (int it = 1; it <= max_iterations; ++it) {
    for (int k = 0; k < 2; ++k) {
      if (done[k]) {
        p_.col(k).setZero();
        continue;
      }
      const double rho_new = r0_.col(k).dot(r_.col(k));
      if (!(rho_new != 0.0) || !std::isfinite(rho_new)) return max_iterations + 1;
      const double beta = (rho_new / rho[k]) * (alpha[k] / omega[k]);
      p_.col(k) = r_.col(k) + beta * (p_.col(k) - omega[k] * q_.col(k));
      rho[k] = rho_new;
    }
    precondition(p_, z_);
    gather(a_t, z_, q_);
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      const double den = r0_.col(k).dot(q_.col(k));
      if (!(den != 0.0) || !std::isfinite(den)) return max_iterations + 1;
      alpha[k] = rho[k] / den;
    }
    s_ = r_;
    for (int k = 0; k < 2; ++k)
      if (!done[k]) s_.col(k) -= alpha[k] * q_.col(k);
    precondition(s_, zs_);
    gather(a_t, zs_, t_);
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      const double tt = t_.col(k).squaredNorm();
      omega[k] = tt > 0.0 ? t_.col(k).dot(s_.col(k)) / tt : 0.0;
      x.col(k) += alpha[k] * z_.col(k) + omega[k] * zs_.col(k);
      r_.col(k) = s_.col(k) - omega[k] * t_.col(k);
      if (r_.col(k).norm() <= target[k])
        done[k] = true;
      else if (!(omega[k] != 0.0) || !std::isfinite(omega[k]))
        return max_iterations + 1;
    }
    if (done[0] && done[1]) return it;
  }
  return max_iterations + 1;
}

int AmgSolver::solve(const Block& b, Block& x, double tolerance, int max_iterations) {
  const Matrix& a = levels_[0].a;
  const Eigen::Index n = a.rows();
  x.setZero(n, 2);
  const Eigen::RowVector2d b_norm = b.colwise().norm();
  Eigen::RowVector2d target = tolerance * b_norm;
  bool done[2] = {!(b_norm[0] > 0.0), !(b_norm[1] > 0.0)};
  if (done[0] && done[1]) return 0;
  r_ = b;
  precondition(r_, z_);
  p_ = z_;
  Eigen::RowVector2d rz = (r_.cwiseProduct(z_)).colwise().sum();
  for (int it = 1; it <= max_iterations; ++it) {
    gather(a, p_, q_);
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      const double pq = p_.col(k).dot(q_.col(k));
      if (!(pq > 0.0)) return max_iterations + 1;  // not SPD (or a breakdown)
      const double alpha = rz[k] / pq;
      x.col(k) += alpha * p_.col(k);
      r_.col(k) -= alpha * q_.col(k);
      if (r_.col(k).norm() <= target[k]) done[k] = true;
    }
    if (done[0] && done[1]) return it;
    precondition(r_, z_);
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      const double rz_new = r_.col(k).dot(z_.col(k));
      p_.col(k) = z_.col(k) + (rz_new / rz[k]) * p_.col(k);
      rz[k] = rz_new;
    }
  }
  return max_iterations + 1;
}

}  // namespace diskify::param
