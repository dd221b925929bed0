#include <predmap/common/error.h>
#include <predmap/tracking/assignment.h>

#include <gtest/gtest.h>

#include <functional>
#include <random>

using namespace predmap;

namespace {

// Every partial matching, by recursion over the rows: the exact optimum.
double bruteForce(const Eigen::MatrixXd& c, double lambda) {
  const int rows = static_cast<int>(c.rows()), cols = static_cast<int>(c.cols());
  std::vector<char> used(cols, 0);
  std::function<double(int)> best = [&](int i) -> double {
    if (i == rows) {
      int free_cols = 0;
      for (char u : used) free_cols += !u;
      return lambda * free_cols;
    }
    double b = lambda + best(i + 1);  // row i unassigned
    for (int j = 0; j < cols; ++j)
      if (!used[j]) {
        used[j] = 1;
        b = std::min(b, c(i, j) + best(i + 1));
        used[j] = 0;
      }
    return b;
  };
  return best(0);
}

TEST(Assignment, ExactlyOptimalAgainstBruteForce) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Assignment solver;
  AssignmentResult r;
  for (int trial = 0; trial < 2000; ++trial) {
    const int rows = 1 + trial % 6, cols = 1 + (trial / 6) % 6;
    Eigen::MatrixXd c(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) c(i, j) = u(rng) * 2.0;
    const double lambda = 0.2 + 0.8 * u(rng);
    solver.solve(c, lambda, r);
    ASSERT_NEAR(r.cost, bruteForce(c, lambda), 1e-9) << rows << "x" << cols << " trial " << trial;
    // The result is a consistent matching whose cost is the reported one.
    double check = 0.0;
    int assigned = 0;
    for (int i = 0; i < rows; ++i)
      if (r.row_to_col[i] >= 0) {
        ASSERT_EQ(r.col_to_row[r.row_to_col[i]], i);
        check += c(i, r.row_to_col[i]);
        ++assigned;
      }
    ASSERT_NEAR(check + lambda * (rows + cols - 2 * assigned), r.cost, 1e-9);
  }
}

TEST(Assignment, AppearingAndDisappearingObjects) {
  // Two previous objects, three current: current 2 is new, and current 1 is too far from
  // previous 1 to be the same.
  Eigen::MatrixXd c(3, 2);
  c << 0.1, 5.0, 5.0, 3.0, 5.0, 5.0;
  Assignment solver;
  AssignmentResult r;
  solver.solve(c, 1.0, r);
  EXPECT_EQ(r.row_to_col, (std::vector<int>{0, -1, -1}));
  EXPECT_EQ(r.col_to_row, (std::vector<int>{0, -1}));
  EXPECT_NEAR(r.cost, 0.1 + 3 * 1.0, 1e-12);  // rows 1, 2 and column 1 unassigned
}

TEST(Assignment, EmptySidesAndBadInput) {
  Assignment solver;
  AssignmentResult r;
  solver.solve(Eigen::MatrixXd(0, 3), 0.5, r);
  EXPECT_EQ(r.col_to_row, (std::vector<int>{-1, -1, -1}));
  EXPECT_NEAR(r.cost, 1.5, 1e-12);
  solver.solve(Eigen::MatrixXd(2, 0), 0.5, r);
  EXPECT_EQ(r.row_to_col, (std::vector<int>{-1, -1}));
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(2, 2);
  bad(1, 1) = std::nan("");
  EXPECT_THROW(solver.solve(bad, 1.0, r), Error);
  EXPECT_THROW(solver.solve(Eigen::MatrixXd::Zero(2, 2), -1.0, r), Error);
  EXPECT_THROW(solver.solve(Eigen::MatrixXd::Zero(2, 2), INFINITY, r), Error);
}

TEST(Assignment, LargeIdentityLikeProblem) {
  // 200 objects that moved a little: the solver must find the identity.
  const int n = 200;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::vector<Eigen::Vector2d> p(n);
  for (auto& x : p) x = Eigen::Vector2d(u(rng), u(rng));
  Eigen::MatrixXd c(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) c(i, j) = (p[i] + Eigen::Vector2d(0.01, 0.0) - p[j]).squaredNorm();
  Assignment solver;
  AssignmentResult r;
  solver.solve(c, 0.05, r);
  for (int i = 0; i < n; ++i) EXPECT_EQ(r.row_to_col[i], i);
}

}  // namespace
