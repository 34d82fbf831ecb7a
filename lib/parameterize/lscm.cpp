/// \file lscm.cpp
/// Least-squares conformal maps (Levy et al. 2002), free boundary.

#include "methods.hpp"

#include <cmath>

namespace diskify::param {

/// Least-squares conformal map (Levy et al. 2002). In the isometric frame of a triangle T, the
/// Cauchy-Riemann residual grad v - R90 grad u vanishes exactly when T is mapped by an
/// orientation-preserving similarity, and E = sum_T A_T |grad v - R90 grad u|^2 =
/// sum_T A_T (|grad u|^2 + |grad v|^2) - 2 sum_T (UV area of T). Written so (the symmetric
/// formulation), u and v each get the cotangent Laplacian and the area term couples them only
/// along the chart boundary (the signed area of the UV polygon is
/// 1/2 sum_{boundary edges ij} (u_i v_j - u_j v_i)), which keeps the system as sparse as two
/// Laplacians. A triangle whose doubled area is floored (degenerate) has its Dirichlet terms
/// computed with the floored area A' > A, i.e. scaled by A / A' like its area term must be for
/// the energy to stay a sum of squares: that triangle's area coupling is corrected by
/// (A / A' - 1). Two boundary vertices far apart are pinned; the normal equations (symmetric
/// positive definite on a connected chart) are solved with sparse LDLT, u and v coupled.
bool solve_lscm(const Chart& c, Workspace& ws, std::vector<Vec2>& uv) {
  const int n = c.n(), nb = c.nb;
  // Pins: the boundary vertex farthest from boundary vertex 0, then the one farthest from it.
  int pin0 = 0;
  double best = -1.0;
  for (int i = 0; i < nb; ++i) {
    const double d = (c.points[i] - c.points[0]).sqrnorm();
    if (d > best) best = d, pin0 = i;
  }
  int pin1 = pin0 == 0 ? 1 : 0;
  best = -1.0;
  for (int i = 0; i < nb; ++i) {
    if (i == pin0) continue;
    const double d = (c.points[i] - c.points[pin0]).sqrnorm();
    if (d > best) best = d, pin1 = i;
  }
  double distance = (c.points[pin1] - c.points[pin0]).norm();
  if (!(distance > 0.0) || !std::isfinite(distance)) distance = 1.0;
  uv[pin0] = Vec2(0, 0);
  uv[pin1] = Vec2(distance, 0);

  ws.var.assign(static_cast<std::size_t>(n), -1);
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (i != pin0 && i != pin1) ws.var[i] = m++;
  if (m == 0) return true;
  ws.triplets.clear();
  ws.rhs1.setZero(2 * m);
  // E = X^T Q X over X = (u, v); adds `value` to Q(row (a, qa), column (b, qb)) (callers add the
  // symmetric entry too). Only the lower triangle is stored (all SimplicialLDLT reads); columns
  // of pinned variables go to the right-hand side of Q_ff X_f = -Q_fp X_p.
  auto add = [&](int a, int qa, int b, int qb, double value) {
    const int ra = ws.var[a], rb = ws.var[b];
    if (ra < 0) return;
    const int row = ra + qa * m;
    if (rb < 0)
      ws.rhs1[row] -= value * uv[b][qb];
    else if (row >= rb + qb * m)
      ws.triplets.emplace_back(row, rb + qb * m, value);
  };
  // -coef * (u_i v_j - u_j v_i), i.e. -2 coef x (the UV area term of a counter-clockwise edge ij).
  auto area_coupling = [&](int i, int j, double coef) {
    add(i, 0, j, 1, -0.5 * coef);
    add(j, 1, i, 0, -0.5 * coef);
    add(j, 0, i, 1, 0.5 * coef);
    add(i, 1, j, 0, 0.5 * coef);
  };
  for (const auto& t : c.triangles) {
    const Vec3* p[3] = {&c.points[t[0]], &c.points[t[1]], &c.points[t[2]]};
    double dots[3], longest = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = *p[(k + 1) % 3] - *p[k], b = *p[(k + 2) % 3] - *p[k];
      dots[k] = OpenMesh::dot(a, b);
      longest = std::max(longest, a.sqrnorm());
    }
    const double area2 = OpenMesh::cross(*p[1] - *p[0], *p[2] - *p[0]).norm();
    const double floored = floored_doubled_area(area2, longest);
    for (int k = 0; k < 3; ++k) {
      const double w = 0.5 * dots[k] / floored;  // cot / 2 of corner k, on the opposite edge
      const int i = t[(k + 1) % 3], j = t[(k + 2) % 3];
      for (int q = 0; q < 2; ++q) {
        add(i, q, i, q, w);
        add(j, q, j, q, w);
        add(i, q, j, q, -w);
        add(j, q, i, q, -w);
      }
    }
    const double ratio = area2 / floored;
    if (ratio < 1.0)
      for (int k = 0; k < 3; ++k) area_coupling(t[k], t[(k + 1) % 3], ratio - 1.0);
  }
  for (int i = 0; i < nb; ++i) area_coupling(i, (i + 1) % nb, 1.0);
  ws.matrix.resize(2 * m, 2 * m);
  ws.matrix.setFromTriplets(ws.triplets.begin(), ws.triplets.end());
  ws.ldlt.compute(ws.matrix);
  if (ws.ldlt.info() != Eigen::Success) return false;
  ws.solution1 = ws.ldlt.solve(ws.rhs1);
  if (ws.ldlt.info() != Eigen::Success || !ws.solution1.allFinite()) return false;
  for (int i = 0; i < n; ++i)
    if (ws.var[i] >= 0) uv[i] = Vec2(ws.solution1[ws.var[i]], ws.solution1[m + ws.var[i]]);
  return true;
}

}  // namespace diskify::param
