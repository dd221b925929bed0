#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>
#include <predmap/io/pcd_reader.h>

#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace predmap {
namespace detail {

void readPcdBlob(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f& origin,
                 Eigen::Quaternionf& orientation) {
  const std::string what = "cannot read '" + path + "' as a PCD file: ";
  // Only regular files: a directory or a FIFO named *.pcd would block or loop a reader.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(what + "no such regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(what + "its size cannot be read (" + ec.message() + ")");
  if (size == 0) throw Error(what + "the file is empty");
  const PcdLimits limits;
  if (size > limits.max_file_bytes)
    throw Error(what + "the file is larger than " + std::to_string(limits.max_file_bytes >> 20) +
                " MiB");
  // Mapped, not copied: the page cache's pages are shared, so a frame costs few page faults.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(what + "it cannot be opened (" + std::strerror(errno) + ")");
  void* map = ::mmap(nullptr, static_cast<std::size_t>(size), PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) throw Error(what + "it cannot be mapped (" + std::strerror(errno) + ")");
  struct Unmap {
    void* p;
    std::size_t n;
    ~Unmap() { ::munmap(p, n); }
  } unmap{map, static_cast<std::size_t>(size)};
  const std::string_view bytes(static_cast<const char*>(map), static_cast<std::size_t>(size));
  parsePcd(bytes, path, blob, origin, orientation, limits);
}

void writePcdBlob(const std::string& path, const pcl::PCLPointCloud2& blob,
                  const Eigen::Vector4f& origin, const Eigen::Quaternionf& orientation) {
  pcl::PCDWriter writer;
  try {
    if (writer.writeBinaryCompressed(path, blob, origin, orientation) == 0) return;
  } catch (const pcl::PCLException&) {}
  throw Error("cannot write PCD file '" + path + "'");
}

}  // namespace detail
}  // namespace predmap
