#pragma once
// PcdReplayGrabber: a pcl::Grabber that replays a list of PCD files through predmap's own
// checked loader (predmap::loadPcd), at a fixed rate, once or in a loop. Unlike
// pcl::PCDGrabber, a file that cannot be read (truncated, corrupt header, a FIFO or
// directory named *.pcd) never crashes or stalls the replay: it is skipped with a message
// and counted, or, with stop_on_bad_frame, ends the replay with that error. A looped replay
// keeps the clouds it read (up to kCacheBytes) and replays them from memory on later passes,
// so --rate is the rate even when reading a file takes longer than a frame period.
#include <pcl/io/grabber.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace predmap_apps {

class PcdReplayGrabber : public pcl::Grabber {
public:
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  using Callback = void(const Cloud::ConstPtr&);

  PcdReplayGrabber(std::vector<std::string> files, float rate_hz, bool loop,
                   bool stop_on_bad_frame);
  ~PcdReplayGrabber() override;

  void start() override;
  void stop() override;
  bool isRunning() const override { return running_; }
  std::string getName() const override { return "PcdReplayGrabber"; }
  float getFramesPerSecond() const override { return rate_; }

  long published() const { return published_; }
  long badFrames() const { return bad_; }
  /// True once a replay without loop has gone through every file (or stopped on a bad one).
  bool finished() const { return finished_; }
  /// The error that stopped the replay with stop_on_bad_frame, else empty.
  std::string failure() const;

private:
  void replay();
  bool publishFile(std::size_t index);
  static constexpr std::size_t kCacheBytes = std::size_t{256} << 20;

  std::vector<std::string> files_;
  float rate_;
  bool loop_, stop_on_bad_frame_;
  boost::signals2::signal<Callback>* signal_ = nullptr;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> running_{false}, quit_{false}, finished_{false};
  std::atomic<long> published_{0}, bad_{0};
  std::string failure_;
  std::vector<Cloud::ConstPtr> cache_;  // by file index, for loops; empty entries not cached
  std::size_t cache_bytes_ = 0;
};

}  // namespace predmap_apps
