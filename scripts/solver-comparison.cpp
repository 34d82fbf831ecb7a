// One slim-like system per size, solved both ways: Eigen's SimplicialLDLT (pattern analyzed
// once; one factorization and two solves, as an iteration of slim with --slim-solver direct)
// against lib/parameterize/amg.hpp (setup, update, and conjugate gradients on both right-hand
// sides at 1e-4, slim's default, and at 1e-8). The matrix: a triangulated m x m grid's Laplacian
// whose per-triangle weights vary smoothly over three orders of magnitude (as slim's reweighting
// does), plus slim's proximal term. Prints a Markdown table row per size (BENCHMARKS.md,
// "Multigrid"). Build and run from the repository root:
//   g++ -O2 -DNDEBUG -std=c++17 -Ilib -I/usr/include/eigen3 scripts/solver-comparison.cpp
//     lib/parameterize/amg.cpp -o /tmp/solver-comparison && /tmp/solver-comparison
// (one command line; scripts/benchmarks.sh runs it).

#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "parameterize/amg.hpp"

using Matrix = Eigen::SparseMatrix<double>;
using diskify::param::AmgSolver;

namespace {

Matrix grid_laplacian(int m) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [&](int i, int j) { return i * m + j; };
  auto edge = [&](int p, int q, double w) {
    t.emplace_back(p, q, -w);
    t.emplace_back(q, p, -w);
    t.emplace_back(p, p, w);
    t.emplace_back(q, q, w);
  };
  for (int i = 0; i + 1 < m; ++i)
    for (int j = 0; j + 1 < m; ++j) {
      const double w = std::pow(10.0, 3.0 * (0.5 + 0.5 * std::sin(0.05 * i) * std::cos(0.07 * j)));
      edge(id(i, j), id(i + 1, j), w);
      edge(id(i, j), id(i, j + 1), w);
      edge(id(i + 1, j), id(i, j + 1), w);
      edge(id(i + 1, j + 1), id(i + 1, j), w);
      edge(id(i + 1, j + 1), id(i, j + 1), w);
    }
  for (int k = 0; k < m * m; ++k) t.emplace_back(k, k, 4e-8);
  Matrix a(m * m, m * m);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main() {
  std::printf(
      "| unknowns | LDLT factor + 2 solves | amg setup | amg update | CG its (1e-4) | CG s | "
      "CG its (1e-8) | CG s | levels | error at 1e-4 "
      "|\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (int m : {100, 160, 230, 320, 450, 640, 900}) {
    const Matrix full = grid_laplacian(m);
    const Matrix lower = full.triangularView<Eigen::Lower>();
    const int n = m * m;
    AmgSolver::Block b(n, 2);
    for (int i = 0; i < n; ++i) {
      b(i, 0) = std::sin(0.3 * i);
      b(i, 1) = std::cos(0.17 * i);
    }
    b.col(0).array() -= b.col(0).mean();  // a gradient: no translation component
    b.col(1).array() -= b.col(1).mean();
    Eigen::SimplicialLDLT<Matrix> ldlt;
    ldlt.analyzePattern(lower);
    double t0 = now();
    ldlt.factorize(lower);
    const Eigen::MatrixXd reference = ldlt.solve(Eigen::MatrixXd(b));
    const double direct = now() - t0;
    AmgSolver amg;
    AmgSolver::Block x;
    t0 = now();
    amg.setup(lower);
    const double setup = now() - t0;
    t0 = now();
    amg.update(lower);
    const double update = now() - t0;
    t0 = now();
    const int it4 = amg.solve(b, x, 1e-4, 500);
    const double cg4 = now() - t0;
    const double error = (Eigen::MatrixXd(x) - reference).norm() / reference.norm();
    t0 = now();
    const int it8 = amg.solve(b, x, 1e-8, 500);
    const double cg8 = now() - t0;
    std::printf("| %d | %.3f s | %.3f s | %.3f s | %d | %.3f s | %d | %.3f s | %d | %.1e |\n", n,
                direct, setup, update, it4, cg4, it8, cg8, amg.levels(), error);
  }
}
