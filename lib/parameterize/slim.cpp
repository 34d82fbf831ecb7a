/// \file slim.cpp
/// Injective minimization of the symmetric Dirichlet energy with a free boundary: Scalable
/// Locally Injective Mappings (Rabinovich, Poranne, Panozzo, Sorkine-Hornung 2017), with the
/// flip-preventing line search of Smith & Schaefer 2015 ("Bijective parameterization with free
/// boundaries", section 4: the largest step before a triangle's signed area reaches zero).
///
/// Per triangle T with Jacobian J (UV over its isometric 3D frame), the energy is
/// A_T (|J|^2 + |J^-1|^2) = A_T (s1^2 + s2^2 + s1^-2 + s2^-2), at least 4 A_T, equal only for a
/// rotation, +inf for det J <= 0.
///
/// SLIM's proxy at x_k: with J = U diag(s1, s2) V^T, the closest rotation R_T = U V^T and the
/// weights W_T = U diag(w1, w2) U^T, w_i^2 = (dD/ds_i) / (2 (s_i - 1)) = (1 + s)(1 + s^2) / s^3
/// for D = s^2 + s^-2 (no singularity at s = 1, where w^2 = 4), the quadratic
/// sum_T A_T |W_T (J_T(x) - R_T)|^2 has the energy's gradient at x_k, so its minimizer x* gives
/// the direction d = x* - x_k = -K^-1 grad E(x_k), K its (2n x 2n, SPD) Hessian. K's pattern is
/// the chart's vertex adjacency with 2x2 blocks: pattern and fill-reducing ordering are computed
/// once per chart (analyzePattern), only the values are factored again.
///
/// The default proxy (SlimProxy::isotropic) replaces each W_T^2 by the mean of its eigenvalues
/// times the identity: K becomes blockdiag(L, L) with L = sum_T A_T (w1 + w2) grad^T grad, a
/// reweighted cotangent-like Laplacian, the same for u and v. It is still SPD, and the gradient
/// is still the true energy's, so d is a descent direction and the line search below keeps all
/// its guarantees; only the step's quality changes. One n x n factorization serves both
/// coordinates: about 8x fewer operations than the 2n x 2n one (fill is 4x, flops 8x). Measured
/// over the shared meshes at the same iteration cap and tolerance, both pipelines end with lower
/// mean area and angle discrepancy in a fraction of the time (BENCHMARKS.md "The isotropic
/// proxy").
///
/// Large charts (ParameterizeOptions::slim_amg_min_vertices, SlimSolver) solve the isotropic
/// proxy by conjugate gradients preconditioned with algebraic multigrid instead (amg.hpp): the
/// factorization's cost grows like n^1.5, an iteration of multigrid-preconditioned CG like n, and
/// a handful of them reach slim_cg_tolerance whatever the size. An inexact direction changes
/// nothing in the line search's guarantees.
///
/// The factorization is the cost of an iteration. So the proxy is refactored only every
/// `slim_refresh` iterations; in between, the directions come from L-BFGS (Nocedal 1980) with the
/// last factored proxy as its initial inverse Hessian, which corrects the stale proxy with the
/// gradients seen since. With refresh 1 and no memory this is exactly SLIM.
///
/// Line search on the true energy along d, from min(1, 0.9 t_max), t_max the first step at which
/// a triangle's UV area vanishes (a quadratic in t per triangle), halving until the Armijo
/// condition holds. Every accepted point has every triangle positive: no flip, ever.
/// Stops after options.slim_iterations iterations or when an iteration lowers the energy by less
/// than options.slim_tolerance of it.

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "detail/segments.hpp"
#include "methods.hpp"
#include "sparse_position.hpp"

namespace diskify::param {
namespace {

/// Triangles whose doubled 3D area is below this fraction of their longest edge squared carry
/// no energy (their Jacobian is not defined); they still must keep a positive UV area.
constexpr double kSlimDegenerate = 1e-10;
/// The line search starts at this fraction of the first step that collapses a triangle.
constexpr double kSlimStepFraction = 0.9;
/// Halvings of the step before the iteration gives up (the energy no longer decreases).
constexpr int kSlimMaxHalvings = 30;
/// Proximal weight, relative to the mean diagonal entry of the proxy system: fixes the free
/// translation (the proxy's null space) without changing the direction measurably.
constexpr double kSlimProximal = 1e-8;
/// Armijo constant of the line search.
constexpr double kArmijo = 1e-4;
/// Conjugate-gradient iterations of one amg solve before the chart falls back to factoring.
constexpr int kSlimCgMaxIterations = 200;
/// After an amg solve of more iterations than this, the next proxy rebuilds the multigrid
/// hierarchy (aggregates and prolongators) instead of only its coarse matrices (8 made
/// turbineblade's optimization 15% slower, 16 and never were even there and on kitten level 1).
constexpr int kSlimAmgRebuild = 16;
/// A boundary vertex whose UV angles sum past 2 pi minus this folds the boundary.
constexpr double kFoldSlack = 1e-9;

double cross(const Vec2& a, const Vec2& b) {
  return a[0] * b[1] - a[1] * b[0];
}

/// The smallest t > 0 with a t^2 + b t + c = 0 for c > 0 (the doubled area of a positive
/// triangle moving linearly), or +inf if the area stays positive for every t > 0.
double first_collapse(double a, double b, double c) {
  const double inf = std::numeric_limits<double>::infinity();
  const double scale = std::abs(a) + std::abs(b) + std::abs(c);
  if (std::abs(a) <= 1e-14 * scale) return b < 0.0 ? -c / b : inf;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return inf;  // then a > 0: the area has no root
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double t = inf;
  for (double root : {q / a, q != 0.0 ? c / q : inf})
    if (root > 0.0 && root < t) t = root;
  return t;
}

/// SLIM's weights w_i^2 = (1 + s_i)(1 + s_i^2) / s_i^3 of J's singular values s1 >= s2 > 0.
void slim_weights(const Eigen::Matrix2d& j, double& w1, double& w2) {
  const Eigen::Matrix2d jjt = j * j.transpose();
  const double det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
  const double mean = 0.5 * (jjt(0, 0) + jjt(1, 1));
  const double radius = std::hypot(0.5 * (jjt(0, 0) - jjt(1, 1)), jjt(0, 1));
  const double s1 = std::sqrt(mean + radius), s2 = det / s1;
  w1 = (1.0 + s1) * (1.0 + s1 * s1) / (s1 * s1 * s1);
  w2 = (1.0 + s2) * (1.0 + s2 * s2) / (s2 * s2 * s2);
}

/// The value position of every diagonal entry of m.
void diagonal_positions(const SparseMatrix& m, std::vector<int>& pos) {
  pos.resize(static_cast<std::size_t>(m.rows()));
  for (int i = 0; i < static_cast<int>(m.rows()); ++i) pos[i] = value_position(m, i, i);
}

/// The proximal term: kSlimProximal times the mean diagonal entry, added to every diagonal entry.
void add_proximal(SparseMatrix& m, const std::vector<int>& diagonal_pos) {
  double* value = m.valuePtr();
  double trace = 0.0;
  for (int pos : diagonal_pos) trace += value[pos];
  const double mu = kSlimProximal * trace / static_cast<double>(diagonal_pos.size());
  for (int pos : diagonal_pos) value[pos] += mu;
}

/// The energy, its gradient and SLIM's proxy on one chart. Points and gradients are 2n-vectors
/// (u_i, v_i interleaved), the layout of the proxy's unknowns.
class Problem {
 public:
  Problem(const Chart& c, SlimWorkspace& s) : c_(c), s_(s), n_(c.n()), nf_(c.triangles.size()) {
    // Per triangle: 3D area and the gradient operator of its isometric frame,
    // grad u = (gx . u, gy . u) over the corner values.
    s.area.resize(nf_);
    s.gx.resize(nf_);
    s.gy.resize(nf_);
    for (std::size_t f = 0; f < nf_; ++f) {
      const auto& t = c.triangles[f];
      std::array<Vec2, 3> x;
      double area2 = 0.0, longest = 0.0;
      isometric_frame(c.points[t[0]], c.points[t[1]], c.points[t[2]], x, area2, longest);
      const double l1 = x[1][0], a = x[2][0], b = x[2][1];
      if (!(area2 > kSlimDegenerate * longest) || !(l1 > 0.0) || !std::isfinite(area2)) {
        s.area[f] = 0.0;
        s.gx[f] = {0.0, 0.0, 0.0};
        s.gy[f] = {0.0, 0.0, 0.0};
        continue;
      }
      s.area[f] = 0.5 * area2;
      area_ += s.area[f];
      s.gx[f] = {-1.0 / l1, 1.0 / l1, 0.0};
      s.gy[f] = {(a / l1 - 1.0) / b, -a / (l1 * b), 1.0 / b};
    }
  }

  double area() const { return area_; }
  int n() const { return n_; }

  Eigen::Matrix2d jacobian(const Eigen::VectorXd& x, std::size_t f) const {
    const auto& t = c_.triangles[f];
    const auto &gx = s_.gx[f], &gy = s_.gy[f];
    Eigen::Matrix2d j;
    const double u0 = x[2 * t[0]], u1 = x[2 * t[1]], u2 = x[2 * t[2]];
    const double v0 = x[2 * t[0] + 1], v1 = x[2 * t[1] + 1], v2 = x[2 * t[2] + 1];
    j(0, 0) = gx[0] * u0 + gx[1] * u1 + gx[2] * u2;
    j(0, 1) = gy[0] * u0 + gy[1] * u1 + gy[2] * u2;
    j(1, 0) = gx[0] * v0 + gx[1] * v1 + gx[2] * v2;
    j(1, 1) = gy[0] * v0 + gy[1] * v1 + gy[2] * v2;
    return j;
  }

  /// +inf if a triangle is not positive (energy-free triangles included).
  double energy(const Eigen::VectorXd& x) const {
    double e = 0.0;
    for (std::size_t f = 0; f < nf_; ++f) {
      if (!(doubled_uv_area(x, f) > 0.0)) return std::numeric_limits<double>::infinity();
      if (s_.area[f] == 0.0) continue;
      const Eigen::Matrix2d j = jacobian(x, f);
      const double det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
      if (!(det > 0.0)) return std::numeric_limits<double>::infinity();
      const double frob = j.squaredNorm();
      e += s_.area[f] * (frob + frob / (det * det));
    }
    return e;
  }

  /// d/dJ (|J|^2 + |J|^2 / det^2) = 2 J (1 + det^-2) - 2 |J|^2 det^-3 cof(J), chained through
  /// the gradient operator.
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
    g.setZero(2 * n_);
    for (std::size_t f = 0; f < nf_; ++f) {
      const double af = s_.area[f];
      if (af == 0.0) continue;
      const auto& t = c_.triangles[f];
      const Eigen::Matrix2d j = jacobian(x, f);
      const double det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
      const double frob = j.squaredNorm(), inv2 = 1.0 / (det * det);
      Eigen::Matrix2d cof;
      cof << j(1, 1), -j(1, 0), -j(0, 1), j(0, 0);
      const Eigen::Matrix2d d = 2.0 * af * ((1.0 + inv2) * j - frob * inv2 / det * cof);
      const auto &gx = s_.gx[f], &gy = s_.gy[f];
      for (int k = 0; k < 3; ++k) {
        g[2 * t[k]] += d(0, 0) * gx[k] + d(0, 1) * gy[k];
        g[2 * t[k] + 1] += d(1, 0) * gx[k] + d(1, 1) * gy[k];
      }
    }
  }

  /// The first step along d at which a triangle's UV area vanishes (+inf if none).
  double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& d) const {
    double t_max = std::numeric_limits<double>::infinity();
    for (const auto& t : c_.triangles) {
      const Vec2 p0(x[2 * t[0]], x[2 * t[0] + 1]);
      const Vec2 e1 = Vec2(x[2 * t[1]], x[2 * t[1] + 1]) - p0;
      const Vec2 e2 = Vec2(x[2 * t[2]], x[2 * t[2] + 1]) - p0;
      const Vec2 d0(d[2 * t[0]], d[2 * t[0] + 1]);
      const Vec2 f1 = Vec2(d[2 * t[1]], d[2 * t[1] + 1]) - d0;
      const Vec2 f2 = Vec2(d[2 * t[2]], d[2 * t[2] + 1]) - d0;
      t_max = std::min(t_max,
                       first_collapse(cross(f1, f2), cross(e1, f2) + cross(f1, e2), cross(e1, e2)));
    }
    return t_max;
  }

  /// Builds the proxy's pattern (lower triangle) once: a 2x2 block per pair of vertices p >= q
  /// that share a triangle (the diagonal block stores 3 of its 4 entries), from zero-valued
  /// triplets; for each triangle's corner pairs, the value positions of its block's entries in
  /// columns 2q and 2q + 1.
  void build_pattern() {
    s_.pattern.clear();
    for (const auto& t : c_.triangles)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          const int p = t[k], q = t[l];
          if (p < q) continue;
          s_.pattern.emplace_back(2 * p, 2 * q, 0.0);
          s_.pattern.emplace_back(2 * p + 1, 2 * q, 0.0);
          s_.pattern.emplace_back(2 * p + 1, 2 * q + 1, 0.0);
          if (p != q) s_.pattern.emplace_back(2 * p, 2 * q + 1, 0.0);
        }
    s_.system.resize(2 * n_, 2 * n_);
    s_.system.setFromTriplets(s_.pattern.begin(), s_.pattern.end());
    s_.system.makeCompressed();
    auto position = [&](int row, int col) { return value_position(s_.system, row, col); };
    s_.tri_pos.resize(nf_);
    for (std::size_t f = 0; f < nf_; ++f) {
      const auto& t = c_.triangles[f];
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          const int p = t[k], q = t[l];
          if (p < q) continue;
          s_.tri_pos[f][2 * (3 * k + l)] = position(2 * p, 2 * q);
          s_.tri_pos[f][2 * (3 * k + l) + 1] = position(p == q ? 2 * p + 1 : 2 * p, 2 * q + 1);
        }
    }
    diagonal_positions(s_.system, s_.diagonal_pos);
  }

  /// Fills the proxy's values at x: 2 sum_T A_T W_T^2 (x) grad^T grad, plus the proximal term.
  void assemble_proxy(const Eigen::VectorXd& x) {
    double* value = s_.system.valuePtr();
    std::fill(value, value + s_.system.nonZeros(), 0.0);
    for (std::size_t f = 0; f < nf_; ++f) {
      const double af = s_.area[f];
      if (af == 0.0) continue;
      const auto& t = c_.triangles[f];
      const Eigen::Matrix2d j = jacobian(x, f);
      const Eigen::Matrix2d jjt = j * j.transpose();
      const double phi = 0.5 * std::atan2(2.0 * jjt(0, 1), jjt(0, 0) - jjt(1, 1));
      double w1 = 0.0, w2 = 0.0;
      slim_weights(j, w1, w2);
      const double cp = std::cos(phi), sp = std::sin(phi);
      const double m00 = 2.0 * af * (cp * cp * w1 + sp * sp * w2);  // 2 A W^2
      const double m11 = 2.0 * af * (sp * sp * w1 + cp * cp * w2);
      const double m01 = 2.0 * af * cp * sp * (w1 - w2);
      const auto &gx = s_.gx[f], &gy = s_.gy[f];
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          const int p = t[k], q = t[l];
          if (p < q) continue;
          const double g = gx[k] * gx[l] + gy[k] * gy[l];
          const int pos0 = s_.tri_pos[f][2 * (3 * k + l)];
          const int pos1 = s_.tri_pos[f][2 * (3 * k + l) + 1];
          value[pos0] += m00 * g;      // (2p, 2q)
          value[pos0 + 1] += m01 * g;  // (2p + 1, 2q)
          if (p == q) {
            value[pos1] += m11 * g;  // (2p + 1, 2p + 1)
          } else {
            value[pos1] += m01 * g;      // (2p, 2q + 1)
            value[pos1 + 1] += m11 * g;  // (2p + 1, 2q + 1)
          }
        }
    }
    add_proximal(s_.system, s_.diagonal_pos);
  }

  /// The isotropic proxy's pattern (n x n, lower triangle): the chart's vertex adjacency, and
  /// per triangle the value position of each corner pair p >= q (-1 for p < q).
  void build_isotropic_pattern() {
    s_.pattern.clear();
    for (const auto& t : c_.triangles)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l)
          if (t[k] >= t[l]) s_.pattern.emplace_back(t[k], t[l], 0.0);
    s_.isotropic.resize(n_, n_);
    s_.isotropic.setFromTriplets(s_.pattern.begin(), s_.pattern.end());
    s_.isotropic.makeCompressed();
    s_.isotropic_pos.resize(nf_);
    for (std::size_t f = 0; f < nf_; ++f) {
      const auto& t = c_.triangles[f];
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l)
          s_.isotropic_pos[f][3 * k + l] =
              t[k] >= t[l] ? value_position(s_.isotropic, t[k], t[l]) : -1;
    }
    diagonal_positions(s_.isotropic, s_.diagonal_pos);
  }

  /// The isotropic proxy's values at x: the weighted Laplacian sum_T A_T (w1 + w2) grad^T grad,
  /// SLIM's weight matrix W_T^2 replaced by the mean of its eigenvalues times the identity, plus
  /// the proximal term. It is SPD like SLIM's, so its direction is a descent direction of the
  /// same energy; it is the same matrix for u and v, so a factorization is n x n instead of
  /// 2n x 2n (about 8x fewer operations) and the two coordinates share it.
  void assemble_isotropic_proxy(const Eigen::VectorXd& x) {
    double* value = s_.isotropic.valuePtr();
    std::fill(value, value + s_.isotropic.nonZeros(), 0.0);
    for (std::size_t f = 0; f < nf_; ++f) {
      const double af = s_.area[f];
      if (af == 0.0) continue;
      double w1 = 0.0, w2 = 0.0;
      slim_weights(jacobian(x, f), w1, w2);
      const double m = af * (w1 + w2);
      const auto &gx = s_.gx[f], &gy = s_.gy[f];
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          const int pos = s_.isotropic_pos[f][3 * k + l];
          if (pos >= 0) value[pos] += m * (gx[k] * gx[l] + gy[k] * gy[l]);
        }
    }
    add_proximal(s_.isotropic, s_.diagonal_pos);
  }

 private:
  double doubled_uv_area(const Eigen::VectorXd& x, std::size_t f) const {
    const auto& t = c_.triangles[f];
    const double ax = x[2 * t[0]], ay = x[2 * t[0] + 1];
    return (x[2 * t[1]] - ax) * (x[2 * t[2] + 1] - ay) -
           (x[2 * t[1] + 1] - ay) * (x[2 * t[2]] - ax);
  }

  const Chart& c_;
  SlimWorkspace& s_;
  int n_;
  std::size_t nf_;
  double area_ = 0.0;
};

/// Whether a point keeps the chart's boundary simple: the UV angles at each boundary vertex sum
/// to less than 2 pi (no local fold) and no two boundary edges touch (overlap.hpp's test on the
/// boundary loop 0..nb-1). With every triangle positive, that makes the map a bijection; the
/// angle sums of interior vertices cannot change from 2 pi while triangles stay positive.
class OverlapGuard {
 public:
  explicit OverlapGuard(const Chart& c) : c_(c), sum_(static_cast<std::size_t>(c.nb)) {
    for (std::size_t f = 0; f < c.triangles.size(); ++f)
      for (int k = 0; k < 3; ++k)
        if (c.triangles[f][k] < c.nb) corners_.emplace_back(static_cast<int>(f), k);
  }
  bool ok(const Eigen::VectorXd& x) {
    const int nb = c_.nb;
    std::fill(sum_.begin(), sum_.end(), 0.0);
    for (const auto& [f, k] : corners_) {
      const auto& t = c_.triangles[f];
      const int v = t[k], a = t[(k + 1) % 3], b = t[(k + 2) % 3];
      const double ax = x[2 * a] - x[2 * v], ay = x[2 * a + 1] - x[2 * v + 1];
      const double bx = x[2 * b] - x[2 * v], by = x[2 * b + 1] - x[2 * v + 1];
      sum_[v] += std::atan2(std::abs(ax * by - ay * bx), ax * bx + ay * by);
    }
    for (int v = 0; v < nb; ++v)
      if (sum_[v] > kTwoPi - kFoldSlack) return false;
    segs_.resize(static_cast<std::size_t>(nb));
    for (int i = 0; i < nb; ++i) {
      const int j = (i + 1) % nb;
      segs_[i] = {Vec2(x[2 * i], x[2 * i + 1]), Vec2(x[2 * j], x[2 * j + 1]), i, j, i};
    }
    return detail::first_touching_segment(segs_, cell_start_, cell_items_) < 0;
  }

 private:
  const Chart& c_;
  std::vector<std::pair<int, int>> corners_;  ///< (triangle, corner) at a boundary vertex
  std::vector<double> sum_;
  std::vector<detail::Segment> segs_;
  std::vector<int> cell_start_, cell_items_;
};

}  // namespace

bool run_slim(const Chart& c, const ParameterizeOptions& options, Workspace& ws,
              std::vector<Vec2>& uv, SlimStats& stats) {
  SlimWorkspace& s = ws.slim;
  const int n = c.n();
  if (n < 3 || c.triangles.empty()) return true;
  Problem problem(c, s);
  const double total_area = problem.area();
  if (!(total_area > 0.0)) return true;  // nothing to optimize

  // The start, scaled to the chart's 3D area (the energy is not scale invariant).
  double area_uv = 0.0;
  for (const auto& t : c.triangles) area_uv += signed_area(uv[t[0]], uv[t[1]], uv[t[2]]);
  const double scale = std::sqrt(total_area / area_uv);
  if (area_uv > 0.0 && std::isfinite(scale))
    for (Vec2& q : uv) q *= scale;
  Eigen::VectorXd& x = s.x;
  x.resize(2 * n);
  for (int i = 0; i < n; ++i) {
    x[2 * i] = uv[i][0];
    x[2 * i + 1] = uv[i][1];
  }
  double e = problem.energy(x);
  if (!std::isfinite(e)) {  // a start with a non-positive triangle: keep it
    ++stats.skipped;
    return true;
  }
  stats.energy_start += e;
  stats.area += total_area;
  OverlapGuard guard(c);
  // A start that already touches itself (coincident boundary points) cannot be guarded.
  const bool can_guard = options.slim_guard && guard.ok(x);

  const int max_it = options.slim_iterations, refresh = options.slim_refresh,
            memory = options.slim_memory;
  const double tol = options.slim_tolerance;

  const bool iso = options.slim_proxy == SlimProxy::isotropic;
  if (iso)
    problem.build_isotropic_pattern();
  else
    problem.build_pattern();
  // Large charts solve the isotropic proxy by multigrid-preconditioned CG (amg.hpp): a
  // factorization's cost grows like n^1.5, a multigrid solve's like n. A solve that does not
  // converge hands the chart to the factorization for good.
  bool use_amg =
      iso && (options.slim_solver == SlimSolver::amg ||
              (options.slim_solver == SlimSolver::automatic && n >= options.slim_amg_min_vertices));
  if (use_amg) ++stats.amg_charts;
  bool amg_ready = false;
  int last_cg = 0;  // iterations of the last amg solve
  bool analyzed = false;
  // Factors (or, with amg, sets up) the proxy assembled at the current point. False on failure.
  auto prepare = [&]() {
    const SparseMatrix& sys = iso ? s.isotropic : s.system;
    if (use_amg) {
      // The aggregates are kept while they serve: a solve that needed many iterations means
      // the weights have moved too far from the ones they were built for.
      const bool rebuild = !amg_ready || last_cg > kSlimAmgRebuild;
      if ((rebuild ? ws.amg.setup(sys) : ws.amg.update(sys)) && ws.amg.coarse_enough()) {
        amg_ready = true;
        return true;
      }
      // The coarsest level did not factor (the whole system will say why) or stayed large.
      use_amg = false;
      ++stats.amg_fallbacks;
    }
    if (!analyzed) {
      s.ldlt.analyzePattern(sys);
      analyzed = true;
    }
    s.ldlt.factorize(sys);
    ++stats.factorizations;
    return s.ldlt.info() == Eigen::Success;
  };
  // K^-1 v: the isotropic proxy is blockdiag(L, L) in (u, v) order, so u and v are solved apart.
  // False if the factorization that replaces a failed amg solve fails.
  auto apply_inverse = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) {
    if (!iso) {
      out = s.ldlt.solve(in);
      return true;
    }
    out.resize(2 * n);
    if (use_amg) {
      s.block_out.resize(n, 2);
      const int it = ws.amg.solve(Eigen::Map<const AmgSolver::Block>(in.data(), n, 2), s.block_out,
                                  options.slim_cg_tolerance, kSlimCgMaxIterations);
      stats.cg_iterations += static_cast<std::size_t>(std::min(it, kSlimCgMaxIterations));
      last_cg = it;
      if (it <= kSlimCgMaxIterations) {
        Eigen::Map<AmgSolver::Block>(out.data(), n, 2) = s.block_out;
        return true;
      }
      use_amg = false;
      ++stats.amg_fallbacks;
      if (!prepare()) return false;
    }
    s.half_in.resize(n);
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < n; ++i) s.half_in[i] = in[2 * i + k];
      s.half_out = s.ldlt.solve(s.half_in);
      for (int i = 0; i < n; ++i) out[2 * i + k] = s.half_out[i];
    }
    return true;
  };
  Eigen::VectorXd& g = s.g;
  Eigen::VectorXd& trial = s.trial;
  Eigen::VectorXd& d = s.d;
  Eigen::VectorXd g_new(2 * n);
  s.history_s.resize(static_cast<std::size_t>(std::max(memory, 0)));
  s.history_y.resize(s.history_s.size());
  s.history_rho.assign(s.history_s.size(), 0.0);
  std::vector<double> alpha(s.history_s.size());
  // Minimizes from x (energy e); with `guarded`, every accepted point keeps the boundary simple.
  // Returns false if a factorization fails.
  auto minimize = [&](bool guarded) {
    problem.gradient(x, g);
    int stored = 0, newest = -1;  // ring buffer of (s, y) pairs
    for (int it = 0; it < max_it; ++it) {
      if (it % refresh == 0) {
        if (iso)
          problem.assemble_isotropic_proxy(x);
        else
          problem.assemble_proxy(x);
        if (!prepare()) return false;
      }
      // L-BFGS two-loop recursion with the factored proxy as the initial inverse Hessian.
      d = g;
      const int m = static_cast<int>(s.history_s.size());
      for (int i = 0; i < stored; ++i) {
        const int slot = (newest - i + m) % m;
        alpha[slot] = s.history_rho[slot] * s.history_s[slot].dot(d);
        d -= alpha[slot] * s.history_y[slot];
      }
      if (!apply_inverse(d, s.solved)) return false;
      d.swap(s.solved);
      for (int i = stored - 1; i >= 0; --i) {
        const int slot = (newest - i + m) % m;
        const double beta = s.history_rho[slot] * s.history_y[slot].dot(d);
        d += (alpha[slot] - beta) * s.history_s[slot];
      }
      d = -d;
      double slope = d.dot(g);
      if (!(slope < 0.0) || !d.allFinite()) {  // not a descent direction: drop the history
        stored = 0;
        if (!apply_inverse(g, d)) return false;
        d = -d;
        slope = d.dot(g);
        if (!(slope < 0.0) || !d.allFinite()) break;
      }
      double step = std::min(1.0, kSlimStepFraction * problem.max_step(x, d));
      double trial_energy = std::numeric_limits<double>::infinity();
      int h = 0;
      for (; h <= kSlimMaxHalvings; ++h, step *= 0.5) {
        trial = x + step * d;
        trial_energy = problem.energy(trial);
        if (trial_energy <= e + kArmijo * step * slope && (!guarded || guard.ok(trial))) break;
        trial_energy = std::numeric_limits<double>::infinity();
      }
      stats.halvings += static_cast<std::size_t>(h);
      if (!(trial_energy < e)) break;  // no decrease along the direction: converged
      problem.gradient(trial, g_new);
      if (m > 0) {
        const int slot = (newest + 1) % m;
        s.history_s[slot] = trial - x;
        s.history_y[slot] = g_new - g;
        const double sy = s.history_s[slot].dot(s.history_y[slot]);
        if (sy > 1e-12 * s.history_s[slot].norm() * s.history_y[slot].norm()) {
          s.history_rho[slot] = 1.0 / sy;
          newest = slot;
          stored = std::min(stored + 1, m);
        }
      }
      x.swap(trial);
      g.swap(g_new);
      ++stats.iterations;
      const double previous = e;
      e = trial_energy;
      if (previous - e < tol * previous) break;
    }
    return true;
  };
  if (!minimize(can_guard)) return false;
  if (can_guard) ++stats.guarded;
  for (int i = 0; i < n; ++i) uv[i] = Vec2(x[2 * i], x[2 * i + 1]);
  stats.energy_end += e;
  return true;
}

}  // namespace diskify::param
