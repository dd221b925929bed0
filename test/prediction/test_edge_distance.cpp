// EdgeDistance: edge cells of a label layer and the capped distance transform, against a
// brute-force reference.
#include <predmap/common/error.h>
#include <predmap/prediction/edge_distance.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace predmap;

TEST(EdgeDistance, EdgesMarkBothSidesOfABoundary) {
  const GridGeometry g(Position(0.f, 0.f), 0.1f, 4, 5);
  LabelGrid labels(g, 1);
  labels(1, 2) = 2;
  MaskGrid e;
  EdgeDistance::edges(labels, e);
  // The cell itself and its four neighbours.
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 5; ++c) {
      const bool expected = (r == 1 && c == 2) || (std::abs(r - 1) + std::abs(c - 2) == 1);
      EXPECT_EQ(e(r, c), expected ? 1 : 0) << r << "," << c;
    }
}

TEST(EdgeDistance, CappedTransformMatchesBruteForce) {
  std::mt19937 rng(3);
  std::bernoulli_distribution seed(0.01);
  const int rows = 37, cols = 53;
  std::vector<std::uint8_t> seeds(rows * cols);
  for (auto& s : seeds) s = seed(rng);
  EdgeDistance edt;
  for (const int cap : {0, 1, 4, 9, 60}) {
    std::vector<float> out(rows * cols);
    edt.compute(seeds.data(), rows, cols, cap, out.data());
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        float best = static_cast<float>(cap);
        for (int rr = 0; rr < rows; ++rr)
          for (int cc = 0; cc < cols; ++cc)
            if (seeds[rr * cols + cc])
              best = std::min(best,
                              std::hypot(static_cast<float>(rr - r), static_cast<float>(cc - c)));
        ASSERT_NEAR(out[r * cols + c], best, 1e-5f) << "cap " << cap << " at " << r << "," << c;
      }
  }
}

TEST(EdgeDistance, NoSeedsGivesTheCapEverywhere) {
  std::vector<std::uint8_t> seeds(12, 0);
  std::vector<float> out(12);
  EdgeDistance().compute(seeds.data(), 3, 4, 5, out.data());
  for (float d : out) EXPECT_EQ(d, 5.f);
}

TEST(EdgeDistance, MetresCappedAtTheRadius) {
  const GridGeometry g(Position(0.f, 0.f), 0.02f, 20, 40);
  LabelGrid labels(g, 1);
  for (int r = 0; r < 20; ++r)
    for (int c = 20; c < 40; ++c) labels(r, c) = 2;  // a vertical boundary between cols 19 and 20
  DistanceGrid d;
  EdgeDistance().compute(labels, 0.1f, d);
  EXPECT_FLOAT_EQ(d(5, 19), 0.f);
  EXPECT_FLOAT_EQ(d(5, 20), 0.f);
  EXPECT_NEAR(d(5, 16), 0.06f, 1e-6f);
  EXPECT_NEAR(d(5, 23), 0.06f, 1e-6f);
  EXPECT_FLOAT_EQ(d(5, 0), 0.1f);
  EXPECT_THROW(EdgeDistance().compute(labels, -1.f, d), Error);
  EXPECT_THROW(EdgeDistance().compute(labels, NAN, d), Error);
}
