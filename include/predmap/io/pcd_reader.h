#pragma once
/// \file pcd_reader.h
/// \brief predmap's own PCD parser: the header is validated completely before a single byte
/// of data is touched, and the body is decoded by our code (PCL only supplies LZF
/// decompression), so no file can crash, hang or exhaust memory in a reader.
///
/// pcl::PCDReader trusts its header: a negative COUNT or SIZE, a compressed size of 0, or a
/// declared size of 4 GB crashed it or ran for minutes (issue 15). Here every field of the
/// header is checked (SIZE, TYPE, COUNT, WIDTH, HEIGHT, POINTS positive and consistent, the
/// data size bounded by the file size and by PcdLimits), x, y and z must be present once
/// each as float32, and every rejection is a predmap::Error that names the file and the
/// offending field or line.

#include <pcl/PCLPointCloud2.h>

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace predmap {

/// Bounds on what a PCD file may declare: they keep a hostile header from asking for
/// unbounded memory or time.
struct PcdLimits {
  /// Largest decoded cloud, bytes (a 640x480 XYZRGBA cloud is 9.8 MB).
  std::size_t max_cloud_bytes = std::size_t{1} << 30;
  /// Largest file read into memory, bytes.
  std::size_t max_file_bytes = std::size_t{1} << 30;
  /// Most fields, and most elements (COUNT) of one field.
  std::size_t max_fields = 256, max_count = 4096;
};

/// The parsed, validated header of a PCD file.
struct PcdHeader {
  enum class Data { Ascii, Binary, BinaryCompressed };
  pcl::PCLPointCloud2 layout;  ///< fields, offsets, width, height, point_step; no data
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  Data data = Data::Ascii;
  std::size_t body_offset = 0;  ///< where the data starts in the file
};

/// Parses and validates the header of the PCD bytes `file`; `name` (the path) is used in
/// messages. Throws predmap::Error.
PcdHeader parsePcdHeader(std::string_view file, const std::string& name,
                         const PcdLimits& limits = PcdLimits());

/// Parses a whole PCD file held in memory into `blob`, with its VIEWPOINT. Throws
/// predmap::Error naming `name` and what was wrong.
void parsePcd(std::string_view file, const std::string& name, pcl::PCLPointCloud2& blob,
              Eigen::Vector4f& origin, Eigen::Quaternionf& orientation,
              const PcdLimits& limits = PcdLimits());

}  // namespace predmap
