#include <predmap/grid/grid_layer.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace predmap;

TEST(GridLayer, HeightGridStartsUnknownAndIsRowMajor) {
  const GridGeometry g(Position(0, 0), 0.1f, 3, 4);
  HeightGrid h(g);
  EXPECT_EQ(h.countKnown(), 0u);
  EXPECT_TRUE(std::isnan(h(2, 3)));
  h(1, 2) = 5.f;
  EXPECT_EQ(h.data().data()[1 * 4 + 2], 5.f);
  EXPECT_EQ(h.row(1)[2], 5.f);
  EXPECT_EQ(h(Index(1, 2)), 5.f);
  EXPECT_EQ(h.countKnown(), 1u);
}

TEST(GridLayer, WholeLayerEigenExpressions) {
  const GridGeometry g(Position(0, 0), 0.1f, 2, 2);
  HeightGrid h(g);
  h.data() << 1.f, -2.f, HeightGrid::kUnknown, 4.f;
  h.data() = h.data().isFinite().select(h.data().max(0.f), h.data());
  EXPECT_EQ(h(0, 0), 1.f);
  EXPECT_EQ(h(0, 1), 0.f);
  EXPECT_TRUE(std::isnan(h(1, 0)));
  LabelGrid labels(g, 7u);
  EXPECT_EQ(labels.data().sum(), 28u);
  ClassGrid classes(g, CellClass::Planar);
  EXPECT_EQ(classes(1, 1), CellClass::Planar);
}

TEST(GridLayer, ResetChangesGeometryAndFills) {
  HeightGrid h(GridGeometry(Position(0, 0), 0.1f, 2, 2));
  const GridGeometry g2(Position(1, 1), 0.2f, 5, 3);
  h.reset(g2, 1.5f);
  EXPECT_EQ(h.geometry(), g2);
  EXPECT_EQ(h.rows(), 5);
  EXPECT_EQ(h.cols(), 3);
  EXPECT_TRUE((h.data() == 1.5f).all());
  NormalGrid n(g2);
  EXPECT_EQ(n.geometry(), g2);
  EXPECT_TRUE(n.nz.data().isNaN().all());
}

TEST(GridLayer, AnyKnownFindsOneFiniteCellAnywhereAndNoInfinity) {
  EXPECT_FALSE(HeightGrid().anyKnown());               // no cells
  const GridGeometry g(Position(0, 0), 0.1f, 13, 11);  // 143 cells: two blocks and a part
  for (int i = 0; i < 143; ++i) {
    HeightGrid h(g);
    EXPECT_FALSE(h.anyKnown());
    h.data().data()[i] = std::numeric_limits<float>::infinity();
    EXPECT_FALSE(h.anyKnown()) << "an infinite height is not known (cell " << i << ")";
    h.data().data()[i] = -0.5f;
    EXPECT_TRUE(h.anyKnown()) << "cell " << i;
    EXPECT_EQ(h.anyKnown(), h.countKnown() > 0);
  }
}
