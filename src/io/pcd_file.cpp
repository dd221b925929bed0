#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>

#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <filesystem>

namespace predmap {
namespace detail {

namespace {
bool hasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return std::any_of(blob.fields.begin(), blob.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}
}  // namespace

void readPcdBlob(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f& origin,
                 Eigen::Quaternionf& orientation) {
  const std::string what = "cannot read '" + path + "' as a PCD file: ";
  // PCL's header parser loops forever on a directory (its stream never reaches eof), so
  // only regular, non-empty files go to it.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(what + "no such regular file");
  if (std::filesystem::file_size(path, ec) == 0 || ec) throw Error(what + "the file is empty");
  pcl::PCDReader reader;
  try {
    // Validate the header before reading: PCL's reader can crash on headers without points.
    pcl::PCLPointCloud2 header;
    int version = 0, type = 0;
    unsigned int offset = 0;
    if (reader.readHeader(path, header, origin, orientation, version, type, offset) != 0)
      throw Error(what + "missing file or bad header");
    if (header.width == 0 || header.height == 0)
      throw Error(what + "the header declares no points");
    if (!hasField(header, "x") || !hasField(header, "y") || !hasField(header, "z"))
      throw Error(what + "it has no x y z fields");
    if (reader.read(path, blob, origin, orientation, version) != 0)
      throw Error(what + "corrupt or truncated data");
  } catch (const pcl::PCLException& e) {
    throw Error(what + e.what());
  }
  if (static_cast<std::size_t>(blob.width) * blob.height * blob.point_step != blob.data.size())
    throw Error(what + "its data does not match its WIDTH x HEIGHT");
}

void writePcdBlob(const std::string& path, const pcl::PCLPointCloud2& blob,
                  const Eigen::Vector4f& origin, const Eigen::Quaternionf& orientation) {
  pcl::PCDWriter writer;
  try {
    if (writer.writeBinaryCompressed(path, blob, origin, orientation) == 0) return;
  } catch (const pcl::PCLException&) {
  }
  throw Error("cannot write PCD file '" + path + "'");
}

}  // namespace detail
}  // namespace predmap
