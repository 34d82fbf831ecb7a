// Tests of the multigrid-preconditioned iterative solvers (lib/parameterize/amg.hpp) against
// direct factorizations, and of slim with them against slim with the factorization.

#include <doctest/doctest.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "checks.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/repair.hpp"
#include "fixtures.hpp"
#include "parameterize/amg.hpp"
#include "parameterize/sparse_lu.hpp"

namespace {

using Matrix = Eigen::SparseMatrix<double>;
using diskify::param::AmgSolver;

/// The m x m grid's 5-point Laplacian with a coefficient jump (1 on the left half, `jump` on
/// the right) and a Dirichlet boundary; `skew` > 0 makes the weight of i -> j differ from
/// j -> i (a nonsymmetric M-matrix, like the mean-value system). Full matrix.
Matrix grid_matrix(int m, double jump, double skew) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [&](int i, int j) { return i * m + j; };
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      double diagonal = 0.0;
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int a = i + di[k], b = j + dj[k];
        const double c = (j < m / 2 && (b < m / 2 || b >= m)) ? 1.0 : jump;
        const double w = c * (1.0 + skew * ((id(i, j) * 7 + k * 3) % 5) / 5.0);
        diagonal += w;
        if (a >= 0 && a < m && b >= 0 && b < m) t.emplace_back(id(i, j), id(a, b), -w);
      }
      t.emplace_back(id(i, j), id(i, j), diagonal);
    }
  Matrix a(m * m, m * m);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  return a;
}

AmgSolver::Block right_hand_sides(int n) {
  AmgSolver::Block b(n, 2);
  for (int i = 0; i < n; ++i) {
    b(i, 0) = std::sin(0.37 * i) + 0.5;
    b(i, 1) = (i % 11) - 5.0;
  }
  return b;
}

/// The preconditioner's matrix of a nonsymmetric a (a_t its transpose): symmetrized
/// off-diagonals, made diagonally dominant; its lower triangle.
Matrix symmetric_part_lower(const Matrix& a, const Matrix& a_t) {
  Matrix sym = 0.5 * (a + a_t);
  for (int i = 0; i < sym.rows(); ++i) {
    double off = 0.0;
    for (Matrix::InnerIterator e(sym, i); e; ++e)
      if (e.row() != i) off += std::abs(e.value());
    sym.coeffRef(i, i) = std::max(sym.coeff(i, i), off + 1e-3);
  }
  return sym.triangularView<Eigen::Lower>();
}

double relative_error(const AmgSolver::Block& x, const Eigen::MatrixXd& reference) {
  return (Eigen::MatrixXd(x) - reference).norm() / reference.norm();
}

}  // namespace

TEST_CASE("amg: conjugate gradients with the multigrid cycle match the factorization") {
  const int m = 90;
  for (double jump : {1.0, 1000.0}) {
    CAPTURE(jump);
    const Matrix full = grid_matrix(m, jump, 0.0);
    const Matrix lower = full.triangularView<Eigen::Lower>();
    AmgSolver amg;
    REQUIRE(amg.setup(lower));
    CHECK(amg.levels() >= 3);  // 8100 unknowns down to at most a few hundred
    CHECK(amg.size(amg.levels() - 1) <= 400);
    const AmgSolver::Block b = right_hand_sides(m * m);
    Eigen::SimplicialLDLT<Matrix> ldlt(full);
    const Eigen::MatrixXd reference = ldlt.solve(Eigen::MatrixXd(b));
    AmgSolver::Block x;
    const int it = amg.solve(b, x, 1e-10, 200);
    CHECK(it <= 40);  // multigrid: a few dozen at most, where plain CG takes hundreds
    CHECK(relative_error(x, reference) < 1e-7);

    // New values on the same pattern (slim's reweighting): update() keeps the aggregates.
    // (Another coefficient jump: the same pattern, other values.)
    const Matrix scaled =
        Matrix(grid_matrix(m, 3.0 * jump + 40.0, 0.0).triangularView<Eigen::Lower>());
    REQUIRE(amg.update(scaled));
    const Matrix scaled_full = scaled.selfadjointView<Eigen::Lower>();
    ldlt.compute(scaled_full);
    const Eigen::MatrixXd reference2 = ldlt.solve(Eigen::MatrixXd(b));
    CHECK(amg.solve(b, x, 1e-10, 200) <= 60);
    CHECK(relative_error(x, reference2) < 1e-7);

    // The same input, the same bits.
    AmgSolver once, again;
    REQUIRE(once.setup(scaled));
    REQUIRE(again.setup(scaled));
    AmgSolver::Block y, z;
    once.solve(b, y, 1e-6, 200);
    again.solve(b, z, 1e-6, 200);
    CHECK((y.array() == z.array()).all());
  }
}

TEST_CASE("amg: weights over twelve orders of magnitude still coarsen a large system") {
  // A 260 x 260 grid Laplacian (67,600 unknowns) whose edge weights are spread log-uniformly
  // over 1e-6 .. 1e6 (slim's proxy at a squeezed start): few connections pass the strength
  // test, and the levels used to stop coarsening at tens of thousands of unknowns (coarse_enough
  // false: the chart was factored instead). Plain aggregation takes over.
  const int m = 260;
  std::vector<Eigen::Triplet<double>> t;
  std::vector<double> diagonal(static_cast<std::size_t>(m * m), 1e-6);
  std::uint64_t state = 12345;
  auto weight = [&]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const double u = static_cast<double>(state >> 11) * 0x1p-53;
    return std::pow(10.0, -6.0 + 12.0 * u);
  };
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const int a = i * m + j;
      for (int k = 0; k < 2; ++k) {
        const int b = k == 0 ? (i + 1 < m ? a + m : -1) : (j + 1 < m ? a + 1 : -1);
        if (b < 0) continue;
        const double w = weight();
        t.emplace_back(std::max(a, b), std::min(a, b), -w);
        diagonal[a] += w;
        diagonal[b] += w;
      }
    }
  for (int a = 0; a < m * m; ++a) t.emplace_back(a, a, diagonal[a]);
  Matrix lower(m * m, m * m);
  lower.setFromTriplets(t.begin(), t.end());
  AmgSolver amg;
  REQUIRE(amg.setup(lower));
  CHECK(amg.coarse_enough());
  const Matrix full = lower.selfadjointView<Eigen::Lower>();
  Eigen::SimplicialLDLT<Matrix> ldlt(full);
  const AmgSolver::Block b = right_hand_sides(m * m);
  const Eigen::MatrixXd reference = ldlt.solve(Eigen::MatrixXd(b));
  AmgSolver::Block x;
  const int it = amg.solve(b, x, 1e-8, 400);
  CHECK(it <= 400);
  CHECK(relative_error(x, reference) < 1e-4);
}

TEST_CASE("amg: BiCGSTAB preconditioned on the symmetric part solves a nonsymmetric M-matrix") {
  const int m = 80;
  const Matrix a = grid_matrix(m, 10.0, 0.8);
  const Matrix a_t = a.transpose();
  REQUIRE((Matrix(a - a_t)).norm() > 0.1);  // really nonsymmetric
  AmgSolver amg;
  REQUIRE(amg.setup(symmetric_part_lower(a, a_t)));
  const AmgSolver::Block b = right_hand_sides(m * m);
  Eigen::SparseLU<Matrix> lu(a);
  REQUIRE(lu.info() == Eigen::Success);
  const Eigen::MatrixXd reference = lu.solve(Eigen::MatrixXd(b));
  AmgSolver::Block x;
  const int it = amg.solve_nonsymmetric(a_t, b, x, 1e-10, 300);
  CHECK(it <= 100);
  CHECK(relative_error(x, reference) < 1e-6);
}

TEST_CASE("amg: threads give the same bits") {
  // 260 x 260 = 67,600 unknowns: every pass over the finest levels runs on the threads.
  const int m = 260;
  const Matrix full = grid_matrix(m, 1000.0, 0.0);
  const Matrix lower = full.triangularView<Eigen::Lower>();
  const Matrix skewed = grid_matrix(m, 10.0, 0.8);
  const Matrix skewed_t = skewed.transpose();
  const Matrix sym_lower = symmetric_part_lower(skewed, skewed_t);
  const AmgSolver::Block b = right_hand_sides(m * m);
  Eigen::SimplicialLDLT<Matrix> ldlt(full);
  const Eigen::MatrixXd reference = ldlt.solve(Eigen::MatrixXd(b));
  AmgSolver::Block x1, n1;
  int it1 = 0, nit1 = 0;
  for (int threads : {1, 2, 8}) {
    CAPTURE(threads);
    AmgSolver amg;
    amg.set_threads(threads);
    REQUIRE(amg.setup(lower));
    AmgSolver::Block x;
    const int it = amg.solve(b, x, 1e-10, 200);
    CHECK(it <= 40);
    CHECK(relative_error(x, reference) < 1e-7);
    REQUIRE(amg.update(lower));  // the same values again: the same solve
    AmgSolver::Block y;
    CHECK(amg.solve(b, y, 1e-10, 200) == it);
    CHECK((x.array() == y.array()).all());
    AmgSolver nonsym;
    nonsym.set_threads(threads);
    REQUIRE(nonsym.setup(sym_lower));
    AmgSolver::Block z;
    const int nit = nonsym.solve_nonsymmetric(skewed_t, b, z, 1e-10, 300);
    CHECK(nit <= 100);
    CHECK((Eigen::MatrixXd(skewed * Eigen::MatrixXd(z)) - Eigen::MatrixXd(b)).norm() <
          1e-8 * Eigen::MatrixXd(b).norm());
    if (threads == 1) {
      x1 = x;
      it1 = it;
      n1 = z;
      nit1 = nit;
    } else {
      CHECK(it == it1);
      CHECK(nit == nit1);
      CHECK((x.array() == x1.array()).all());
      CHECK((z.array() == n1.array()).all());
    }
  }
}

TEST_CASE("sparse LU: released, it factors and solves again to the same values") {
  // release() frees the factors between a chart's start and its optimization; the next chart's
  // compute() must not depend on anything it freed.
  const Matrix a = grid_matrix(24, 10.0, 0.5);
  const AmgSolver::Block b = right_hand_sides(static_cast<int>(a.rows()));
  Eigen::SparseLU<Matrix> reference(a);
  REQUIRE(reference.info() == Eigen::Success);
  const Eigen::MatrixXd x = reference.solve(Eigen::MatrixXd(b));
  diskify::param::SymmetricPatternLU lu;
  diskify::param::UvMatrix first = b, second = b;
  REQUIRE(lu.compute(a));
  lu.solve(first);
  lu.release();
  REQUIRE(lu.compute(a));
  lu.solve(second);
  CHECK(relative_error(first, x) < 1e-10);
  CHECK((first - second).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("amg: slim with the iterative solver gives the factorization's map") {
  // A 70 x 70 curved grid: about 5000 vertices, one chart, amg forced (0 vertices up).
  diskify::Mesh base = diskify::repair(fixtures::grid(70, 70, false, false, [](int i, int j) {
                         const double x = i / 70.0, y = j / 70.0;
                         return diskify::Vec3(x, y, 0.3 * std::sin(3.0 * x) * std::cos(2.0 * y));
                       })).mesh;
  checks::set_regions(base, [](int, const diskify::Vec3&) { return 0; });
  diskify::ParameterizeOptions options;
  options.method = diskify::ParamMethod::slim;
  options.slim_iterations = 10;
  options.slim_solver = diskify::SlimSolver::direct;
  diskify::Mesh direct_mesh = base;
  const diskify::ParameterizeResult direct = diskify::parameterize(direct_mesh, options);
  CHECK(direct.slim_amg_charts == 0);

  options.slim_solver = diskify::SlimSolver::amg;
  diskify::Mesh amg_mesh = base;
  const diskify::ParameterizeResult amg = diskify::parameterize(amg_mesh, options);
  CHECK(amg.slim_amg_charts == 1);
  CHECK(amg.slim_amg_fallbacks == 0);
  CHECK(amg.slim_factorizations == 0);
  CHECK(amg.slim_cg_iterations > 0);
  CHECK(amg.flipped_triangles == 0);
  CHECK(amg.slim_energy_start == doctest::Approx(direct.slim_energy_start).epsilon(1e-6));
  CHECK(amg.slim_energy_end == doctest::Approx(direct.slim_energy_end).epsilon(1e-4));
  CHECK(amg.slim_iterations == direct.slim_iterations);

  // auto: below the size threshold the factorization, above it amg.
  options.slim_solver = diskify::SlimSolver::automatic;
  options.slim_amg_min_vertices = 1000000;
  diskify::Mesh small = base;
  CHECK(diskify::parameterize(small, options).slim_amg_charts == 0);
  options.slim_amg_min_vertices = 1000;
  options.slim_amg_start_min_vertices = 1000;
  diskify::Mesh large = base;
  const diskify::ParameterizeResult automatic = diskify::parameterize(large, options);
  CHECK(automatic.slim_amg_charts == 1);
  CHECK(checks::differing_uvs(amg_mesh, large) == 0);  // the same solver, the same bits

  options.slim_cg_tolerance = 0.0;
  CHECK_THROWS_AS(diskify::parameterize(large, options), diskify::Error);
  options.slim_cg_tolerance = 1e-4;
  options.slim_amg_min_vertices = -1;
  CHECK_THROWS_AS(diskify::parameterize(large, options), diskify::Error);
}
