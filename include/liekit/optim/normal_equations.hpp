// The normal equations of a Problem for the sparse solvers (optim/lm_sparse.hpp,
// optim/covariance.hpp): H = J^T J and g = J^T r assembled block by block from the residual
// blocks, H's upper triangle in compressed columns with the block pattern of the variable graph
// (fixed over a solve, so the symbolic factorization is done once).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <unordered_map>
#include <utility>
#include <vector>

#include "evaluator.hpp"
#include "problem.hpp"

namespace liekit::optim::detail {

// The upper triangle of H = J^T J in compressed columns, with the pattern of the variable
// graph, and g = J^T r.  The block of a pair of variables (a, b), offset(a) <= offset(b), has
// its rows contiguous in each of its columns; column_start says where each begins.
class NormalEquations {
 public:
  explicit NormalEquations(const Evaluator& e) : n_(e.tangent_dim()) {
    const Slots slots = free_slots(e);
    const std::vector<std::vector<int>> rows = row_pattern(e.problem(), slots);
    build_columns(e, slots, rows);
    index_pairs(e, slots, rows);
    index_diagonal();
    index_blocks(e.problem(), slots);
  }

  int size() const { return n_; }
  int nonzeros() const { return col_ptr_.back(); }
  const std::vector<int>& col_ptr() const { return col_ptr_; }
  const std::vector<int>& row_idx() const { return row_idx_; }
  const std::vector<double>& values() const { return values_; }
  const std::vector<int>& diagonal_positions() const { return diagonal_; }
  const Eigen::VectorXd& gradient() const { return g_; }

  // H and g at x, and r; false when a block fails.  Non-finite values are the caller's test.
  // With threads > 1 the blocks are evaluated and summed on that many threads (each into its
  // own copy of H and g, added up after): the same sums in another order, so equal to rounding.
  bool assemble(Evaluator& e, const Eigen::VectorXd& x, Eigen::VectorXd& r, int threads = 1) {
    threads = std::clamp(threads, 1, std::max(e.problem().num_residual_blocks(), 1));
    if (threads == 1) {
      std::fill(values_.begin(), values_.end(), 0.0);
      g_.setZero(n_);
      return e.evaluate(
          x, r, [&](int k, const double* const* J) { add_block(e, k, J, r, values_.data(), g_); });
    }
    partial_values_.resize(static_cast<std::size_t>(threads));
    partial_g_.resize(static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t) {
      partial_values_[static_cast<std::size_t>(t)].assign(values_.size(), 0.0);
      partial_g_[static_cast<std::size_t>(t)].setZero(n_);
    }
    const bool ok = e.evaluate_parallel(x, r, threads, [&](int t, int k, const double* const* J) {
      const std::size_t u = static_cast<std::size_t>(t);
      add_block(e, k, J, r, partial_values_[u].data(), partial_g_[u]);
    });
    std::swap(values_, partial_values_[0]);
    std::swap(g_, partial_g_[0]);
    for (int t = 1; t < threads; ++t) {
      const std::vector<double>& v = partial_values_[static_cast<std::size_t>(t)];
      for (std::size_t q = 0; q < values_.size(); ++q) values_[q] += v[q];
      g_ += partial_g_[static_cast<std::size_t>(t)];
    }
    return ok;
  }

  // Exchanges H's values and g with the caller's (same sizes): a solver keeps the system at its
  // last point this way while it assembles another, with no copy.
  void swap(std::vector<double>& values, Eigen::VectorXd& g) {
    values_.swap(values);
    g_.swap(g);
  }

  // x^T H x from the stored upper triangle.
  double quadratic_form(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    double sum = 0.0;
    for (int c = 0; c < n_; ++c) {
      double column = 0.0;  // the rows above the diagonal count twice
      const int end = col_ptr_[static_cast<std::size_t>(c) + 1];
      for (int q = col_ptr_[static_cast<std::size_t>(c)]; q < end; ++q) {
        const int i = row_idx_[static_cast<std::size_t>(q)];
        const double h = values_[static_cast<std::size_t>(q)];
        column += (i == c ? h : 2.0 * h) * x(i);
      }
      sum += column * x(c);
    }
    return sum;
  }

 private:
  struct Pair {
    int row_offset, col_offset, rows, cols;
    std::vector<int> column_start;
  };
  struct BlockPair {
    int i, j, pair;  // variable positions in the block, index into pairs_
  };
  static long long key(int a, int b) {
    return (static_cast<long long>(a) << 32) | static_cast<unsigned>(b);
  }
  // J^T J and J^T r of block k (Jacobians J, residuals at its rows of r) added into H and g.
  void add_block(const Evaluator& e, int k, const double* const* J, const Eigen::VectorXd& r,
                 double* H, Eigen::VectorXd& g) const {
    const Problem& p = e.problem();
    const Problem::Block& b = p.block(k);
    const int m = b.function->num_residuals();
    const double* rk = r.data() + e.row_offset(k);
    for (std::size_t i = 0; i < b.variables.size(); ++i) {
      if (J[i] == nullptr) continue;
      const int v = b.variables[i], d = p.variable(v).tangent_size;
      g.segment(e.tangent_offset(v), d).noalias() +=
          block(J[i], m, d).transpose() * Eigen::Map<const Eigen::VectorXd>(rk, m);
    }
    for (const BlockPair& bp : block_pairs_[static_cast<std::size_t>(k)]) {
      const Pair& pair = pairs_[static_cast<std::size_t>(bp.pair)];
      // The blocks of pose graphs get fixed-size products (SE3: 6 x 6 from 6 rows, SE2: 3 x 3),
      // which the compiler unrolls and vectorizes; any other shape the dynamic one.
      if (m == 6 && pair.rows == 6 && pair.cols == 6) {
        add_pair<6, 6, 6>(J[bp.i], J[bp.j], m, pair, bp.i == bp.j, H);
      } else if (m == 3 && pair.rows == 3 && pair.cols == 3) {
        add_pair<3, 3, 3>(J[bp.i], J[bp.j], m, pair, bp.i == bp.j, H);
      } else {
        add_pair<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>(J[bp.i], J[bp.j], m, pair,
                                                                 bp.i == bp.j, H);
      }
    }
  }

  // Ja^T Jb (Ja, Jb row-major M x R and M x C) added into the pair's block of H; of a diagonal
  // block only the upper triangle, which is all H stores.
  template <int M, int R, int C>
  static void add_pair(const double* a, const double* b, int m, const Pair& pair, bool diagonal,
                       double* H) {
    const Eigen::Map<const JacobianBlock<M, R>> Ja(a, m, pair.rows);
    const Eigen::Map<const JacobianBlock<M, C>> Jb(b, m, pair.cols);
    if constexpr (R == Eigen::Dynamic) {
      // entry by entry: a dynamic product would allocate for every pair of every block
      scatter(pair, diagonal, H, [&](int q, int c) { return Ja.col(q).dot(Jb.col(c)); });
    } else {
      const Eigen::Matrix<double, R, C> P = Ja.transpose().lazyProduct(Jb);
      scatter(pair, diagonal, H, [&](int q, int c) { return P(q, c); });
    }
  }
  template <class Entry>
  static void scatter(const Pair& pair, bool diagonal, double* H, Entry&& entry) {
    for (int c = 0; c < pair.cols; ++c) {
      double* col = H + pair.column_start[static_cast<std::size_t>(c)];
      const int len = diagonal ? c + 1 : pair.rows;
      for (int q = 0; q < len; ++q) col[q] += entry(q, c);
    }
  }

  static Eigen::Map<const JacobianBlock<Eigen::Dynamic, Eigen::Dynamic>> block(const double* d,
                                                                               int m, int n) {
    return Eigen::Map<const JacobianBlock<Eigen::Dynamic, Eigen::Dynamic>>(d, m, n);
  }

  // The free variables in order of tangent offset (the order of addition), and each variable's
  // position in that list (-1: constant).
  struct Slots {
    std::vector<int> free, slot;
    int of(int variable) const { return slot[static_cast<std::size_t>(variable)]; }
  };

  static Slots free_slots(const Evaluator& e) {
    const Problem& p = e.problem();
    Slots s;
    for (int v = 0; v < p.num_variables(); ++v) {
      if (e.tangent_offset(v) >= 0) s.free.push_back(v);
    }
    s.slot.assign(static_cast<std::size_t>(p.num_variables()), -1);
    for (std::size_t k = 0; k < s.free.size(); ++k) {
      s.slot[static_cast<std::size_t>(s.free[k])] = static_cast<int>(k);
    }
    return s;
  }

  // For each free variable (by slot), the slots of the variables that share a block with it and
  // come no later (the upper triangle: offset(row) <= offset(col)), sorted.
  static std::vector<std::vector<int>> row_pattern(const Problem& p, const Slots& s) {
    std::vector<std::vector<int>> rows(s.free.size());
    for (std::size_t k = 0; k < s.free.size(); ++k) rows[k].push_back(static_cast<int>(k));
    for (int k = 0; k < p.num_residual_blocks(); ++k) {
      for (const int a : p.block(k).variables) {
        for (const int b : p.block(k).variables) {
          const int sa = s.of(a), sb = s.of(b);
          if (sa >= 0 && sb >= 0 && sa < sb) rows[static_cast<std::size_t>(sb)].push_back(sa);
        }
      }
    }
    for (auto& r : rows) {
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
    }
    return rows;
  }

  // The compressed columns of the pattern; a diagonal block keeps its upper triangle.
  void build_columns(const Evaluator& e, const Slots& s,
                     const std::vector<std::vector<int>>& rows) {
    const Problem& p = e.problem();
    col_ptr_.assign(static_cast<std::size_t>(n_) + 1, 0);
    int nnz = 0;
    for (std::size_t sb = 0; sb < s.free.size(); ++sb) {
      const int vb = s.free[sb], ob = e.tangent_offset(vb), db = p.variable(vb).tangent_size;
      for (int c = 0; c < db; ++c) {
        col_ptr_[static_cast<std::size_t>(ob + c)] = nnz;
        for (const int sa : rows[sb]) {
          const int va = s.free[static_cast<std::size_t>(sa)], oa = e.tangent_offset(va);
          const int len = (sa == static_cast<int>(sb)) ? c + 1 : p.variable(va).tangent_size;
          for (int i = 0; i < len; ++i) row_idx_.push_back(oa + i);
          nnz += len;
        }
      }
    }
    col_ptr_[static_cast<std::size_t>(n_)] = nnz;
    values_.assign(static_cast<std::size_t>(nnz), 0.0);
  }

  // Where each column of each pair's block starts, found by scanning the pattern once.
  void index_pairs(const Evaluator& e, const Slots& s, const std::vector<std::vector<int>>& rows) {
    const Problem& p = e.problem();
    for (std::size_t sb = 0; sb < s.free.size(); ++sb) {
      const int vb = s.free[sb], ob = e.tangent_offset(vb), db = p.variable(vb).tangent_size;
      for (const int sa : rows[sb]) {
        const int va = s.free[static_cast<std::size_t>(sa)];
        Pair pair{e.tangent_offset(va), ob, p.variable(va).tangent_size, db, {}};
        for (int c = 0; c < db; ++c) {
          int q = col_ptr_[static_cast<std::size_t>(ob + c)];
          while (row_idx_[static_cast<std::size_t>(q)] != pair.row_offset) ++q;
          pair.column_start.push_back(q);
        }
        pair_index_.emplace(key(sa, static_cast<int>(sb)), static_cast<int>(pairs_.size()));
        pairs_.push_back(std::move(pair));
      }
    }
  }

  // The diagonal entry of each column is its last.
  void index_diagonal() {
    diagonal_.resize(static_cast<std::size_t>(n_));
    for (int c = 0; c < n_; ++c) {
      diagonal_[static_cast<std::size_t>(c)] = col_ptr_[static_cast<std::size_t>(c) + 1] - 1;
    }
  }

  // The pairs each residual block touches, in the order of its variables.
  void index_blocks(const Problem& p, const Slots& s) {
    block_pairs_.resize(static_cast<std::size_t>(p.num_residual_blocks()));
    for (int k = 0; k < p.num_residual_blocks(); ++k) {
      const auto& vars = p.block(k).variables;
      auto& bp = block_pairs_[static_cast<std::size_t>(k)];
      for (std::size_t i = 0; i < vars.size(); ++i) {
        for (std::size_t j = 0; j < vars.size(); ++j) {
          const int si = s.of(vars[i]), sj = s.of(vars[j]);
          if (si < 0 || sj < 0 || si > sj) continue;
          bp.push_back({static_cast<int>(i), static_cast<int>(j), pair_index_.at(key(si, sj))});
        }
      }
    }
  }

  int n_ = 0;
  std::vector<int> col_ptr_, row_idx_, diagonal_;
  std::vector<double> values_;
  std::vector<Pair> pairs_;
  std::unordered_map<long long, int> pair_index_;
  std::vector<std::vector<BlockPair>> block_pairs_;
  Eigen::VectorXd g_;
  std::vector<std::vector<double>> partial_values_;  // per thread, when assembled on several
  std::vector<Eigen::VectorXd> partial_g_;
};

}  // namespace liekit::optim::detail
