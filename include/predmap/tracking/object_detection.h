#pragma once
/// \file object_detection.h
/// \brief ObjectDetection: the segments of a size range, merged where they touch, become
/// objects (the paper's section IV-A).

#include <predmap/segmentation/segment.h>

#include <memory>
#include <utility>
#include <vector>

namespace predmap {

/// One detected object in one frame.
struct Object {
  double stamp = 0.0;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< mean cell centre and height
  float area = 0.f;                                    ///< m^2
  float height = 0.f;  ///< highest cell above the supporting surface, m
  Position min = Position::Zero(), max = Position::Zero();  ///< bounding box, map frame
  /// The object's cells relative to its centroid's cell, with their heights, so that the
  /// prediction maps can paste it elsewhere.
  struct Cell {
    int dr, dc;
    float h;
  };
  std::vector<Cell> cells;
  Index cell = Index::Zero();  ///< the cell that cells are relative to (the centroid's)
  std::vector<std::uint32_t> segments;  ///< ids of the segments it is made of
};

/// Turns a segmentation into objects. The supporting surface is the largest planar
/// segment (the floor or a table). Every other segment with fewer than max_area of cells
/// is a candidate; candidates that touch (4-neighbourhood) are merged, since a box is a
/// planar top plus a non-planar rim. A merged candidate is an object when its area is in
/// [min_area, max_area] and it rises at least min_height above the support.
class ObjectDetection {
public:
  using Ptr = std::shared_ptr<ObjectDetection>;

  struct Parameters {
    float min_area = 0.005f;   ///< m^2: smaller is noise (0.005 m^2 = 12 cells at 2 cm)
    float max_area = 1.5f;     ///< m^2: larger is floor or wall
    float min_height = 0.03f;  ///< m above the support
  };

  ObjectDetection() = default;
  explicit ObjectDetection(const Parameters& p) { setParameters(p); }
  /// Throws predmap::Error naming a parameter out of range.
  void setParameters(const Parameters& p);
  const Parameters& getParameters() const { return params_; }

  /// Detects the objects of one frame. Throws predmap::Error if the segmentation's grid
  /// differs from the height grid's.
  void detect(const HeightGrid& grid, const SegmentationResult& seg, double stamp,
              std::vector<Object>& objects);

private:
  Parameters params_;
  std::vector<std::uint32_t> parent_;  // union-find over segment ids
  std::vector<Object::Cell> scratch_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> groups_;  // (root, segment id), sorted  // a group's cells, in absolute (row, col)
};

}  // namespace predmap
