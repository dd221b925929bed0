#include <predmap/common/error.h>
#include <predmap/filters/grid_cloud.h>

#include <cmath>

namespace predmap {

void toPointCloud(const HeightGrid& grid, pcl::PointCloud<pcl::PointXYZ>& cloud) {
  const GridGeometry& g = grid.geometry();
  cloud.resize(static_cast<std::size_t>(g.cols()), static_cast<std::size_t>(g.rows()));
  cloud.is_dense = false;
  for (int r = 0; r < g.rows(); ++r) {
    const float* h = grid.row(r);
    const float y = g.cellCentre(Index(r, 0)).y();
    for (int c = 0; c < g.cols(); ++c) {
      pcl::PointXYZ& p = cloud[static_cast<std::size_t>(r) * cloud.width + c];
      p.x = g.cellCentre(Index(r, c)).x();
      p.y = y;
      p.z = h[c];
    }
  }
}

HeightGrid fromPointCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                          const GridGeometry& geometry) {
  if (cloud.height != static_cast<std::uint32_t>(geometry.rows()) ||
      cloud.width != static_cast<std::uint32_t>(geometry.cols()))
    throw Error("fromPointCloud: cloud is " + std::to_string(cloud.width) + " x " +
                std::to_string(cloud.height) + " (width x height) but the geometry has " +
                std::to_string(geometry.cols()) + " cols x " + std::to_string(geometry.rows()) +
                " rows");
  HeightGrid grid(geometry);
  for (int r = 0; r < geometry.rows(); ++r) {
    float* h = grid.row(r);
    for (int c = 0; c < geometry.cols(); ++c) {
      const float z = cloud[static_cast<std::size_t>(r) * cloud.width + c].z;
      h[c] = std::isfinite(z) ? z : HeightGrid::kUnknown;
    }
  }
  return grid;
}

namespace {
// The resolution implied by the spacing of the first two cell centres along a row or column.
float inferResolution(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  if (cloud.width > 1) return cloud[1].x - cloud[0].x;
  return cloud[cloud.width].y - cloud[0].y;
}
}  // namespace

HeightGrid fromPointCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  if (cloud.empty() || static_cast<std::size_t>(cloud.width) * cloud.height != cloud.size())
    throw Error("fromPointCloud: cloud is not an organized grid cloud (width = " +
                std::to_string(cloud.width) + ", height = " + std::to_string(cloud.height) + ")");
  if (cloud.size() == 1)
    throw Error("fromPointCloud: a 1 x 1 cloud does not define a resolution; pass a GridGeometry");
  const float res = inferResolution(cloud);
  if (!(res > 0.f) || !std::isfinite(res))
    throw Error("fromPointCloud: cell spacing = " + std::to_string(res) +
                " is not a positive resolution; is this a grid cloud?");
  const pcl::PointXYZ& first = cloud[0];
  const GridGeometry g(Position(first.x - 0.5f * res, first.y - 0.5f * res), res,
                       static_cast<int>(cloud.height), static_cast<int>(cloud.width));
  // Every point must sit on its cell centre; anything else is not a grid cloud.
  const float tol = 1e-3f * res + 1e-5f * g.length().maxCoeff();
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const Position expect = g.cellCentre(Index(r, c));
      const pcl::PointXYZ& p = cloud[static_cast<std::size_t>(r) * cloud.width + c];
      if (!(std::abs(p.x - expect.x()) <= tol && std::abs(p.y - expect.y()) <= tol))
        throw Error("fromPointCloud: point (row " + std::to_string(r) + ", col " +
                    std::to_string(c) + ") is not at a cell centre of a regular grid");
    }
  return fromPointCloud(cloud, g);
}

}  // namespace predmap
