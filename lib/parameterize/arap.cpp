/// \file arap.cpp
/// As-rigid-as-possible local/global refinement (Liu et al. 2008) that never adds a flip.

#include "methods.hpp"

#include <cmath>

namespace diskify::param {

/// As-rigid-as-possible refinement (Liu et al. 2008) of the bijective start in uv. Energy
/// E = sum_T sum_{edges ij of T} w_ij |(u_j - u_i) - R_T (x_j - x_i)|^2, w_ij = cot / 2 of the
/// opposite angle, x in T's isometric frame. Local step: R_T = the rotation closest to
/// S_T = sum w_ij (u_j - u_i)(x_j - x_i)^T, in 2D angle = atan2(S10 - S01, S00 + S11). Global
/// step: the cotangent Laplacian L u = b(R), vertex 0 pinned, factored once. A global step that
/// makes a positive triangle non-positive is halved toward the previous UVs (the energy of any
/// point between them is not above the previous one's); after kArapMaxHalvings failures the chart
/// keeps its previous UVs and stops. Returns false if the factorization fails or a step is
/// non-finite.
bool run_arap(const Chart& c, const ParameterizeOptions& options, Workspace& ws,
              std::vector<Vec2>& uv, ArapStats& stats) {
  const int n = c.n();
  const std::size_t nf = c.triangles.size();
  ws.frames.resize(nf);
  ws.half_cot.resize(nf);
  ws.rotation.resize(nf);
  ws.positive.resize(nf);
  ws.triplets.clear();
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& t = c.triangles[f];
    std::array<Vec2, 3>& x = ws.frames[f];
    double area2 = 0.0, longest = 0.0;
    isometric_frame(c.points[t[0]], c.points[t[1]], c.points[t[2]], x, area2, longest);
    const double area = floored_doubled_area(area2, longest);
    for (int k = 0; k < 3; ++k) {
      const double w =
          0.5 * ((x[(k + 1) % 3] - x[k]) | (x[(k + 2) % 3] - x[k])) / area;  // cot(corner k) / 2
      ws.half_cot[f][k] = w;
      const int i = t[(k + 1) % 3], j = t[(k + 2) % 3];
      if (i > 0) ws.triplets.emplace_back(i - 1, i - 1, w);
      if (j > 0) ws.triplets.emplace_back(j - 1, j - 1, w);
      if (i > 0 && j > 0) {
        ws.triplets.emplace_back(i - 1, j - 1, -w);
        ws.triplets.emplace_back(j - 1, i - 1, -w);
      }
    }
  }
  ws.matrix.resize(n - 1, n - 1);
  ws.matrix.setFromTriplets(ws.triplets.begin(), ws.triplets.end());
  ws.ldlt.compute(ws.matrix);
  if (ws.ldlt.info() != Eigen::Success) return false;

  auto area_of = [&](const std::vector<Vec2>& q, std::size_t f) {
    const auto& t = c.triangles[f];
    return signed_area(q[t[0]], q[t[1]], q[t[2]]);
  };
  // Local step: best rotations for uv; returns the energy with them.
  auto local_step = [&]() {
    double energy = 0.0;
    for (std::size_t f = 0; f < nf; ++f) {
      const auto& t = c.triangles[f];
      const std::array<Vec2, 3>& x = ws.frames[f];
      double s00 = 0.0, s01 = 0.0, s10 = 0.0, s11 = 0.0;
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        const double w = ws.half_cot[f][k];
        const Vec2 du = uv[t[b]] - uv[t[a]], dx = x[b] - x[a];
        s00 += w * du[0] * dx[0];
        s01 += w * du[0] * dx[1];
        s10 += w * du[1] * dx[0];
        s11 += w * du[1] * dx[1];
      }
      const double angle = std::atan2(s10 - s01, s00 + s11);
      const Vec2 r(std::cos(angle), std::sin(angle));
      ws.rotation[f] = r;
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        const Vec2 du = uv[t[b]] - uv[t[a]], dx = x[b] - x[a];
        const Vec2 d = du - Vec2(r[0] * dx[0] - r[1] * dx[1], r[1] * dx[0] + r[0] * dx[1]);
        energy += ws.half_cot[f][k] * d.sqrnorm();
      }
    }
    return energy;
  };
  // Global step: next = argmin E(., rotations), vertex 0 kept.
  auto global_step = [&]() {
    ws.rhs.setZero(n - 1, 2);
    for (std::size_t f = 0; f < nf; ++f) {
      const auto& t = c.triangles[f];
      const std::array<Vec2, 3>& x = ws.frames[f];
      const Vec2 r = ws.rotation[f];
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3, i = t[a], j = t[b];
        const double w = ws.half_cot[f][k];
        const Vec2 dx = x[b] - x[a];
        const Vec2 rdx = w * Vec2(r[0] * dx[0] - r[1] * dx[1], r[1] * dx[0] + r[0] * dx[1]);
        // Row i: w (u_i - u_j) = -w R dx; row j: w (u_j - u_i) = w R dx.
        if (i > 0) {
          ws.rhs(i - 1, 0) -= rdx[0];
          ws.rhs(i - 1, 1) -= rdx[1];
          if (j == 0) {
            ws.rhs(i - 1, 0) += w * uv[0][0];
            ws.rhs(i - 1, 1) += w * uv[0][1];
          }
        }
        if (j > 0) {
          ws.rhs(j - 1, 0) += rdx[0];
          ws.rhs(j - 1, 1) += rdx[1];
          if (i == 0) {
            ws.rhs(j - 1, 0) += w * uv[0][0];
            ws.rhs(j - 1, 1) += w * uv[0][1];
          }
        }
      }
    }
    ws.solution = ws.ldlt.solve(ws.rhs);
    if (ws.ldlt.info() != Eigen::Success || !ws.solution.allFinite()) return false;
    ws.next.resize(static_cast<std::size_t>(n));
    ws.next[0] = uv[0];
    for (int i = 1; i < n; ++i) ws.next[i] = Vec2(ws.solution(i - 1, 0), ws.solution(i - 1, 1));
    return true;
  };

  for (std::size_t f = 0; f < nf; ++f) ws.positive[f] = area_of(uv, f) > 0.0 ? 1 : 0;
  double energy = local_step();
  for (int it = 0; it < options.arap_iterations; ++it) {
    if (!global_step()) return false;
    // Largest step 2^-h toward next that keeps every positive triangle positive.
    bool accepted = false;
    ws.trial.resize(static_cast<std::size_t>(n));
    for (int h = 0; h <= kArapMaxHalvings && !accepted; ++h) {
      if (h > 0) ++stats.halvings;
      const double step = std::ldexp(1.0, -h);
      for (int i = 0; i < n; ++i)
        ws.trial[i] = h == 0 ? ws.next[i] : uv[i] + step * (ws.next[i] - uv[i]);
      accepted = true;
      for (std::size_t f = 0; f < nf && accepted; ++f)
        if (ws.positive[f] && !(area_of(ws.trial, f) > 0.0)) accepted = false;
    }
    if (!accepted) {
      ++stats.rejected;
      break;
    }
    uv.swap(ws.trial);
    for (std::size_t f = 0; f < nf; ++f) ws.positive[f] = area_of(uv, f) > 0.0 ? 1 : 0;
    ++stats.iterations;
    const double previous = energy;
    energy = local_step();
    if (options.arap_tolerance > 0.0 && !(previous - energy > options.arap_tolerance * previous))
      break;
  }
  return true;
}

}  // namespace diskify::param
