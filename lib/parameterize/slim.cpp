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
///
/// Guarded charts (options.slim_guard: every accepted step keeps the boundary simple) also
/// minimize Smith & Schaefer's boundary barrier (section 5 of the same paper; class Barrier), so
/// that boundary parts are pushed apart before the guard would have to stop them. A start whose
/// boundary points coincide (the two sides of a slit) is first moved a little apart.

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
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
/// ParameterizeOptions::slim_give_up: the largest ratio of two successive energy decreases the
/// extrapolation assumes (0.95: the remaining decrease is at most 19 times the last one).
constexpr double kGiveUpRatio = 0.95;
/// Conjugate-gradient iterations of one amg solve before the chart falls back to factoring.
constexpr int kSlimCgMaxIterations = 200;
/// After an amg solve of more iterations than this, the next proxy rebuilds the multigrid
/// hierarchy (aggregates and prolongators) instead of only its coarse matrices (8 made
/// turbineblade's optimization 15% slower, 16 and never were even there and on kitten level 1).
constexpr int kSlimAmgRebuild = 16;
/// A boundary vertex whose UV angles sum past 2 pi minus this folds the boundary.
constexpr double kFoldSlack = 1e-9;
/// The boundary barrier's reach, in mean boundary edges (3D): boundary parts closer than this
/// repel (one mean edge kept beetle's and fertility's wiggly boundaries apart: worse maps).
constexpr double kBarrierReach = 0.5;
/// Pairs closer than this many barrier reaches along the boundary are neighbours (they may be
/// as close in UV as in 3D) and do not repel, unless both are on the sides of a slit.
constexpr double kBarrierNeighbours = 4.0;
/// The two sides of a slit repel from this many barrier reaches.
constexpr double kBarrierSlitReach = 2.0;
/// The per-face passes of a chart unwrapped alone on several threads go by chunks of this many
/// triangles: each chunk's per-triangle values on the threads, then used in triangle order on
/// one, so every sum is the serial loop's, bit for bit.
constexpr std::size_t kFaceChunk = 32768;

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
    constexpr double inf = std::numeric_limits<double>::infinity();
    double e = 0.0;
    per_face(
        [&](std::size_t f, std::array<double, 4>& out) {
          if (!(doubled_uv_area(x, f) > 0.0)) {
            out[0] = inf;
            return;
          }
          out[0] = 0.0;
          if (s_.area[f] == 0.0) return;
          const Eigen::Matrix2d j = jacobian(x, f);
          const double det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
          if (!(det > 0.0)) {
            out[0] = inf;
            return;
          }
          const double frob = j.squaredNorm();
          out[0] = s_.area[f] * (frob + frob / (det * det));
        },
        [&](std::size_t, const std::array<double, 4>& v) {
          if (v[0] == inf) {
            e = inf;
            return false;
          }
          e += v[0];
          return true;
        });
    return e;
  }

  /// d/dJ (|J|^2 + |J|^2 / det^2) = 2 J (1 + det^-2) - 2 |J|^2 det^-3 cof(J), chained through
  /// the gradient operator.
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
    g.setZero(2 * n_);
    per_face(
        [&](std::size_t f, std::array<double, 4>& d) {
          const double af = s_.area[f];
          if (af == 0.0) return;
          const Eigen::Matrix2d j = jacobian(x, f);
          const double det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
          const double frob = j.squaredNorm(), inv2 = 1.0 / (det * det);
          Eigen::Matrix2d cof;
          cof << j(1, 1), -j(1, 0), -j(0, 1), j(0, 0);
          const Eigen::Matrix2d m = 2.0 * af * ((1.0 + inv2) * j - frob * inv2 / det * cof);
          d = {m(0, 0), m(0, 1), m(1, 0), m(1, 1)};
        },
        [&](std::size_t f, const std::array<double, 4>& d) {
          if (s_.area[f] == 0.0) return true;
          const auto& t = c_.triangles[f];
          const auto &gx = s_.gx[f], &gy = s_.gy[f];
          for (int k = 0; k < 3; ++k) {
            g[2 * t[k]] += d[0] * gx[k] + d[1] * gy[k];
            g[2 * t[k] + 1] += d[2] * gx[k] + d[3] * gy[k];
          }
          return true;
        });
  }

  /// The first step along d at which a triangle's UV area vanishes (+inf if none).
  double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& d) const {
    double t_max = std::numeric_limits<double>::infinity();
    per_face(
        [&](std::size_t f, std::array<double, 4>& out) {
          const auto& t = c_.triangles[f];
          const Vec2 p0(x[2 * t[0]], x[2 * t[0] + 1]);
          const Vec2 e1 = Vec2(x[2 * t[1]], x[2 * t[1] + 1]) - p0;
          const Vec2 e2 = Vec2(x[2 * t[2]], x[2 * t[2] + 1]) - p0;
          const Vec2 d0(d[2 * t[0]], d[2 * t[0] + 1]);
          const Vec2 f1 = Vec2(d[2 * t[1]], d[2 * t[1] + 1]) - d0;
          const Vec2 f2 = Vec2(d[2 * t[2]], d[2 * t[2] + 1]) - d0;
          out[0] = first_collapse(cross(f1, f2), cross(e1, f2) + cross(f1, e2), cross(e1, e2));
        },
        [&](std::size_t, const std::array<double, 4>& v) {
          t_max = std::min(t_max, v[0]);
          return true;
        });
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
    per_face(
        [&](std::size_t f, std::array<double, 4>& out) {
          const double af = s_.area[f];
          if (af == 0.0) return;
          double w1 = 0.0, w2 = 0.0;
          slim_weights(jacobian(x, f), w1, w2);
          out[0] = af * (w1 + w2);
        },
        [&](std::size_t f, const std::array<double, 4>& v) {
          if (s_.area[f] == 0.0) return true;
          const double m = v[0];
          const auto &gx = s_.gx[f], &gy = s_.gy[f];
          for (int k = 0; k < 3; ++k)
            for (int l = 0; l < 3; ++l) {
              const int pos = s_.isotropic_pos[f][3 * k + l];
              if (pos >= 0) value[pos] += m * (gx[k] * gx[l] + gy[k] * gy[l]);
            }
          return true;
        });
    add_proximal(s_.isotropic, s_.diagonal_pos);
  }

 private:
  /// consume(f, values) in triangle order over the values compute(f, values) gives (both on
  /// this thread, or compute by chunks on the workspace's threads); consume returning false
  /// stops the pass.
  template <class Compute, class Consume>
  void per_face(const Compute& compute, const Consume& consume) const {
    std::array<double, 4> one{};
    if (s_.threads <= 1 || nf_ < 2 * kFaceChunk) {
      for (std::size_t f = 0; f < nf_; ++f) {
        compute(f, one);
        if (!consume(f, one)) return;
      }
      return;
    }
    std::vector<std::array<double, 4>>& values = s_.face_values;
    values.resize(kFaceChunk);
    for (std::size_t begin = 0; begin < nf_; begin += kFaceChunk) {
      const std::ptrdiff_t size = static_cast<std::ptrdiff_t>(std::min(kFaceChunk, nf_ - begin));
#pragma omp parallel for num_threads(s_.threads) schedule(dynamic, 1024)
      for (std::ptrdiff_t i = 0; i < size; ++i)
        compute(begin + static_cast<std::size_t>(i), values[static_cast<std::size_t>(i)]);
      for (std::ptrdiff_t i = 0; i < size; ++i)
        if (!consume(begin + static_cast<std::size_t>(i), values[static_cast<std::size_t>(i)]))
          return;
    }
  }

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

/// Smith & Schaefer's boundary barrier (2015, section 5), for guarded charts: every boundary
/// vertex closer than eps to a boundary edge that is not its own or a neighbour's adds
/// w (eps / d - 1)^2, which grows without bound as the two meet. With it, the steps of a
/// guarded chart push boundary parts apart before they touch instead of being halved until they
/// stall (a slit's two sides, which start together). The guard still rejects any step that
/// would cross: the barrier only shapes the directions and the line search's energy.
class Barrier {
 public:
  /// Pairs closer than `reach` times eps along the boundary (its 3D length) are neighbours, which
  /// may come as close in UV as they are in 3D, and do not count, unless both are marked in
  /// `slit` (the two sides of a slit, which start together).
  Barrier(const Chart& c, double eps, double weight, double reach, std::vector<char> slit)
      : c_(c),
        eps_(eps),
        w_(weight),
        reach_(reach * eps),
        arc_(static_cast<std::size_t>(c.nb), 0.0),
        slit_(std::move(slit)) {
    slit_.resize(static_cast<std::size_t>(c.nb), 0);
    for (int i = 1; i < c.nb; ++i) arc_[i] = arc_[i - 1] + c.boundary_length[i - 1];
    loop_ = c.nb > 0 ? arc_[c.nb - 1] + c.boundary_length[c.nb - 1] : 0.0;
  }

  /// The barrier at x (+inf if a vertex lies on an edge); keeps the pairs for add_gradient.
  double energy(const Eigen::VectorXd& x) {
    find_pairs(x);
    double e = 0.0;
    for (const Pair& p : pairs_) {
      if (!(p.d > 0.0)) return std::numeric_limits<double>::infinity();
      const double f = p.eps / p.d - 1.0;
      e += w_ * f * f;
    }
    return e;
  }

  /// Adds the gradient of the barrier at x (the point of the last energy() call) to g.
  void add_gradient(Eigen::VectorXd& g) const {
    for (const Pair& p : pairs_) {
      const double f = p.eps / p.d - 1.0;
      const Vec2 dp = (2.0 * w_ * f * (-p.eps / (p.d * p.d))) * p.normal;  // dE / d(vertex)
      g[2 * p.v] += dp[0];
      g[2 * p.v + 1] += dp[1];
      const int a = p.seg, b = (p.seg + 1) % c_.nb;
      g[2 * a] -= (1.0 - p.s) * dp[0];
      g[2 * a + 1] -= (1.0 - p.s) * dp[1];
      g[2 * b] -= p.s * dp[0];
      g[2 * b + 1] -= p.s * dp[1];
    }
  }

  /// Adds the barrier's Gauss-Newton curvature 2 w (eps / d^2)^2, spread over the pair's
  /// vertices like its gradient, to the diagonal of the proxy (`per_vertex` entries per vertex:
  /// 1 for the isotropic proxy, 2 for the full one), at the point of the last energy() call.
  void add_to_diagonal(SparseMatrix& m, const std::vector<int>& diagonal_pos,
                       int per_vertex) const {
    double* value = m.valuePtr();
    auto add = [&](int v, double k) {
      for (int i = 0; i < per_vertex; ++i) value[diagonal_pos[per_vertex * v + i]] += k;
    };
    for (const Pair& p : pairs_) {
      const double slope = p.eps / (p.d * p.d), k = 2.0 * w_ * slope * slope;
      add(p.v, k);
      add(p.seg, k * (1.0 - p.s) * (1.0 - p.s));
      add((p.seg + 1) % c_.nb, k * p.s * p.s);
    }
  }

 private:
  struct Pair {
    int v, seg;   ///< boundary vertex, boundary edge seg -> seg + 1
    double s, d;  ///< closest point's parameter on the edge, and the distance
    double eps;   ///< the pair's reach
    Vec2 normal;  ///< unit vector from the closest point to the vertex
  };

  /// Every (vertex, edge) pair closer than eps, by a grid of cells at least eps wide over the
  /// boundary: each edge is listed in the cells its eps-grown bounding box meets.
  void find_pairs(const Eigen::VectorXd& x) {
    const int nb = c_.nb;
    pairs_.clear();
    if (nb < 5) return;  // every pair is a vertex's own edge or a neighbour's
    auto point = [&](int v) { return Vec2(x[2 * v], x[2 * v + 1]); };
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, length = 0.0, longest = 0.0;
    for (int i = 0; i < nb; ++i) {
      x0 = std::min(x0, x[2 * i]);
      y0 = std::min(y0, x[2 * i + 1]);
      const double edge = (point((i + 1) % nb) - point(i)).norm();
      length += edge;
      longest = std::max(longest, edge);
    }
    // Cells at least the largest pair distance wide, and wide enough that no edge spans more
    // than about 16 of them along an axis (a cell then lists a bounded number of edges).
    const double radius = kBarrierSlitReach * eps_;
    const double cell = std::max({radius, length / nb, longest / 16.0});
    auto index = [&](double v, double origin) {
      return static_cast<std::int64_t>(std::floor((v - origin) / cell)) + 1;
    };
    constexpr std::int64_t kRow = std::int64_t(1) << 31;
    cells_.clear();
    for (int j = 0; j < nb; ++j) {
      const Vec2 a = point(j), b = point((j + 1) % nb);
      const std::int64_t i0 = index(std::min(a[0], b[0]) - radius, x0);
      const std::int64_t i1 = index(std::max(a[0], b[0]) + radius, x0);
      const std::int64_t k0 = index(std::min(a[1], b[1]) - radius, y0);
      const std::int64_t k1 = index(std::max(a[1], b[1]) + radius, y0);
      for (std::int64_t i = i0; i <= i1; ++i)
        for (std::int64_t k = k0; k <= k1; ++k) cells_.emplace_back(i * kRow + k, j);
    }
    std::sort(cells_.begin(), cells_.end());
    for (int v = 0; v < nb; ++v) {
      const Vec2 p = point(v);
      const std::int64_t key = index(p[0], x0) * kRow + index(p[1], y0);
      auto it = std::lower_bound(cells_.begin(), cells_.end(), std::make_pair(key, -1));
      for (; it != cells_.end() && it->first == key; ++it) {
        const int j = it->second;
        const int gap = ((v - j) % nb + nb) % nb;  // v - j along the loop
        if (gap <= 2 || gap >= nb - 1) continue;   // j - 1 .. j + 2: its own or a neighbour's
        const Vec2 a = point(j), b = point((j + 1) % nb), e = b - a;
        const double len2 = e.sqrnorm();
        const double t = len2 > 0.0 ? std::clamp(((p - a) | e) / len2, 0.0, 1.0) : 0.0;
        const Vec2 q = a + t * e, r = p - q;
        const double d = r.norm();
        // The two sides of a slit repel from further, and even when close along the boundary;
        // other pairs close along it are neighbours, which do not count.
        const bool sides = slit_[v] && (slit_[j] || slit_[(j + 1) % nb]);
        const double eps = sides ? kBarrierSlitReach * eps_ : eps_;
        if (!(d < eps)) continue;
        const double arc = std::min(along(v, j), along(v, (j + 1) % nb));
        if (arc < reach_ && !sides) continue;
        pairs_.push_back({v, j, t, d, eps, d > 0.0 ? Vec2(r / d) : Vec2(0.0, 0.0)});
      }
    }
  }

  /// The shorter 3D boundary length between boundary vertices a and b.
  double along(int a, int b) const {
    const double d = std::abs(arc_[a] - arc_[b]);
    return std::min(d, loop_ - d);
  }

  const Chart& c_;
  double eps_, w_, reach_;
  std::vector<double> arc_;  ///< 3D boundary length from vertex 0 to each boundary vertex
  double loop_ = 0.0;        ///< the whole boundary's 3D length
  std::vector<char> slit_;   ///< per boundary vertex: on a slit's side
  std::vector<Pair> pairs_;
  std::vector<std::pair<std::int64_t, int>> cells_;  ///< (cell, edge), sorted
};

/// A start whose boundary points coincide (a warm start after a slit: its two sides start at
/// the same UVs) cannot be guarded. This moves each such point a little into its own
/// triangles (1% of its shortest edge, toward the mean of its neighbours, at most half way to
/// collapsing a triangle), so the two sides of the slit separate. False, with x unchanged, if
/// no point coincides or a triangle would not stay positive. `moves` marks the points moved.
bool separate_coincident_boundary(const Chart& c, Eigen::VectorXd& x, std::vector<char>& moves) {
  const int nb = c.nb;
  std::vector<std::pair<std::pair<double, double>, int>> at(static_cast<std::size_t>(nb));
  for (int i = 0; i < nb; ++i) at[i] = {{x[2 * i], x[2 * i + 1]}, i};
  std::sort(at.begin(), at.end());
  moves.assign(static_cast<std::size_t>(nb), 0);
  bool any = false;
  for (int i = 0; i + 1 < nb; ++i)
    if (at[i].first == at[i + 1].first) moves[at[i].second] = moves[at[i + 1].second] = any = true;
  if (!any) return false;
  auto point = [&](int v) { return Vec2(x[2 * v], x[2 * v + 1]); };
  std::vector<Vec2> toward(static_cast<std::size_t>(nb), Vec2(0, 0));
  std::vector<double> shortest(static_cast<std::size_t>(nb),
                               std::numeric_limits<double>::infinity());
  for (const auto& t : c.triangles)
    for (int k = 0; k < 3; ++k) {
      const int v = t[k];
      if (v >= nb || !moves[v]) continue;
      for (int other : {t[(k + 1) % 3], t[(k + 2) % 3]}) {
        const Vec2 e = point(other) - point(v);
        const double len = e.norm();
        if (len > 0.0) {
          toward[v] += e / len;
          shortest[v] = std::min(shortest[v], len);
        }
      }
    }
  // The largest fraction of each displacement before one of the point's triangles collapses
  // (its doubled area is linear in the point's motion).
  std::vector<Vec2> step(static_cast<std::size_t>(nb), Vec2(0, 0));
  for (int v = 0; v < nb; ++v)
    if (moves[v] && toward[v].norm() > 0.0 && std::isfinite(shortest[v]))
      step[v] = (0.01 * shortest[v] / toward[v].norm()) * toward[v];
  std::vector<double> fraction(static_cast<std::size_t>(nb), 1.0);
  for (const auto& t : c.triangles)
    for (int k = 0; k < 3; ++k) {
      const int v = t[k];
      if (v >= nb || !moves[v]) continue;
      const Vec2 a = point(t[(k + 1) % 3]) - point(v), b = point(t[(k + 2) % 3]) - point(v);
      const double area = cross(a, b), rate = cross(step[v], b) + cross(a, step[v]);
      if (rate > 0.0 && area > 0.0) fraction[v] = std::min(fraction[v], 0.5 * area / rate);
    }
  const Eigen::VectorXd before = x;
  for (int v = 0; v < nb; ++v)
    if (moves[v]) {
      x[2 * v] += fraction[v] * step[v][0];
      x[2 * v + 1] += fraction[v] * step[v][1];
    }
  for (const auto& t : c.triangles)  // neighbours that both moved: check the result
    if (!(cross(point(t[1]) - point(t[0]), point(t[2]) - point(t[0])) > 0.0)) {
      x = before;
      return false;
    }
  return true;
}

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
  // A start that already touches itself cannot be guarded; one whose boundary points coincide
  // (the sides of a slit) can once they are moved apart.
  bool can_guard = options.slim_guard && guard.ok(x);
  std::vector<char> slit;  // boundary points that started together with another
  if (options.slim_guard && !can_guard && separate_coincident_boundary(c, x, slit)) {
    e = problem.energy(x);
    can_guard = std::isfinite(e) && guard.ok(x);
    if (!std::isfinite(e)) return true;  // cannot happen: every triangle was checked positive
  }
  // Guarded charts also get the boundary barrier, reaching kBarrierReach mean boundary edges
  // (3D lengths: the map is scaled to the chart's area), weighted by the mean triangle's area.
  double mean_edge = 0.0;
  for (double l : c.boundary_length) mean_edge += l;
  mean_edge /= static_cast<double>(std::max<std::size_t>(1, c.boundary_length.size()));
  Barrier barrier(c, kBarrierReach * mean_edge,
                  total_area / static_cast<double>(c.triangles.size()), kBarrierNeighbours, slit);
  const bool barrier_on = can_guard && mean_edge > 0.0 && std::isfinite(mean_edge);
  // The energy minimized: the chart's, plus the barrier's when it is on (then its pairs are
  // those of the last point given here, which gradient() and the proxy use).
  auto total_energy = [&](const Eigen::VectorXd& y) {
    double v = problem.energy(y);
    if (barrier_on && std::isfinite(v)) v += barrier.energy(y);
    return v;
  };
  auto total_gradient = [&](const Eigen::VectorXd& y, Eigen::VectorXd& out) {
    problem.gradient(y, out);
    if (barrier_on) barrier.add_gradient(out);
  };
  if (barrier_on) {
    e = total_energy(x);
    if (!std::isfinite(e)) return true;  // a vertex on an edge: the guard would have failed
  }

  const int max_it = options.slim_iterations, refresh = options.slim_refresh,
            memory = options.slim_memory;
  const double tol = options.slim_tolerance;
  const bool give_up =
      std::isfinite(options.slim_give_up) && n >= options.slim_give_up_min_vertices;

  bool iso = options.slim_proxy == SlimProxy::isotropic;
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
  bool stopped_early = false;  // by the give-up rule
  auto minimize = [&](bool guarded) {
    total_gradient(x, g);         // the barrier's pairs are x's: e = total_energy(x) came last
    int stored = 0, newest = -1;  // ring buffer of (s, y) pairs
    double last_decrease = 0.0;
    for (int it = 0; it < max_it; ++it) {
      if (it % refresh == 0) {
        if (iso)
          problem.assemble_isotropic_proxy(x);
        else
          problem.assemble_proxy(x);
        if (barrier_on)
          barrier.add_to_diagonal(iso ? s.isotropic : s.system, s.diagonal_pos, iso ? 1 : 2);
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
        trial_energy = total_energy(trial);
        if (trial_energy <= e + kArmijo * step * slope && (!guarded || guard.ok(trial))) break;
        trial_energy = std::numeric_limits<double>::infinity();
      }
      stats.halvings += static_cast<std::size_t>(h);
      if (!(trial_energy < e)) break;  // no decrease along the direction: converged
      total_gradient(trial, g_new);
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
      // A chart that will be split anyway: its energy, extrapolated as a geometric series of
      // its decreases (ratio at most kGiveUpRatio), stays above the distortion given.
      const double decrease = previous - e;
      if (give_up && it >= 2 && last_decrease > 0.0) {
        const double r = std::clamp(decrease / last_decrease, 0.0, kGiveUpRatio);
        if ((e - decrease * r / (1.0 - r)) / total_area - 4.0 > options.slim_give_up) {
          ++stats.given_up;
          stopped_early = true;
          break;
        }
      }
      last_decrease = decrease;
    }
    return true;
  };
  if (!minimize(can_guard)) return false;
  // The isotropic proxy stalls on a squeezed map: its one weight per triangle cannot follow
  // Jacobians stretched thousands of times more one way than the other (cow: 543 iterations,
  // 214 halvings, charts still at 6e4). A chart that ends that far from isometric goes on with
  // SLIM's proxy, which weights each direction apart, if it is small enough to factor that.
  if (iso && !stopped_early && n < options.slim_amg_min_vertices &&
      e / total_area - 4.0 > options.slim_full_proxy_from) {
    iso = false;
    use_amg = false;  // amg solves the isotropic proxy only (SlimSolver::amg on a small chart)
    analyzed = false;
    problem.build_pattern();
    ++stats.full_proxy;
    if (!minimize(can_guard)) return false;
  }
  if (can_guard) ++stats.guarded;
  for (int i = 0; i < n; ++i) uv[i] = Vec2(x[2 * i], x[2 * i + 1]);
  stats.energy_end += barrier_on ? problem.energy(x) : e;
  return true;
}

}  // namespace diskify::param
