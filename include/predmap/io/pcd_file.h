#pragma once
/// \file pcd_file.h
/// \brief Checked PCD reading and writing: every failure (missing, corrupt or truncated
/// file, a cloud without x y z, an unwritable path) is a predmap::Error naming the path,
/// never a crash. (pcl::io::loadPCDFile can crash on some corrupt headers.)

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/point_cloud.h>

#include <Eigen/Geometry>

#include <string>

namespace predmap {

namespace detail {
/// Reads and validates a PCD file into a blob. Throws predmap::Error.
void readPcdBlob(const std::string& path, pcl::PCLPointCloud2& blob, Eigen::Vector4f& origin,
                 Eigen::Quaternionf& orientation);
/// Writes a blob as binary-compressed PCD. Throws predmap::Error.
void writePcdBlob(const std::string& path, const pcl::PCLPointCloud2& blob,
                  const Eigen::Vector4f& origin, const Eigen::Quaternionf& orientation);
}  // namespace detail

/// Loads a PCD file with at least the fields x, y and z, keeping its VIEWPOINT in
/// sensor_origin_ / sensor_orientation_.
template <typename PointT>
void loadPcd(const std::string& path, pcl::PointCloud<PointT>& cloud) {
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  detail::readPcdBlob(path, blob, origin, orientation);
  pcl::fromPCLPointCloud2(blob, cloud);
  cloud.sensor_origin_ = origin;
  cloud.sensor_orientation_ = orientation;
}

/// Saves a cloud as binary-compressed PCD with its VIEWPOINT.
template <typename PointT>
void savePcd(const std::string& path, const pcl::PointCloud<PointT>& cloud) {
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2(cloud, blob);
  detail::writePcdBlob(path, blob, cloud.sensor_origin_, cloud.sensor_orientation_);
}

/// The sensor pose a cloud carries in its VIEWPOINT (sensor_origin_, sensor_orientation_).
template <typename PointT>
Eigen::Isometry3f viewpointPose(const pcl::PointCloud<PointT>& cloud) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = cloud.sensor_orientation_.normalized().toRotationMatrix();
  T.translation() = cloud.sensor_origin_.template head<3>();
  return T;
}

/// Whether the VIEWPOINT is the display orientation that PCL's OpenNI grabber (and the
/// recorders built on it) gives every cloud: origin 0 and a half turn about x (quaternion
/// w 0, x 1, y 0, z 0), so that PCLVisualizer shows the optical frame's cloud upright. It is
/// no pose: such a cloud is in the camera's optical frame (z forward, y down). Taken as one,
/// it would put the camera at the map's origin looking straight down, and the cloud 1-4 m
/// below it, out of the height band of a map whose floor is at z = 0.
template <typename PointT>
bool hasDisplayViewpoint(const pcl::PointCloud<PointT>& cloud) {
  Eigen::Isometry3f half_turn = Eigen::Isometry3f::Identity();
  half_turn.linear() = Eigen::Vector3f(1.f, -1.f, -1.f).asDiagonal();
  return viewpointPose(cloud).isApprox(half_turn, 1e-4f);
}

/// Whether the VIEWPOINT holds a pose at all: neither PCL's default (the identity) nor the
/// OpenNI grabber's display orientation (hasDisplayViewpoint).
template <typename PointT>
bool hasViewpoint(const pcl::PointCloud<PointT>& cloud) {
  return !viewpointPose(cloud).isApprox(Eigen::Isometry3f::Identity()) &&
         !hasDisplayViewpoint(cloud);
}

}  // namespace predmap
