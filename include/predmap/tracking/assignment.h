#pragma once
/// \file assignment.h
/// \brief Optimal rectangular assignment with empty associations (objects that appear or
/// disappear), for the tracker's frame-to-frame association.

#include <Eigen/Core>

#include <vector>

namespace predmap {

/// The result of Assignment::solve.
struct AssignmentResult {
  std::vector<int> row_to_col;  ///< column of each row, or -1 when the row stays unassigned
  std::vector<int> col_to_row;  ///< row of each column, or -1
  double cost = 0.0;  ///< total, including non_assignment_cost per unassigned row and column
};

/// Minimum-cost assignment of rows (e.g. current objects) to columns (previous objects)
/// where each row and each column may instead stay unassigned at non_assignment_cost.
///
/// This is the padded problem [C, diag(l); diag(l), 0] without building it: a pair with
/// c_ij >= 2 l is never worth more than leaving both unassigned, so costs are clamped at
/// 2 l and a rectangular Hungarian / Jonker-Volgenant shortest augmenting path solver
/// (O(n^2 m), n = min(rows, cols)) assigns every row of the smaller side; clamped pairs
/// are read back as unassigned. Exactly optimal (tested against brute force). Storage is
/// reused between calls.
class Assignment {
public:
  /// Throws predmap::Error for a non-finite cost entry or a non_assignment_cost that is
  /// negative or not finite.
  void solve(const Eigen::MatrixXd& cost, double non_assignment_cost, AssignmentResult& out);

private:
  Eigen::MatrixXd clamped_;  // the costs clamped at 2 lambda, smaller side as rows
  void solveRectangular(const Eigen::MatrixXd& a, bool transposed, AssignmentResult& out);
  std::vector<double> u_, v_, minv_;
  std::vector<int> p_, way_;
  std::vector<char> used_;
};

}  // namespace predmap
