#pragma once
// Segmentation quality on real recordings (../shared/data/real): level the cloud on its
// dominant plane, project it into a 1 cm grid over its extent, 3x3 median, normals,
// segmentation; then compare with the recording's labels. Shared by the unit test and
// predmap_eval_real.
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/hole_filling.h>
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/io/pcd_file.h>
#include <predmap/mapping/level_pose.h>
#include <predmap/pipeline/pipeline_config.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>

#include <pcl/point_types.h>

#include <algorithm>
#include <map>
#include <string>

namespace predmap_eval {

struct RealSegmentation {
  predmap::GridGeometry grid;
  predmap::HeightGrid heights;
  predmap::SegmentationResult result;
  predmap::LabelGrid truth;    // label of each cell's highest point (mOSD only)
  std::uint32_t dominant = 0;  // the segment holding most of the dominant plane's cells
};

// Levels, projects and segments a cloud. The grid spans the levelled points between
// z = -0.05 and z = 1 m (at most 4 m x 4 m around their centre).
template <typename PointT>
RealSegmentation segmentRecording(const pcl::PointCloud<PointT>& cloud, float res = 0.01f) {
  RealSegmentation out;
  const predmap::LevelPose lp = predmap::estimateLevelPose(cloud, 0.015f);
  Eigen::Vector2f lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const auto& p : cloud) {
    if (!std::isfinite(p.z)) continue;
    const Eigen::Vector3f w = lp.pose * p.getVector3fMap();
    if (w.z() < -0.05f || w.z() > 1.f) continue;
    lo = lo.cwiseMin(w.head<2>());
    hi = hi.cwiseMax(w.head<2>());
  }
  const Eigen::Vector2f centre = 0.5f * (lo + hi);
  const int cols = std::min(400, static_cast<int>((hi.x() - lo.x()) / res) + 2);
  const int rows = std::min(400, static_cast<int>((hi.y() - lo.y()) / res) + 2);
  out.grid = predmap::GridGeometry::centredOn(centre, res, rows, cols);
  auto input = std::make_shared<pcl::PointCloud<PointT>>(cloud);
  predmap::HeightGridProjection<PointT> proj;
  proj.setInputCloud(input);
  proj.setSensorPose(lp.pose);
  proj.setGridGeometry(out.grid);
  proj.setHeightBand(-0.05f, 1.f);
  proj.setDepthSmoothing(predmap::PipelineConfig().depth_smoothing);  // as the Pipeline does
  predmap::HeightGrid raw;
  proj.filter(raw);
  predmap::MedianFilter3x3().filter(raw, out.heights);
  predmap::HoleFilling().fill(out.heights);  // as the Pipeline does
  predmap::NormalGrid n;
  predmap::GridNormals().compute(out.heights, n);
  predmap::PlanarSegmentation().segment(out.heights, n, out.result);
  // The dominant plane's cells: measured heights within 1.5 cm of z = 0.
  std::map<std::uint32_t, int> count;
  for (int i = 0; i < out.heights.data().size(); ++i)
    if (std::abs(out.heights.data().data()[i]) < 0.015f)
      ++count[out.result.labels.data().data()[i]];
  int most = 0;
  for (const auto& [l, k] : count)
    if (l != 0 && k > most) out.dominant = l, most = k;
  return out;
}

struct MosdScore {
  double table_iou = 0;
  bool table_planar = false;
  int objects = 0, separated = 0;
};

// mOSD: labels 1-9 are the table, 20 and up objects (object = label / 10).
inline MosdScore scoreMosd(const std::string& path) {
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  predmap::loadPcd(path, cloud);
  RealSegmentation s = segmentRecording(cloud);
  // Ground truth per cell: the label of its highest point, through the same levelling.
  const predmap::LevelPose lp = predmap::estimateLevelPose(cloud, 0.015f);
  predmap::HeightGrid top(s.grid, -INFINITY);
  s.truth.reset(s.grid, 0u);
  for (const auto& p : cloud) {
    if (!std::isfinite(p.z) || p.label == 0) continue;
    const Eigen::Vector3f w = lp.pose * p.getVector3fMap();
    predmap::Index i;
    if (w.z() < -0.05f || w.z() > 1.f || !s.grid.index(w.head<2>(), i) || w.z() <= top(i)) continue;
    top(i) = w.z();
    s.truth(i) = p.label < 10 ? 1u : p.label / 10;
  }
  // The table segment: the one holding most of the table's cells.
  std::map<std::uint32_t, int> on_table;
  for (int i = 0; i < s.truth.data().size(); ++i)
    if (s.truth.data().data()[i] == 1) ++on_table[s.result.labels.data().data()[i]];
  std::uint32_t table = 0;
  int most = 0;
  for (const auto& [l, k] : on_table)
    if (l != 0 && k > most) table = l, most = k;
  MosdScore score;
  if (table == 0) return score;
  score.table_planar = s.result.segments[table - 1].cls == predmap::CellClass::Planar;
  int inter = 0, uni = 0;
  std::map<std::uint32_t, std::pair<int, int>> objects;  // id -> (cells, cells in table segment)
  for (int i = 0; i < s.truth.data().size(); ++i) {
    const std::uint32_t t = s.truth.data().data()[i], l = s.result.labels.data().data()[i];
    inter += t == 1 && l == table;
    uni += t == 1 || l == table;
    if (t >= 2) {
      ++objects[t].first;
      objects[t].second += l == table;
    }
  }
  score.table_iou = uni ? static_cast<double>(inter) / uni : 0.0;
  for (const auto& [id, c] : objects) {
    if (c.first < 20) continue;  // objects hidden behind others: too few cells to judge
    ++score.objects;
    score.separated += c.second * 10 < c.first;  // under 10% of it merged into the table
  }
  return score;
}

}  // namespace predmap_eval
