// Products of sparse matrices in compressed rows, their rows spread over the threads: what a multigrid hierarchy
// needs to follow a changed matrix with the interpolations it has (the Galerkin product P^T A P of each level),
// which hypre would do only as part of a whole set-up, on one core.
//
// Each row of a product is summed by one thread in the inputs' order, so the result is the same on any number of
// threads. Columns within a row come out sorted.
//
// Internal to the engine (core/src), header-only so that a test can check it without hypre.
#pragma once
#include <Eigen/SparseCore>
#include <omp.h>

#include <algorithm>
#include <numeric>
#include <vector>

namespace creepdem {

struct CsrRef {  // compressed rows owned by someone else (hypre's, a CsrMatrix's)
  int rows = 0, cols = 0, nnz = 0;
  const int* outer = nullptr;
  const int* inner = nullptr;
  const double* value = nullptr;
  using Map = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor, int>>;
  Map map() const { return Map(rows, cols, nnz, outer, inner, value); }
};

struct CsrMatrix {  // compressed rows, owned
  int rows = 0, cols = 0;
  std::vector<int> outer{0}, inner;
  std::vector<double> value;
  int nonzeros() const { return outer.back(); }
  CsrRef ref() const { return {rows, cols, nonzeros(), outer.data(), inner.data(), value.data()}; }
};

// Sorts entries [start, end) of a row by column, each value kept with its column (the columns are distinct). order
// and sorted are the caller's scratch, reused from row to row.
inline void sort_row(int* inner, double* value, size_t start, size_t end, std::vector<size_t>& order,
                     std::vector<double>& sorted) {
  order.resize(end - start);
  std::iota(order.begin(), order.end(), start);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return inner[a] < inner[b]; });
  sorted.resize(order.size());
  for (size_t e = 0; e < order.size(); ++e) sorted[e] = value[order[e]];
  std::sort(inner + start, inner + end);
  std::copy(sorted.begin(), sorted.end(), value + start);
}

// C = X Y.
inline CsrMatrix multiply(const CsrRef& x, const CsrRef& y) {
  const int x_rows = x.rows, y_cols = y.cols;
  const int *x_outer = x.outer, *x_inner = x.inner, *y_outer = y.outer, *y_inner = y.inner;
  const double *x_value = x.value, *y_value = y.value;
  CsrMatrix c;
  c.rows = x_rows, c.cols = y_cols;
  c.outer.assign(size_t(x_rows) + 1, 0);
  // Pass 1, each row's count: seen[col] is the last row that named col (one array per thread).
#pragma omp parallel
  {
    std::vector<int> seen(size_t(y_cols), -1);
#pragma omp for schedule(dynamic, 256)
    for (int i = 0; i < x_rows; ++i) {
      int count = 0;
      for (int k = x_outer[i]; k < x_outer[i + 1]; ++k)
        for (int m = y_outer[x_inner[k]]; m < y_outer[x_inner[k] + 1]; ++m)
          if (seen[size_t(y_inner[m])] != i) seen[size_t(y_inner[m])] = i, ++count;
      c.outer[size_t(i) + 1] = count;
    }
  }
  std::partial_sum(c.outer.begin(), c.outer.end(), c.outer.begin());
  c.inner.resize(size_t(c.nonzeros()));
  c.value.resize(size_t(c.nonzeros()));
  // Pass 2, the sums: at[col] is where col's sum sits in C's arrays (-1: not in this row yet; cleared after each
  // row through the columns it named).
#pragma omp parallel
  {
    std::vector<int> at(size_t(y_cols), -1);
    std::vector<size_t> order;
    std::vector<double> sorted;
#pragma omp for schedule(dynamic, 256)
    for (int i = 0; i < x_rows; ++i) {
      const int start = c.outer[size_t(i)];
      int end = start;
      for (int k = x_outer[i]; k < x_outer[i + 1]; ++k) {
        const double xk = x_value[k];
        for (int m = y_outer[x_inner[k]]; m < y_outer[x_inner[k] + 1]; ++m) {
          const int col = y_inner[m];
          if (at[size_t(col)] < 0) at[size_t(col)] = end, c.inner[size_t(end)] = col, c.value[size_t(end)] = 0, ++end;
          c.value[size_t(at[size_t(col)])] += xk * y_value[m];
        }
      }
      for (int e = start; e < end; ++e) at[size_t(c.inner[size_t(e)])] = -1;
      sort_row(c.inner.data(), c.value.data(), size_t(start), size_t(end), order, sorted);
    }
  }
  return c;
}

// X^T (a counting sort by column: each row's columns come out in increasing order).
inline CsrMatrix transpose(const CsrRef& x) {
  CsrMatrix t;
  t.rows = x.cols, t.cols = x.rows;
  t.outer.assign(size_t(x.cols) + 1, 0);
  const int nnz = x.outer[x.rows] - x.outer[0];
  for (int k = x.outer[0]; k < x.outer[x.rows]; ++k) ++t.outer[size_t(x.inner[k]) + 1];
  std::partial_sum(t.outer.begin(), t.outer.end(), t.outer.begin());
  t.inner.resize(size_t(nnz)), t.value.resize(size_t(nnz));
  std::vector<int> next(t.outer.begin(), t.outer.end() - 1);
  for (int i = 0; i < x.rows; ++i)
    for (int k = x.outer[i]; k < x.outer[i + 1]; ++k) {
      const int at = next[size_t(x.inner[k])]++;
      t.inner[size_t(at)] = i, t.value[size_t(at)] = x.value[k];
    }
  return t;
}

// The Galerkin product P^T A P (P^T given too: it is kept across products), a coarse row at a time: row I sums
// P_iI A_ik P_kJ over the fine rows i that P^T's row I names, so only those rows of A are read, and A P is never
// stored. (Computing A P first reads every row of A, those that no coarse row needs too, and sorts each of its
// rows: 0.55 s of the two-thread set-up of the full-fidelity K, where hypre's interpolation leaves a third of the
// fine rows out.) Each coarse row is summed by one thread, in the inputs' order; its columns come out sorted.
inline CsrMatrix galerkin_product(const CsrRef& a, const CsrRef& p, const CsrRef& p_transposed) {
  const int coarse = p.cols;
  CsrMatrix c;
  c.rows = c.cols = coarse;
  // Each thread sums its rows into rows of its own (columns in the order first met), copied into c at the end.
  std::vector<std::vector<int>> inner_of;
  std::vector<std::vector<double>> value_of;
  std::vector<int> thread_of(size_t(coarse), 0), start_in_thread(size_t(coarse), 0), length(size_t(coarse), 0);
#pragma omp parallel
  {
#pragma omp single
    inner_of.resize(size_t(omp_get_num_threads())), value_of.resize(size_t(omp_get_num_threads()));
    const int me = omp_get_thread_num();
    std::vector<int>& inner = inner_of[size_t(me)];
    std::vector<double>& value = value_of[size_t(me)];
    std::vector<int> at(size_t(coarse), -1);
    std::vector<size_t> order;
    std::vector<double> sorted;
#pragma omp for schedule(dynamic, 64)
    for (int I = 0; I < coarse; ++I) {
      const size_t start = inner.size();
      for (int t = p_transposed.outer[I]; t < p_transposed.outer[I + 1]; ++t) {
        const int i = p_transposed.inner[t];
        const double w = p_transposed.value[t];
        for (int k = a.outer[i]; k < a.outer[i + 1]; ++k) {
          const int col = a.inner[k];
          const double wa = w * a.value[k];
          for (int m = p.outer[col]; m < p.outer[col + 1]; ++m) {
            const int J = p.inner[m];
            if (at[size_t(J)] < 0) at[size_t(J)] = int(inner.size()), inner.push_back(J), value.push_back(0.0);
            value[size_t(at[size_t(J)])] += wa * p.value[m];
          }
        }
      }
      const size_t end = inner.size();
      for (size_t e = start; e < end; ++e) at[size_t(inner[e])] = -1;
      sort_row(inner.data(), value.data(), start, end, order, sorted);
      thread_of[size_t(I)] = me, start_in_thread[size_t(I)] = int(start), length[size_t(I)] = int(end - start);
    }
  }
  c.outer.assign(size_t(coarse) + 1, 0);
  for (int I = 0; I < coarse; ++I) c.outer[size_t(I) + 1] = c.outer[size_t(I)] + length[size_t(I)];
  c.inner.resize(size_t(c.nonzeros())), c.value.resize(size_t(c.nonzeros()));
#pragma omp parallel for schedule(static)
  for (int I = 0; I < coarse; ++I) {
    const size_t from = size_t(start_in_thread[size_t(I)]), to = size_t(c.outer[size_t(I)]);
    const std::vector<int>& inner = inner_of[size_t(thread_of[size_t(I)])];
    const std::vector<double>& value = value_of[size_t(thread_of[size_t(I)])];
    std::copy(inner.begin() + long(from), inner.begin() + long(from) + length[size_t(I)], c.inner.begin() + long(to));
    std::copy(value.begin() + long(from), value.begin() + long(from) + length[size_t(I)], c.value.begin() + long(to));
  }
  return c;
}

}  // namespace creepdem
