#include <predmap/common/error.h>
#include <predmap/pipeline/impl/pipeline.hpp>
#include <predmap/pipeline/pipeline.h>

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#include <chrono>
#include <sstream>

namespace predmap {

Pipeline::Pipeline(const PipelineConfig& config) : config_(config) {
  if (config.grid.size() == 0) throw Error("Pipeline: config.grid has no cells");
  if (!(config.min_height < config.max_height))
    throw Error("Pipeline: config.min_height must be below config.max_height");
  segmentation_.setParameters(config.segmentation);
  detection_.setParameters(config.detection);
  tracker_ = ObjectTracker(config.tracker, config.motion);
  builder_.setParameters(config.prediction);
  holes_.setParameters(config.hole_filling);
  PredictionMapBuilder::checkGrid(config.prediction, config.grid);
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
  if (raw.geometry() != config_.grid)
    throw Error("Pipeline::update: the grid's geometry is not the configured one");
  checkStamp(stamp);
  if (&raw != &raw_) raw_ = raw;
  return runFromRaw(stamp, 0.0);
}

PredictionMapSet::ConstPtr Pipeline::runFromRaw(double stamp, double projection_ms) {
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
  times_.median = lap();
  const HeightGrid* raster = nullptr;
  if (map_ && config_.shadow_filling) {
    raster = &map_->heightRaster(config_.grid, config_.min_height, config_.max_height);
    shadow_.fill(filtered_, *raster, filled_);
  } else {
    filled_.reset(config_.grid, 0);
  }
  times_.shadow_filling = lap();
  holes_.fill(filtered_);
  times_.hole_filling = lap();
  normals_.compute(filtered_, n_);
  times_.normals = lap();
  segmentation_.segment(filtered_, n_, seg_);
  times_.segmentation = lap();
  detection_.detect(filtered_, seg_, stamp, objects_);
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
  times_.total = times_.projection + times_.median + times_.shadow_filling + times_.hole_filling + times_.normals +
                 times_.segmentation + times_.detection + times_.tracking + times_.prediction;
  return snapshot;
}

PredictionMapSet::ConstPtr Pipeline::latest() const {
  std::lock_guard<std::mutex> lock(latest_mutex_);
  return latest_;
}

void Pipeline::reset() {
  tracker_.reset();
  last_stamp_ = -std::numeric_limits<double>::infinity();
  std::lock_guard<std::mutex> lock(latest_mutex_);
  latest_.reset();
}

}  // namespace predmap

#ifndef PCL_NO_PRECOMPILE
#define PCL_INSTANTIATE_PipelineUpdate(T)                                                      \
  template predmap::PredictionMapSet::ConstPtr predmap::Pipeline::update<T>(                   \
      const typename pcl::PointCloud<T>::ConstPtr&, const Eigen::Isometry3f&, double);
PCL_INSTANTIATE(PipelineUpdate, PCL_XYZ_POINT_TYPES)
#endif
