/// \file sparse_lu.cpp
/// SymmetricPatternLU: up-looking sparse LDU without pivoting (see sparse_lu.hpp).

#include "sparse_lu.hpp"

#include <Eigen/OrderingMethods>
#include <cmath>

namespace diskify::param {

bool SymmetricPatternLU::compute(const SparseMatrix& a) {
  n_ = static_cast<int>(a.rows());
  Eigen::AMDOrdering<int> amd;  // on the pattern of A + A^T
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> p;
  amd(a, p);
  old_of_new_.resize(static_cast<std::size_t>(n_));
  new_of_old_.resize(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) old_of_new_[i] = p.indices()[i];
  for (int i = 0; i < n_; ++i) new_of_old_[old_of_new_[i]] = i;
  // C = P A P^T by columns (c_*) and by rows (r_*), with counting sorts; rows within a column
  // stay unsorted, which nothing below needs.
  c_start_.assign(static_cast<std::size_t>(n_) + 1, 0);
  r_start_.assign(static_cast<std::size_t>(n_) + 1, 0);
  for (int j = 0; j < n_; ++j)
    for (SparseMatrix::InnerIterator it(a, j); it; ++it) {
      ++c_start_[new_of_old_[j] + 1];
      ++r_start_[new_of_old_[it.row()] + 1];
    }
  for (int k = 0; k < n_; ++k) {
    c_start_[k + 1] += c_start_[k];
    r_start_[k + 1] += r_start_[k];
  }
  const std::size_t nnz_a = static_cast<std::size_t>(c_start_[n_]);
  c_index_.resize(nnz_a);
  r_index_.resize(nnz_a);
  c_value_.resize(nnz_a);
  r_value_.resize(nnz_a);
  c_fill_.assign(c_start_.begin(), c_start_.end() - 1);
  r_fill_.assign(r_start_.begin(), r_start_.end() - 1);
  for (int j = 0; j < n_; ++j)
    for (SparseMatrix::InnerIterator it(a, j); it; ++it) {
      const int row = new_of_old_[it.row()], col = new_of_old_[j];
      c_index_[c_fill_[col]] = row;
      c_value_[c_fill_[col]++] = it.value();
      r_index_[r_fill_[row]] = col;
      r_value_[r_fill_[row]++] = it.value();
    }

  // Symbolic: elimination tree and column counts of L (ldl_symbolic).
  parent_.assign(static_cast<std::size_t>(n_), -1);
  flag_.assign(static_cast<std::size_t>(n_), -1);
  count_.assign(static_cast<std::size_t>(n_), 0);
  auto count_reach = [&](int i, int k) {
    for (; flag_[i] != k; i = parent_[i]) {
      if (parent_[i] == -1) parent_[i] = k;
      ++count_[i];
      flag_[i] = k;
    }
  };
  for (int k = 0; k < n_; ++k) {
    flag_[k] = k;
    for (int q = c_start_[k]; q < c_start_[k + 1]; ++q)
      if (c_index_[q] < k) count_reach(c_index_[q], k);
    for (int q = r_start_[k]; q < r_start_[k + 1]; ++q)
      if (r_index_[q] < k) count_reach(r_index_[q], k);
  }
  start_.assign(static_cast<std::size_t>(n_) + 1, 0);
  for (int k = 0; k < n_; ++k) start_[k + 1] = start_[k] + count_[k];
  const std::size_t nnz = static_cast<std::size_t>(start_[n_]);
  row_.reserve(nnz);     // uninitialized: every entry is written before it is read
  lu_.reserve(2 * nnz);  // (L_row,i, U_i,row) interleaved, in column i of L
  d_.assign(static_cast<std::size_t>(n_), 0.0);
  yz_.assign(2 * static_cast<std::size_t>(n_), 0.0);  // (column k of A, row k of A) scattered
  pattern_.resize(static_cast<std::size_t>(n_));
  std::fill(flag_.begin(), flag_.end(), -1);
  std::fill(count_.begin(), count_.end(), 0);

  // Numeric (ldl_numeric with two right-hand sides per row: L y = A(:k, k), U^T z = A(k, :k)).
  for (int k = 0; k < n_; ++k) {
    int top = n_;
    flag_[k] = k;
    auto reach = [&](int i) {  // pattern_[top..n) = reach of i, topologically ordered
      int len = 0;
      for (; flag_[i] != k; i = parent_[i]) {
        pattern_[len++] = i;
        flag_[i] = k;
      }
      while (len > 0) pattern_[--top] = pattern_[--len];
    };
    for (int q = c_start_[k]; q < c_start_[k + 1]; ++q) {  // column k of C: A(:k, k)
      const int i = c_index_[q];
      if (i > k) continue;
      yz_[2 * i] += c_value_[q];
      if (i < k) reach(i);
    }
    for (int q = r_start_[k]; q < r_start_[k + 1]; ++q) {  // row k of C: A(k, :k)
      const int i = r_index_[q];
      if (i >= k) continue;
      yz_[2 * i + 1] += r_value_[q];
      reach(i);
    }
    double dk = yz_[2 * k];
    yz_[2 * k] = 0.0;
    for (; top < n_; ++top) {
      const int i = pattern_[top];
      const double yi = yz_[2 * i], zi = yz_[2 * i + 1];
      yz_[2 * i] = 0.0;
      yz_[2 * i + 1] = 0.0;
      const int end = start_[i] + count_[i];
      for (int q = start_[i]; q < end; ++q) {
        double* t = &yz_[2 * static_cast<std::size_t>(row_[q])];
        t[0] -= lu_[2 * q] * yi;
        t[1] -= lu_[2 * q + 1] * zi;
      }
      const double l_ki = zi / d_[i], u_ik = yi / d_[i];
      dk -= l_ki * yi;
      row_[end] = k;
      lu_[2 * end] = l_ki;
      lu_[2 * end + 1] = u_ik;
      ++count_[i];
    }
    if (dk == 0.0 || !std::isfinite(dk)) return false;
    d_[k] = dk;
  }
  return true;
}

/// Overwrites b with A^-1 b, column by column.
void SymmetricPatternLU::solve(UvMatrix& b) {
  w_.resize(static_cast<std::size_t>(n_));
  for (Eigen::Index col = 0; col < b.cols(); ++col) {
    for (int k = 0; k < n_; ++k) w_[k] = b(old_of_new_[k], col);
    for (int j = 0; j < n_; ++j) {
      const double wj = w_[j];
      for (int q = start_[j]; q < start_[j + 1]; ++q) w_[row_[q]] -= lu_[2 * q] * wj;
    }
    for (int j = 0; j < n_; ++j) w_[j] /= d_[j];
    for (int j = n_ - 1; j >= 0; --j) {
      double s = w_[j];
      for (int q = start_[j]; q < start_[j + 1]; ++q) s -= lu_[2 * q + 1] * w_[row_[q]];
      w_[j] = s;
    }
    for (int k = 0; k < n_; ++k) b(old_of_new_[k], col) = w_[k];
  }
}

void SymmetricPatternLU::release() {
  n_ = 0;
  for (auto* v : {&old_of_new_, &new_of_old_, &parent_, &flag_, &count_, &start_, &pattern_,
                  &c_start_, &c_fill_, &c_index_, &r_start_, &r_fill_, &r_index_})
    std::vector<int>().swap(*v);
  for (auto* v : {&c_value_, &r_value_, &d_, &yz_, &w_}) std::vector<double>().swap(*v);
  row_.release();
  lu_.release();
}

}  // namespace diskify::param
