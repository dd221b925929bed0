#include <predmap/common/error.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/pipeline/impl/pipeline.hpp>

#include <pcl/point_types.h>
#include <pcl/impl/instantiate.hpp>

#include <chrono>
#include <cmath>
#include <sstream>

namespace predmap {

namespace {
void checkDepthSmoothing(float noise) {
  if (!(noise >= 0.f && noise <= 1.f))
    detail::throwInvalid("Pipeline", "config.depth_smoothing", noise,
                         "must be in [0, 1] (sigma = depth_smoothing z^2)");
}
}  // namespace

Pipeline::Pipeline(const PipelineConfig& config) : config_(config), grid_(config.grid) {
  if (config.grid.size() == 0) throw Error("Pipeline: config.grid has no cells");
  const GridFollowing& f = config.follow;
  if (!(std::abs(f.ahead) <= 1e3f))
    detail::throwInvalid("Pipeline", "config.follow.ahead", f.ahead, "must be within +-1000 m");
  if (!(f.margin >= 0.f && f.margin <= 1e3f))
    detail::throwInvalid("Pipeline", "config.follow.margin", f.margin, "must be in [0, 1000] m");
  if (config.view_edge_pixels < 0 || config.view_edge_pixels > 1000)
    detail::throwInvalid("Pipeline", "config.view_edge_pixels", config.view_edge_pixels,
                         "must be in [0, 1000]");
  if (!(config.height_band_min < config.height_band_max))
    throw Error("Pipeline: config.height_band_min must be below config.height_band_max");
  checkDepthSmoothing(config.depth_smoothing);
  segmentation_.setParameters(config.segmentation);
  detection_.setParameters(config.detection);
  splitting_.setParameters(config.splitting);
  tracker_ = ObjectTracker(config.tracker, config.motion);
  builder_.setParameters(config.prediction);
  holes_.setParameters(config.hole_filling);
  PredictionMapBuilder::checkGrid(config.prediction, config.grid);
  const GlobalMapping& m = config.mapping;
  if (m.enabled) {
    if (!voxelsFitCells(m.resolution, config.grid.resolution()))
      detail::throwInvalid("Pipeline", "config.mapping.resolution", m.resolution,
                           "must be within [a quarter of a cell, 10 cells]");
    if (m.every < 1 || m.every > 100000)
      detail::throwInvalid("Pipeline", "config.mapping.every", m.every, "must be in [1, 100000]");
    if (!(m.exclude_margin >= 0.f && m.exclude_margin <= 1.f))
      detail::throwInvalid("Pipeline", "config.mapping.exclude_margin", m.exclude_margin,
                           "must be in [0, 1] m");
    if (!(m.confirm_static >= 0.0 && m.confirm_static <= 60.0))
      detail::throwInvalid("Pipeline", "config.mapping.confirm_static", m.confirm_static,
                           "must be in [0, 60] s");
    if (!(m.max_jump > 0.f) || !(m.max_jump_deg > 0.f) || !std::isfinite(m.max_jump) ||
        !std::isfinite(m.max_jump_deg))
      throw Error("Pipeline: config.mapping.max_jump and max_jump_deg must be finite and > 0");
    GlobalMap(m.resolution).setOccupancy(m.occupancy);  // throws for a bad model
  }
}

void Pipeline::setGlobalMap(GlobalMap::Ptr map) {
  if (map) {
    const double cell = config_.grid.resolution();
    if (!voxelsFitCells(map->resolution(), cell)) {
      std::ostringstream s;
      s << "Pipeline::setGlobalMap: the map's voxels (" << map->resolution()
        << " m) do not fit the grid's " << cell << " m cells: they must be within [" << cell / 4
        << ", " << 10 * cell << "] m";
      throw Error(s.str());
    }
  }
  map_ = std::move(map);
}

bool Pipeline::shouldIntegrate(const Eigen::Isometry3f& pose) {
  if (!config_.mapping.enabled) return false;
  const bool due = cloud_frames_++ % static_cast<std::size_t>(config_.mapping.every) == 0;
  bool jumped = false;
  if (has_last_pose_) {
    const Eigen::Isometry3f delta = last_pose_.inverse() * pose;
    const float angle =
        Eigen::AngleAxisf(delta.linear()).angle() * 180.f / static_cast<float>(M_PI);
    jumped = delta.translation().norm() > config_.mapping.max_jump ||
             angle > config_.mapping.max_jump_deg;
  }
  last_pose_ = pose;
  has_last_pose_ = true;
  if (jumped) ++jumped_frames_;
  return due && !jumped;
}

void Pipeline::moveGrid(const Index& by) {
  constexpr int kMaxMove = 1000000;
  if (std::abs(by.row) > kMaxMove || std::abs(by.col) > kMaxMove)
    throw Error("Pipeline::moveGrid: a move of " + std::to_string(by.row) + " x " +
                std::to_string(by.col) + " cells is out of range (at most 10^6 cells)");
  if (by == Index::Zero()) return;
  grid_offset_ = grid_offset_ + by;
  grid_ = config_.grid.moved(grid_offset_);  // from the start: no drift over many moves
  tracker_.moveGrid(by);
  ++grid_moves_;
  grid_moved_ = true;
}

Index Pipeline::moveToward(const Position& centre) const {
  const Position d = centre - grid_.centre();
  if (!(d.norm() > config_.follow.margin)) return Index::Zero();
  const float res = grid_.resolution();
  return Index(static_cast<int>(std::lround(d.y() / res)),
               static_cast<int>(std::lround(d.x() / res)));
}

Index Pipeline::followMove(const Eigen::Isometry3f& sensor_pose) const {
  const Eigen::Vector3f axis = sensor_pose.linear().col(2);
  const Position at = sensor_pose.translation().head<2>();
  if (axis.head<2>().norm() < 1e-3f) return moveToward(at);  // looking straight down
  return moveToward(at + config_.follow.ahead * axis.head<2>().normalized());
}

bool Pipeline::follow(const Position& robot, float heading) {
  if (!robot.allFinite() || !std::isfinite(heading))
    throw Error("Pipeline::follow: the robot pose is not finite");
  const Index by =
      moveToward(robot + config_.follow.ahead * Position(std::cos(heading), std::sin(heading)));
  moveGrid(by);
  return by != Index::Zero();
}

void Pipeline::checkStamp(double stamp) const {
  if (!std::isfinite(stamp) || !(stamp > last_stamp_)) {
    std::ostringstream s;
    s << "Pipeline::update: frame rejected: stamp " << stamp
      << " s is not finite or not after the previous frame's " << last_stamp_ << " s";
    throw Error(s.str());
  }
}

PredictionMapSet::ConstPtr Pipeline::update(const HeightGrid& raw, double stamp) {
  if (raw.geometry() != grid_)
    throw Error("Pipeline::update: the grid's geometry is not the pipeline's (grid())");
  checkStamp(stamp);
  if (&raw != &raw_) raw_ = raw;
  edge_cells_.clear();  // a top view has no image border
  return runFromRaw(stamp, 0.0, nullptr, false);
}

void Pipeline::setDepthSmoothing(float noise) {
  checkDepthSmoothing(noise);
  config_.depth_smoothing = noise;
}

PredictionMapSet::ConstPtr Pipeline::runFromRaw(double stamp, double projection_ms,
                                                const Eigen::Isometry3f* sensor_pose, bool map_it) {
  const Eigen::Isometry3f* integrate_from = map_it ? sensor_pose : nullptr;
  using Clock = std::chrono::steady_clock;
  auto t = Clock::now();
  const auto lap = [&t]() {
    const auto now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - t).count();
    t = now;
    return ms;
  };
  times_ = StageTimes();
  times_.projection = projection_ms;
  if (config_.median_filter)
    median_.filter(raw_, filtered_);
  else
    filtered_ = raw_;
  if (integrate_from) measured_ = filtered_;  // before the fills: only measurements are mapped
  times_.median = lap();
  const HeightGrid* raster = nullptr;
  if (map_ && config_.shadow_filling) {
    raster = &map_->heightRaster(grid_, config_.height_band_min, config_.height_band_max);
    shadow_.fill(filtered_, *raster, filled_);
  } else {
    filled_.reset(grid_, 0);
  }
  times_.shadow_filling = lap();
  holes_.fill(filtered_);
  times_.hole_filling = lap();
  normals_.compute(filtered_, n_);
  times_.normals = lap();
  segmentation_.segment(filtered_, n_, seg_);
  times_.segmentation = lap();
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  if (sensor_pose) origin = sensor_pose->translation();
  detection_.detect(filtered_, seg_, stamp, objects_, sensor_pose ? &origin : nullptr, &raw_);
  splitting_.split(grid_, tracker_.tracks(), stamp, config_.detection.flat_top_tolerance, objects_);
  flagViewEdge();
  grid_moved_ = false;
  times_.detection = lap();
  tracker_.update(objects_, stamp);
  last_stamp_ = stamp;
  times_.tracking = lap();
  PredictionMapSet& set = pool_.acquire();
  try {
    builder_.build(filtered_, seg_, tracker_.tracks(), raster, stamp, set);
  } catch (...) {
    pool_.abandon();
    throw;
  }
  PredictionMapSet::ConstPtr snapshot = pool_.publish();
  {
    std::lock_guard<std::mutex> lock(latest_mutex_);
    latest_ = snapshot;
  }
  times_.prediction = lap();
  if (integrate_from) {
    integrate(integrate_from->translation());
    times_.mapping = lap();
  }
  times_.total = times_.projection + times_.median + times_.shadow_filling + times_.hole_filling +
                 times_.normals + times_.segmentation + times_.detection + times_.tracking +
                 times_.prediction + times_.mapping;
  return snapshot;
}

void Pipeline::flagViewEdge() {
  for (Object& o : objects_) {
    o.at_view_edge = false;
    o.far_reach = Object::nanReach();
    o.view_moved = false;
  }
  const bool image = !edge_cells_.empty();
  if (image) {
    if (edge_mask_.geometry() != grid_) edge_mask_.reset(grid_, 0);  // all clear between frames
    for (std::size_t k = 0; k < edge_cells_.size(); ++k)
      edge_mask_.data().data()[edge_cells_[k]] |= edge_borders_[k];
  }
  for (Object& o : objects_) describeCut(o, image);
  for (const std::uint32_t e : edge_cells_) edge_mask_.data().data()[e] = 0;
}

void Pipeline::describeCut(Object& o, bool image) const {
  // An object is cut when an edge cell is one of its cells or next to one: the border
  // pixels that hit it may fall in a neighbour of its cells (a cell's height is its
  // highest point's). The cut points out of the view through the borders that cut it (a
  // border's band of pixels may cover much of a far object's top, seen at a grazing angle).
  const GridGeometry& g = grid_;
  const int rows = g.rows(), cols = g.cols();
  const auto borders = [&](int r, int col) {
    std::uint8_t bits = 0;
    for (int rr = std::max(0, r - 1); rr <= std::min(rows - 1, r + 1); ++rr) {
      const std::uint8_t* m = edge_mask_.row(rr);
      for (int cc = std::max(0, col - 1); cc <= std::min(cols - 1, col + 1); ++cc) bits |= m[cc];
    }
    return bits;
  };
  // The grid's border cuts an object with a cell on it, on the sides its bounds (its cells'
  // least and greatest centres) reach.
  const float res = g.resolution();
  const auto cellOf = [res](float at, float origin) {
    return static_cast<int>(std::floor((at - origin) / res));
  };
  const float x0 = g.origin().x(), y0 = g.origin().y();
  std::uint8_t cut = static_cast<std::uint8_t>(
      (cellOf(o.min.x(), x0) <= 0) << kGridMinX | (cellOf(o.max.x(), x0) >= cols - 1) << kGridMaxX |
      (cellOf(o.min.y(), y0) <= 0) << kGridMinY | (cellOf(o.max.y(), y0) >= rows - 1) << kGridMaxY);
  if (image)
    for (const Object::Cell& c : o.cells) cut |= borders(o.cell.row + c.dr, o.cell.col + c.dc);
  if (cut == 0) return;
  o.at_view_edge = true;
  Eigen::Vector2f out = Eigen::Vector2f::Zero();
  for (int b = 0; b < 8; ++b)
    if (cut & (1u << b)) out += border_out_[b];
  o.view_moved = view_moved_ || grid_moved_;
  if (out.norm() < 0.5f) return;  // cut on opposite sides: no one direction
  const Eigen::Vector2f away = -out.normalized();
  constexpr float kCos40 = 0.76604444f;
  const Position base = g.cellCentre(o.cell);
  for (int k = 0; k < Object::kReachDirections; ++k) {
    const Eigen::Vector2f d = Object::reachDirection(k);
    if (d.dot(away) < kCos40) continue;
    float reach = -INFINITY;
    for (const Object::Cell& c : o.cells)
      reach = std::max(reach, d.x() * static_cast<float>(c.dc) + d.y() * static_cast<float>(c.dr));
    o.far_reach[static_cast<std::size_t>(k)] = d.dot(base) + reach * res;
  }
}

bool Pipeline::confirmedStatic(const Track& track) const {
  if (track.model.kind != MotionModel::Kind::Static || track.history.empty()) return false;
  const double span = track.history.back().stamp - track.history.front().stamp;
  return span >= config_.mapping.confirm_static ||
         static_cast<int>(track.history.size()) >= config_.tracker.full_rate_samples;
}

void Pipeline::integrate(const Eigen::Vector3f& sensor_origin) {
  const GlobalMapping& m = config_.mapping;
  if (!map_) {
    map_ = std::make_shared<GlobalMap>(m.resolution);
    map_->setOccupancy(m.occupancy);
  }
  // Leave out every object whose track is not confirmed static, grown by the margin: the
  // cells of a moving object must not become static obstacles.
  const GridGeometry& g = grid_;
  exclude_.reset(g, 0);
  const int grow = static_cast<int>(std::ceil(m.exclude_margin / g.resolution()));
  const std::vector<int>& assigned = tracker_.objectTracks();
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const int t = i < assigned.size() ? assigned[i] : -1;
    if (t >= 0 && confirmedStatic(tracker_.tracks()[static_cast<std::size_t>(t)])) continue;
    const Object& o = objects_[i];
    for (const Object::Cell& c : o.cells) {
      const int r0 = std::max(0, o.cell.row + c.dr - grow),
                r1 = std::min(g.rows() - 1, o.cell.row + c.dr + grow);
      const int c0 = std::max(0, o.cell.col + c.dc - grow),
                c1 = std::min(g.cols() - 1, o.cell.col + c.dc + grow);
      for (int r = r0; r <= r1; ++r)
        std::fill(exclude_.row(r) + c0, exclude_.row(r) + c1 + 1, std::uint8_t{1});
    }
  }
  map_->integrateHeights(measured_, &exclude_, sensor_origin, config_.height_band_min,
                         config_.height_band_max, m.integration);
  ++integrated_frames_;
}

PredictionMapSet::ConstPtr Pipeline::latest() const {
  std::lock_guard<std::mutex> lock(latest_mutex_);
  return latest_;
}

void Pipeline::reset() {
  tracker_.reset();
  grid_ = config_.grid;
  grid_offset_ = Index::Zero();
  cloud_frames_ = 0;
  has_last_pose_ = false;
  has_view_pose_ = view_moved_ = grid_moved_ = false;
  last_stamp_ = -std::numeric_limits<double>::infinity();
  std::lock_guard<std::mutex> lock(latest_mutex_);
  latest_.reset();
}

}  // namespace predmap

#ifndef PCL_NO_PRECOMPILE
#define PCL_INSTANTIATE_PipelineUpdate(T)                                    \
  template predmap::PredictionMapSet::ConstPtr predmap::Pipeline::update<T>( \
      const typename pcl::PointCloud<T>::ConstPtr&, const Eigen::Isometry3f&, double);
PCL_INSTANTIATE(PipelineUpdate, PCL_XYZ_POINT_TYPES)
#endif
