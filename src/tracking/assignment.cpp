#include <predmap/common/error.h>
#include <predmap/tracking/assignment.h>

#include <cmath>
#include <limits>

namespace predmap {

void Assignment::solve(const Eigen::MatrixXd& cost, double non_assignment_cost,
                       AssignmentResult& out) {
  const double lambda = non_assignment_cost;  // the paper's name in the code below
  if (!(lambda >= 0.0) || !std::isfinite(lambda))
    detail::throwInvalid("Assignment::solve", "non_assignment_cost", lambda,
                         "must be finite and >= 0");
  if (!cost.allFinite()) throw Error("Assignment::solve: the cost matrix has non-finite entries");
  const int rows = static_cast<int>(cost.rows()), cols = static_cast<int>(cost.cols());
  out.row_to_col.assign(rows, -1);
  out.col_to_row.assign(cols, -1);
  out.cost = 0.0;
  if (rows == 0 || cols == 0) {
    out.cost = lambda * (rows + cols);
    return;
  }
  // The solver assigns every row of its (rows <= cols) input: give it the smaller side.
  // clamped_ is reused storage (same cell count, same buffer), so a call does not allocate.
  if (rows <= cols) {
    clamped_ = cost.cwiseMin(2.0 * lambda);
    solveRectangular(clamped_, false, out);
  } else {
    clamped_ = cost.transpose().cwiseMin(2.0 * lambda);
    solveRectangular(clamped_, true, out);
  }
  int assigned = 0;
  for (int i = 0; i < rows; ++i) {
    const int j = out.row_to_col[i];
    if (j < 0) continue;
    if (cost(i, j) >= 2.0 * lambda) {  // clamped: cheaper to leave both unassigned
      out.row_to_col[i] = -1;
      out.col_to_row[j] = -1;
      continue;
    }
    out.cost += cost(i, j);
    ++assigned;
  }
  out.cost += lambda * (rows + cols - 2 * assigned);
}

// Shortest augmenting paths with potentials (the Hungarian algorithm in the form of
// Jonker-Volgenant), for n <= m: every row gets a column.
void Assignment::solveRectangular(const Eigen::MatrixXd& a, bool transposed,
                                  AssignmentResult& out) {
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(a.cols());
  const double inf = std::numeric_limits<double>::infinity();
  u_.assign(n + 1, 0.0);
  v_.assign(m + 1, 0.0);
  p_.assign(m + 1, 0);  // p_[j]: row (1-based) assigned to column j; column 0 is virtual
  way_.assign(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p_[0] = i;
    int j0 = 0;
    minv_.assign(m + 1, inf);
    used_.assign(m + 1, 0);
    do {
      used_[j0] = 1;
      const int i0 = p_[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used_[j]) continue;
        const double cur = a(i0 - 1, j - 1) - u_[i0] - v_[j];
        if (cur < minv_[j]) minv_[j] = cur, way_[j] = j0;
        if (minv_[j] < delta) delta = minv_[j], j1 = j;
      }
      for (int j = 0; j <= m; ++j) {
        if (used_[j]) {
          u_[p_[j]] += delta;
          v_[j] -= delta;
        } else {
          minv_[j] -= delta;
        }
      }
      j0 = j1;
    } while (p_[j0] != 0);
    do {
      const int j1 = way_[j0];
      p_[j0] = p_[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= m; ++j) {
    if (p_[j] == 0) continue;
    const int row = p_[j] - 1, col = j - 1;
    if (transposed) {
      out.row_to_col[col] = row;
      out.col_to_row[row] = col;
    } else {
      out.row_to_col[row] = col;
      out.col_to_row[col] = row;
    }
  }
}

}  // namespace predmap
