#pragma once
// FrameMailbox: hands clouds from a grabber's callback thread to the pipeline's thread
// without ever blocking the grabber. It holds at most one cloud: a new one replaces an
// unprocessed one (the pipeline always works on the newest frame), and the replaced one
// counts as dropped.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <chrono>
#include <condition_variable>
#include <mutex>

namespace predmap_apps {

class FrameMailbox {
public:
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  /// From the grabber's thread: never waits for the consumer.
  void post(const Cloud::ConstPtr& cloud) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (pending_) ++dropped_;
      pending_ = cloud;
      posted_ = std::chrono::steady_clock::now();
      ++received_;
    }
    ready_.notify_one();
  }
  /// From the pipeline's thread: the newest cloud, or nullptr after the timeout or close();
  /// posted is when it was posted (for latency).
  Cloud::ConstPtr take(std::chrono::milliseconds timeout,
                       std::chrono::steady_clock::time_point& posted) {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait_for(lock, timeout, [&] { return pending_ || closed_; });
    posted = posted_;
    Cloud::ConstPtr c = std::move(pending_);
    pending_.reset();
    return c;
  }
  void close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
  }
  long dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }
  long received() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }

private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  Cloud::ConstPtr pending_;
  std::chrono::steady_clock::time_point posted_;
  long dropped_ = 0, received_ = 0;
  bool closed_ = false;
};

}  // namespace predmap_apps
