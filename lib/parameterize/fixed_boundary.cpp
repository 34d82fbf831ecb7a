/// \file fixed_boundary.cpp
/// Fixed-boundary linear maps: Tutte (uniform weights), Floater's mean value and harmonic
/// (cotangent) weights.

#include "methods.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <string>

namespace diskify::param {

namespace {

/// The mean-value start's relative residual when solved iteratively. The map's smallest
/// triangles (a protrusion squeezed towards the fixed boundary) need an accurate solve; a start
/// with a triangle that is not positive is factored instead. Measured on turbineblade and
/// kitten: 1e-10, 1e-7 and 1e-5 give the same charts and discrepancies, 1e-7 about 15% less
/// start time than 1e-10.
constexpr double kStartTolerance = 1e-8;
constexpr int kStartMaxIterations = 300;

/// The mean-value system by BiCGSTAB preconditioned with multigrid on its symmetric part. False
/// if it does not converge or a triangle of the result is not positive (the caller factors).
bool solve_mean_value_iteratively(const Chart& c, Workspace& ws, std::vector<Vec2>& uv) {
  const int nb = c.nb, ni = c.n() - nb;
  // The preconditioner's matrix: the Laplacian of the symmetrized weights (w_ij + w_ji) / 2,
  // with the boundary couplings of each row kept, so it is diagonally dominant and SPD (the
  // symmetric part of the mean-value matrix itself need not be).
  ws.transposed = ws.matrix.transpose();
  ws.lower = (0.5 * (ws.matrix + ws.transposed)).triangularView<Eigen::Lower>();
  {
    Eigen::VectorXd shift = Eigen::VectorXd::Zero(ni);
    for (int j = 0; j < ni; ++j)
      for (SparseMatrix::InnerIterator e(ws.matrix, j); e; ++e)
        if (e.row() != j) {  // A(row, j): off the row sum of `row`, off the column sum of j
          shift[e.row()] += 0.5 * e.value();
          shift[j] -= 0.5 * e.value();
        }
    for (int j = 0; j < ni; ++j) ws.lower.coeffRef(j, j) += shift[j];
  }
  if (!ws.amg.setup(ws.lower) || !ws.amg.coarse_enough()) return false;
  ws.block_rhs = ws.rhs;
  const int it = ws.amg.solve_nonsymmetric(ws.transposed, ws.block_rhs, ws.block_solution,
                                           kStartTolerance, kStartMaxIterations);
  if (it > kStartMaxIterations || !ws.block_solution.allFinite()) return false;
  std::vector<Vec2> q(uv.begin(), uv.begin() + nb);
  q.resize(static_cast<std::size_t>(c.n()));
  for (int i = 0; i < ni; ++i) q[nb + i] = Vec2(ws.block_solution(i, 0), ws.block_solution(i, 1));
  for (const auto& t : c.triangles)
    if (!(signed_area(q[t[0]], q[t[1]], q[t[2]]) > 0.0)) return false;
  std::copy(q.begin() + nb, q.end(), uv.begin() + nb);
  return true;
}

}  // namespace

/// Interior vertices i of the chart solve sum_j w_ij (u_i - u_j) = 0 with uv[0..nb) fixed.
/// Weights are gathered per triangle corner: uniform 1/2 per triangle edge (each edge at an
/// interior vertex has two triangles), mean value tan(a_i / 2) / |x_i - x_j| at corner i for its
/// two edges (Floater 2003, eq. 5.1), cotangent cot(c) / 2 for the edge opposite corner c.
/// Symmetric systems use sparse Cholesky (LDLT), mean value SymmetricPatternLU. Returns false (with
/// a reason) if a factorization or solve fails or gives non-finite values.
bool solve_fixed_boundary(const Chart& c, Weights weights, Workspace& ws, std::vector<Vec2>& uv,
                          std::string& why, int amg_min_unknowns) {
  const int nb = c.nb, ni = c.n() - nb;
  if (ni == 0) return true;
  ws.triplets.clear();
  ws.triplets.reserve(12 * c.triangles.size() + static_cast<std::size_t>(ni));
  ws.diagonal.assign(static_cast<std::size_t>(ni), 0.0);
  ws.rhs.setZero(ni, 2);
  auto add = [&](int i, int j, double w) {  // w_ij (u_i - u_j) in the row of vertex i
    if (i < nb) return;
    const int row = i - nb;
    ws.diagonal[row] += w;
    if (j >= nb) {
      ws.triplets.emplace_back(row, j - nb, -w);
    } else {
      ws.rhs(row, 0) += w * uv[j][0];
      ws.rhs(row, 1) += w * uv[j][1];
    }
  };
  double edge_floor = 0.0;
  if (weights == Weights::mean_value) {
    double sum = 0.0;
    for (const auto& t : c.triangles)
      for (int k = 0; k < 3; ++k) sum += (c.points[t[(k + 1) % 3]] - c.points[t[k]]).norm();
    const double mean = sum / (3.0 * static_cast<double>(c.triangles.size()));
    edge_floor = kMvcEdgeFloor * (mean > 0.0 && std::isfinite(mean) ? mean : 1.0);
  }
  for (const auto& t : c.triangles) {
    switch (weights) {
      case Weights::uniform:
        for (int k = 0; k < 3; ++k) {
          add(t[k], t[(k + 1) % 3], 0.5);
          add(t[k], t[(k + 2) % 3], 0.5);
        }
        break;
      case Weights::cotangent: {
        const auto cot = cotangents(c.points[t[0]], c.points[t[1]], c.points[t[2]]);
        for (int k = 0; k < 3; ++k) {
          const int i = t[(k + 1) % 3], j = t[(k + 2) % 3];
          add(i, j, 0.5 * cot[k]);
          add(j, i, 0.5 * cot[k]);
        }
        break;
      }
      case Weights::mean_value:
        for (int k = 0; k < 3; ++k) {
          const int i = t[k], j = t[(k + 1) % 3], l = t[(k + 2) % 3];
          if (i < nb) continue;
          const Vec3 a = c.points[j] - c.points[i], b = c.points[l] - c.points[i];
          const double la = a.norm(), lb = b.norm();
          const double tan_half = std::clamp(tan_half_angle(a, b, la, lb), kMvcTanMin, kMvcTanMax);
          add(i, j, tan_half / std::max(la, edge_floor));
          add(i, l, tan_half / std::max(lb, edge_floor));
        }
        break;
    }
  }
  for (int row = 0; row < ni; ++row) ws.triplets.emplace_back(row, row, ws.diagonal[row]);
  ws.matrix.resize(ni, ni);
  ws.matrix.setFromTriplets(ws.triplets.begin(), ws.triplets.end());
  const std::string size = std::to_string(ni) + "x" + std::to_string(ni);
  if (weights == Weights::mean_value && ni >= amg_min_unknowns &&
      solve_mean_value_iteratively(c, ws, uv))
    return true;
  if (weights == Weights::mean_value) {
    if (!ws.lu.compute(ws.matrix)) {
      why = "sparse LU factorization of the " + size + " mean-value system failed";
      return false;
    }
    ws.solution = ws.rhs;
    ws.lu.solve(ws.solution);
  } else {
    ws.ldlt.compute(ws.matrix);
    if (ws.ldlt.info() != Eigen::Success) {
      why = "Cholesky factorization of the " + size + " Laplacian failed";
      return false;
    }
    ws.solution = ws.ldlt.solve(ws.rhs);
    if (ws.ldlt.info() != Eigen::Success) {
      why = "Laplacian solve failed";
      return false;
    }
  }
  if (!ws.solution.allFinite()) {
    why = weights == Weights::uniform      ? "non-finite Tutte solution"
          : weights == Weights::mean_value ? "non-finite mean-value solution"
                                           : "non-finite harmonic solution";
    return false;
  }
  for (int i = 0; i < ni; ++i) uv[nb + i] = Vec2(ws.solution(i, 0), ws.solution(i, 1));
  return true;
}

void release_fixed_boundary(Workspace& ws, std::size_t min_triplets) {
  if (ws.triplets.capacity() < min_triplets) return;
  Triplets().swap(ws.triplets);
  ws.matrix = SparseMatrix();
  ws.transposed = SparseMatrix();
  ws.lower = SparseMatrix();
  ws.lu.release();
  ws.rhs = UvMatrix();
  ws.solution = UvMatrix();
  ws.block_rhs = AmgSolver::Block();
  ws.block_solution = AmgSolver::Block();
  std::vector<double>().swap(ws.diagonal);
}

/// Tutte's embedding; the last resort of every method, so a failure throws Error(solver).
void tutte(const Chart& c, BoundaryShape shape, Workspace& ws, std::vector<Vec2>& uv) {
  place_boundary(c, shape, ws, uv);
  std::string why;
  if (!solve_fixed_boundary(c, Weights::uniform, ws, uv, why))
    throw Error(ErrorCode::solver, "region " + std::to_string(c.region) + ": " + why);
}

}  // namespace diskify::param
