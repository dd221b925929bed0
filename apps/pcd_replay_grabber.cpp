#include "pcd_replay_grabber.h"

#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>

#include <chrono>
#include <iostream>

namespace predmap_apps {

PcdReplayGrabber::PcdReplayGrabber(std::vector<std::string> files, float rate_hz, bool loop,
                                   bool stop_on_bad_frame)
    : files_(std::move(files)), rate_(rate_hz), loop_(loop), stop_on_bad_frame_(stop_on_bad_frame) {
  if (files_.empty()) throw predmap::Error("PcdReplayGrabber: no files to replay");
  if (!(rate_hz > 0.f)) throw predmap::Error("PcdReplayGrabber: the rate must be > 0");
  signal_ = createSignal<Callback>();
}

PcdReplayGrabber::~PcdReplayGrabber() {
  stop();
  disconnect_all_slots<Callback>();
}

void PcdReplayGrabber::start() {
  if (running_) return;
  stop();  // joins a finished replay thread
  quit_ = false;
  finished_ = false;
  running_ = true;
  thread_ = std::thread(&PcdReplayGrabber::replay, this);
}

void PcdReplayGrabber::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  running_ = false;
}

std::string PcdReplayGrabber::failure() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failure_;
}

// Loads (or takes from the cache) and publishes one file; false if it was bad (the message
// printed and counted).
bool PcdReplayGrabber::publishFile(std::size_t index) {
  Cloud::ConstPtr cloud = index < cache_.size() ? cache_[index] : nullptr;
  if (!cloud) {
    auto loaded = std::make_shared<Cloud>();
    try {
      predmap::loadPcd(files_[index], *loaded);
    } catch (const predmap::Error& e) {
      ++bad_;
      std::cerr << "predmap_openni_viewer: frame skipped: " << e.what() << "\n";
      if (stop_on_bad_frame_) {
        std::lock_guard<std::mutex> lock(mutex_);
        failure_ = e.what();
      }
      return false;
    }
    const std::size_t bytes = loaded->size() * sizeof(pcl::PointXYZ);
    if (loop_ && cache_bytes_ + bytes <= kCacheBytes) {
      cache_.resize(files_.size());
      cache_[index] = loaded;
      cache_bytes_ += bytes;
    }
    cloud = loaded;
  }
  if (signal_->num_slots() > 0) (*signal_)(cloud);
  ++published_;
  return true;
}

void PcdReplayGrabber::replay() {
  using Clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_));
  auto next = Clock::now();
  do {
    for (std::size_t i = 0; i < files_.size(); ++i) {
      {
        // Waits for the frame's time slot; a stop() wakes it at once.
        std::unique_lock<std::mutex> lock(mutex_);
        if (wake_.wait_until(lock, next, [&] { return quit_.load(); })) return;
      }
      next += period;
      if (!publishFile(i) && stop_on_bad_frame_) {
        finished_ = true;
        running_ = false;
        return;
      }
    }
  } while (loop_ && !quit_);
  finished_ = true;
  running_ = false;
}

}  // namespace predmap_apps
