/// \file amg.cpp
/// Smoothed-aggregation AMG preconditioned conjugate gradients (see amg.hpp).

#include "amg.hpp"
#include "sparse_position.hpp"

#include <algorithm>
#include <cmath>

#ifdef _OPENMP
#include <omp.h>
#endif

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
/// Passes over at least this many rows or columns run on the solver's threads (set_threads),
/// scheduled dynamically: on a shared machine one thread may be held up, and the others then
/// take its share instead of waiting for it (each output entry is still one thread's, in a
/// fixed order, so the bits stay the same).
constexpr int kParallelFrom = 8192;
/// The calling thread's index in its OpenMP team (0 outside one).
int thread_index() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/// Threads for a pass over `size` rows: `threads` if the pass is long enough, else 1.
int pass_threads(int threads, Eigen::Index size) {
  return size >= kParallelFrom ? threads : 1;
}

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

/// What gather() does with the sum of each output row.
enum class Gather { set, add, residual };

/// out.row(i) = sum over column i of m of m(j, i) in.row(j): m x for a symmetric m, m^T x for
/// any m (column-major storage, so each output row is one gather, on any thread). Gather::add
/// adds the sum to out.row(i); Gather::residual writes b.row(i) minus it.
template <Gather mode = Gather::set>
void gather(const Matrix& m, const Block& in, Block& out, int threads, const Block* b = nullptr) {
  const int cols = static_cast<int>(m.cols());
  const int* outer = m.outerIndexPtr();
  const int* inner = m.innerIndexPtr();
  const double* value = m.valuePtr();
  const double* x = in.data();
  if (mode != Gather::add) out.resize(cols, 2);
  double* y = out.data();
  const double* rhs = mode == Gather::residual ? b->data() : nullptr;
  const int t = pass_threads(threads, cols);
#pragma omp parallel for num_threads(t) schedule(dynamic, 2048) if (t > 1)
  for (int i = 0; i < cols; ++i) {
    double s0 = 0.0, s1 = 0.0;
    for (int k = outer[i]; k < outer[i + 1]; ++k) {
      const double v = value[k];
      const int j = inner[k];
      s0 += v * x[2 * j];
      s1 += v * x[2 * j + 1];
    }
    if (mode == Gather::set) {
      y[2 * i] = s0;
      y[2 * i + 1] = s1;
    } else if (mode == Gather::add) {
      y[2 * i] += s0;
      y[2 * i + 1] += s1;
    } else {
      y[2 * i] = rhs[2 * i] - s0;
      y[2 * i + 1] = rhs[2 * i + 1] - s1;
    }
  }
}

/// Rows per block of the vector passes: their sums are summed per block, then the blocks in
/// order, so the bits do not depend on the threads.
constexpr Eigen::Index kVectorBlock = 4096;

/// body(begin, end) over [0, n) in blocks of kVectorBlock rows, the blocks on the threads.
template <class Body>
void for_rows(Eigen::Index n, int threads, const Body& body) {
  const Eigen::Index blocks = (n + kVectorBlock - 1) / kVectorBlock;
  const int t = pass_threads(threads, n);
#pragma omp parallel for num_threads(t) schedule(dynamic, 1) if (t > 1)
  for (Eigen::Index k = 0; k < blocks; ++k)
    body(k * kVectorBlock, std::min(n, (k + 1) * kVectorBlock));
}

/// Column-wise dot products of two blocks of rows (see kVectorBlock).
Eigen::RowVector2d dot(const Block& a, const Block& b, int threads, std::vector<double>& partial) {
  const Eigen::Index n = a.rows();
  const Eigen::Index blocks = (n + kVectorBlock - 1) / kVectorBlock;
  partial.resize(static_cast<std::size_t>(2 * blocks));
  const double *x = a.data(), *y = b.data();
  for_rows(n, threads, [&](Eigen::Index begin, Eigen::Index end) {
    double s0 = 0.0, s1 = 0.0;
    for (Eigen::Index i = begin; i < end; ++i) {
      s0 += x[2 * i] * y[2 * i];
      s1 += x[2 * i + 1] * y[2 * i + 1];
    }
    const std::size_t k = static_cast<std::size_t>(begin / kVectorBlock);
    partial[2 * k] = s0;
    partial[2 * k + 1] = s1;
  });
  Eigen::RowVector2d sum(0.0, 0.0);
  for (Eigen::Index k = 0; k < blocks; ++k) {
    sum[0] += partial[2 * k];
    sum[1] += partial[2 * k + 1];
  }
  return sum;
}

/// out = a + c * b per column, for the columns `on` (the others keep their values).
void add_scaled(const Block& a, const Eigen::RowVector2d& c, const Block& b, Block& out,
                const bool on[2], int threads) {
  const double *x = a.data(), *y = b.data();
  double* z = out.data();
  for_rows(a.rows(), threads, [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index i = begin; i < end; ++i)
      for (int k = 0; k < 2; ++k)
        if (on[k]) z[2 * i + k] = x[2 * i + k] + c[k] * y[2 * i + k];
  });
}

/// out = a, by blocks of rows on the threads.
void copy(const Block& a, Block& out, int threads) {
  out.resize(a.rows(), 2);
  const double* x = a.data();
  double* z = out.data();
  for_rows(a.rows(), threads, [&](Eigen::Index begin, Eigen::Index end) {
    std::copy(x + 2 * begin, x + 2 * end, z + 2 * begin);
  });
}

/// Gauss-Seidel sweep on a x = b, both columns (a full symmetric, so column i is row i), in the
/// residual form x_i += (b_i - (a x)_i) / a_ii: the row's sum includes the diagonal, so the loop
/// has no branch. Serial: a hybrid sweep (Gauss-Seidel in blocks on the threads, l1-Jacobi
/// between them; Baker, Falgout, Kolev and Yang 2011) was measured and not kept, its extra
/// iterations (the 1M torus: 93 -> 98) taking back what the threads gave.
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
/// same patterns): one dense accumulator column at a time (one accumulator per thread; each
/// column on any thread), cleared through c's own pattern, so nothing is allocated or sorted.
void multiply_into(const Matrix& a, const Matrix& b, Matrix& c,
                   std::vector<std::vector<double>>& accumulators, int threads) {
  const int t = pass_threads(threads, b.cols());
  if (accumulators.size() < static_cast<std::size_t>(t)) accumulators.resize(t);
  for (int k = 0; k < t; ++k) accumulators[k].assign(static_cast<std::size_t>(a.rows()), 0.0);
  const int *a_outer = a.outerIndexPtr(), *a_inner = a.innerIndexPtr();
  const int *b_outer = b.outerIndexPtr(), *b_inner = b.innerIndexPtr();
  const int *c_outer = c.outerIndexPtr(), *c_inner = c.innerIndexPtr();
  const double *a_value = a.valuePtr(), *b_value = b.valuePtr();
  double* c_value = c.valuePtr();
  const int cols = static_cast<int>(b.cols());
#pragma omp parallel num_threads(t) if (t > 1)
  {
    double* acc = accumulators[static_cast<std::size_t>(thread_index())].data();
#pragma omp for schedule(dynamic, 256)
    for (int j = 0; j < cols; ++j) {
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
}

/// c = a b: the pattern by one pass with a marker per row (each column's rows sorted), then the
/// values by multiply_into. Replaces Eigen's conservative product, which sorts through a
/// temporary and copies it into c.
void multiply(const Matrix& a, const Matrix& b, Matrix& c,
              std::vector<std::vector<double>>& accumulators, std::vector<int>& marker,
              std::vector<int>& rows, int threads) {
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
  multiply_into(a, b, c, accumulators, threads);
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
    multiply(fine.a, p0, fine.p, accumulators_, marker_, rows_, threads_);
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
    multiply(fine.a, fine.p, ap_.back(), accumulators_, marker_, rows_, threads_);
    multiply(fine.r, ap_.back(), coarse.a, accumulators_, marker_, rows_, threads_);
    levels_.push_back(std::move(coarse));
  }
  return finish_hierarchy();
}

bool AmgSolver::update(const Matrix& lower) {
  if (levels_.empty()) return setup(lower);
  copy_lower(lower);
  for (std::size_t l = 0; l + 1 < levels_.size(); ++l) {
    multiply_into(levels_[l].a, levels_[l].p, ap_[l], accumulators_, threads_);
    multiply_into(levels_[l].r, ap_[l], levels_[l + 1].a, accumulators_, threads_);
  }
  return finish_hierarchy();
}

bool AmgSolver::coarse_enough() const {
  return !levels_.empty() && levels_.back().a.rows() <= kCoarsestAccepted;
}

bool AmgSolver::finish_hierarchy() {
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    Level& lv = levels_[l];
    lv.inverse_diagonal = diagonal_of(lv.a).cwiseInverse();
    if (l > 0) {  // the finest level's b and x are the caller's
      lv.x.resize(lv.a.rows(), 2);
      lv.b.resize(lv.a.rows(), 2);
    }
    lv.residual.resize(lv.a.rows(), 2);
  }
  coarsest_.compute(levels_.back().a);
  return coarsest_.info() == Eigen::Success;
}

void AmgSolver::cycle(int l, const Block& b, Block& x) {
  Level& lv = levels_[l];
  if (l + 1 == static_cast<int>(levels_.size())) {
    x.resize(b.rows(), 2);
    for (int k = 0; k < 2; ++k) x.col(k) = coarsest_.solve(b.col(k));
    return;
  }
  x.resize(b.rows(), 2);
  for_rows(b.rows(), threads_, [&](Eigen::Index begin, Eigen::Index end) {
    std::fill(x.data() + 2 * begin, x.data() + 2 * end, 0.0);
  });
  gauss_seidel(lv.a, lv.inverse_diagonal, b, x, true);
  gather<Gather::residual>(lv.a, x, lv.residual, threads_, &b);
  Level& next = levels_[l + 1];
  gather(lv.p, lv.residual, next.b, threads_);  // P^T r
  cycle(l + 1, next.b, next.x);
  gather<Gather::add>(lv.r, next.x, x, threads_);  // + P x_coarse
  gauss_seidel(lv.a, lv.inverse_diagonal, b, x, false);
}

void AmgSolver::precondition(const Block& r, Block& z) {
  cycle(0, r, z);
}

int AmgSolver::solve_nonsymmetric(const Matrix& a_t, const Block& b, Block& x, double tolerance,
                                  int max_iterations) {
  const Eigen::Index n = a_t.rows();
  x.setZero(n, 2);
  const Eigen::RowVector2d b_norm = dot(b, b, threads_, partial_).cwiseSqrt();
  const Eigen::RowVector2d target = tolerance * b_norm;
  bool done[2] = {!(b_norm[0] > 0.0), !(b_norm[1] > 0.0)};
  if (done[0] && done[1]) return 0;
  copy(b, r_, threads_);
  copy(b, r0_, threads_);
  p_.setZero(n, 2);
  q_.setZero(n, 2);  // v
  double rho[2] = {1.0, 1.0}, alpha[2] = {1.0, 1.0}, omega[2] = {1.0, 1.0};
  for (int it = 1; it <= max_iterations; ++it) {
    const Eigen::RowVector2d rho_new = dot(r0_, r_, threads_, partial_);
    Eigen::RowVector2d beta(0.0, 0.0), minus_omega(0.0, 0.0);
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      if (!(rho_new[k] != 0.0) || !std::isfinite(rho_new[k])) return max_iterations + 1;
      beta[k] = (rho_new[k] / rho[k]) * (alpha[k] / omega[k]);
      minus_omega[k] = -omega[k];
      rho[k] = rho_new[k];
    }
    // p = r + beta (p - omega v); a finished column's p is zero.
    {
      const double *r = r_.data(), *v = q_.data();
      double* p = p_.data();
      for_rows(n, threads_, [&](Eigen::Index begin, Eigen::Index end) {
        for (Eigen::Index i = begin; i < end; ++i)
          for (int k = 0; k < 2; ++k)
            p[2 * i + k] =
                done[k] ? 0.0
                        : r[2 * i + k] + beta[k] * (p[2 * i + k] + minus_omega[k] * v[2 * i + k]);
      });
    }
    precondition(p_, z_);
    gather(a_t, z_, q_, threads_);
    const Eigen::RowVector2d den = dot(r0_, q_, threads_, partial_);
    const bool on[2] = {!done[0], !done[1]};
    Eigen::RowVector2d minus_alpha(0.0, 0.0);
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      if (!(den[k] != 0.0) || !std::isfinite(den[k])) return max_iterations + 1;
      alpha[k] = rho[k] / den[k];
      minus_alpha[k] = -alpha[k];
    }
    s_.resize(n, 2);
    add_scaled(r_, minus_alpha, q_, s_, on, threads_);
    for (int k = 0; k < 2; ++k)
      if (done[k]) s_.col(k) = r_.col(k);
    precondition(s_, zs_);
    gather(a_t, zs_, t_, threads_);
    const Eigen::RowVector2d tt = dot(t_, t_, threads_, partial_);
    const Eigen::RowVector2d ts = dot(t_, s_, threads_, partial_);
    Eigen::RowVector2d minus_omega_new(0.0, 0.0);
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      omega[k] = tt[k] > 0.0 ? ts[k] / tt[k] : 0.0;
      minus_omega_new[k] = -omega[k];
    }
    {  // x += alpha z + omega zs; r = s - omega t
      const double *z = z_.data(), *zs = zs_.data(), *sv = s_.data(), *tv = t_.data();
      double *xv = x.data(), *r = r_.data();
      for_rows(n, threads_, [&](Eigen::Index begin, Eigen::Index end) {
        for (Eigen::Index i = begin; i < end; ++i)
          for (int k = 0; k < 2; ++k) {
            if (!on[k]) continue;
            xv[2 * i + k] += alpha[k] * z[2 * i + k] + omega[k] * zs[2 * i + k];
            r[2 * i + k] = sv[2 * i + k] + minus_omega_new[k] * tv[2 * i + k];
          }
      });
    }
    const Eigen::RowVector2d rr = dot(r_, r_, threads_, partial_);
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      if (std::sqrt(rr[k]) <= target[k])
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
  const Eigen::RowVector2d b_norm = dot(b, b, threads_, partial_).cwiseSqrt();
  Eigen::RowVector2d target = tolerance * b_norm;
  bool done[2] = {!(b_norm[0] > 0.0), !(b_norm[1] > 0.0)};
  if (done[0] && done[1]) return 0;
  copy(b, r_, threads_);
  precondition(r_, z_);
  copy(z_, p_, threads_);
  Eigen::RowVector2d rz = dot(r_, z_, threads_, partial_);
  for (int it = 1; it <= max_iterations; ++it) {
    gather(a, p_, q_, threads_);
    const Eigen::RowVector2d pq = dot(p_, q_, threads_, partial_);
    const bool on[2] = {!done[0], !done[1]};
    Eigen::RowVector2d alpha(0.0, 0.0), minus_alpha(0.0, 0.0);
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      if (!(pq[k] > 0.0)) return max_iterations + 1;  // not SPD (or a breakdown)
      alpha[k] = rz[k] / pq[k];
      minus_alpha[k] = -alpha[k];
    }
    add_scaled(x, alpha, p_, x, on, threads_);
    add_scaled(r_, minus_alpha, q_, r_, on, threads_);
    const Eigen::RowVector2d rr = dot(r_, r_, threads_, partial_);
    for (int k = 0; k < 2; ++k)
      if (!done[k] && std::sqrt(rr[k]) <= target[k]) done[k] = true;
    if (done[0] && done[1]) return it;
    precondition(r_, z_);
    const Eigen::RowVector2d rz_new = dot(r_, z_, threads_, partial_);
    const bool active[2] = {!done[0], !done[1]};
    Eigen::RowVector2d beta(0.0, 0.0);
    for (int k = 0; k < 2; ++k)
      if (active[k]) {
        beta[k] = rz_new[k] / rz[k];
        rz[k] = rz_new[k];
      }
    add_scaled(z_, beta, p_, p_, active, threads_);
  }
  return max_iterations + 1;
}

}  // namespace diskify::param
