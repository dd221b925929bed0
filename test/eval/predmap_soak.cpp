// predmap_soak: many Pipeline cycles over a looped PCD sequence with advancing stamps, to
// show that memory stays flat and the cycle time does not drift as the pipeline ages
// (track ids, histories and pools are reused, never grown).
// Usage: predmap_soak PCD_DIR POSES_FILE [CYCLES (default 100000)]
// Prints the resident set size every CYCLES/10 cycles and the cycle time's median and p99
// over the first and the last window (min(10 000, CYCLES/10) cycles); exits 1 if the RSS
// grew by more than 1 MiB after the first window.
#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>
#include <predmap/pipeline/pipeline.h>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

long rssKiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

struct Frame {
  Cloud::Ptr cloud;
  Eigen::Isometry3f pose;
};

std::vector<Frame> loadSequence(const std::string& dir, const std::string& poses_file,
                                double& period) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::ifstream in(poses_file);
  std::vector<Frame> frames;
  std::vector<double> stamps;
  std::string line;
  for (std::size_t i = 0; i < files.size() && std::getline(in, line); ++i) {
    std::istringstream s(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(s >> t >> x >> y >> z >> qx >> qy >> qz >> qw))
      throw predmap::Error("bad line in " + poses_file);
    Frame f{std::make_shared<Cloud>(), Eigen::Isometry3f::Identity()};
    predmap::loadPcd(files[i].string(), *f.cloud);
    f.pose.translation() = Eigen::Vector3f(x, y, z);
    f.pose.linear() = Eigen::Quaternionf(qw, qx, qy, qz).normalized().toRotationMatrix();
    frames.push_back(f);
    stamps.push_back(t);
  }
  if (frames.size() < 2) throw predmap::Error("need at least two frames with poses in " + dir);
  period = (stamps.back() - stamps.front()) / (stamps.size() - 1);
  return frames;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: " << argv[0] << " PCD_DIR POSES_FILE [CYCLES]\n";
    return 2;
  }
  try {
    const long cycles = argc > 3 ? std::stol(argv[3]) : 100000;
    if (cycles < 10) throw predmap::Error("CYCLES must be >= 10");
    double period = 0.0;
    const std::vector<Frame> frames = loadSequence(argv[1], argv[2], period);
    const long report = cycles / 10, window = std::min(10000L, cycles / 10);
    predmap::Pipeline pipeline;
    std::vector<double> first, last;
    long rss_after_warmup = 0, rss_max = 0;
    std::printf("soak: %ld cycles over %zu frames looped, %.1f Hz\n", cycles, frames.size(),
                1.0 / period);
    for (long i = 0; i < cycles; ++i) {
      const Frame& f = frames[i % frames.size()];
      const auto t0 = std::chrono::steady_clock::now();
      pipeline.update<pcl::PointXYZ>(f.cloud, f.pose, i * period);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (i < window) first.push_back(ms);
      if (i >= cycles - window) last.push_back(ms);
      if (i + 1 == window) rss_after_warmup = rssKiB();
      if ((i + 1) % report == 0) {
        const long rss = rssKiB();
        rss_max = std::max(rss_max, rss);
        std::printf("cycle %7ld: RSS %ld KiB\n", i + 1, rss);
        std::fflush(stdout);
      }
    }
    std::printf("first %ld cycles: median %.3f ms, p99 %.3f ms\n", window, percentile(first, 0.5),
                percentile(first, 0.99));
    std::printf("last %ld cycles: median %.3f ms, p99 %.3f ms\n", window, percentile(last, 0.5),
                percentile(last, 0.99));
    const long growth = rss_max - rss_after_warmup;
    std::printf("RSS growth after the first %ld cycles: %ld KiB\n", window, growth);
    if (growth > 1024) {
      std::printf("FAIL: RSS grew by more than 1 MiB\n");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "predmap_soak: error: " << e.what() << "\n";
    return 2;
  }
}
