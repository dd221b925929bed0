#pragma once
/// \file median_filter_3x3.h
/// \brief MedianFilter3x3: removes depth noise from a height grid and keeps edges sharp.

#include <predmap/grid/grid_layer.h>

#include <memory>
#include <vector>

namespace predmap {

/// 3x3 median filter on a HeightGrid.
///
/// Algorithm: column-sorting reuse. Each column triple of the window is sorted once
/// (3 compare-exchanges) and shared by the three windows that contain it; the median of the
/// window is then med3(max of the column minima, med3 of the column medians, min of the column
/// maxima), about 13 branchless min/max operations per cell over contiguous rows, which the
/// compiler vectorizes.
///
/// Unknown cells (NaN), decided so that the filter never invents data and never spreads a
/// hole:
/// - an unknown centre stays unknown (filling is ShadowFilling's job, not the filter's);
/// - a known centre whose window holds unknown cells, or reaches past the grid border, gets
///   the median of the known cells of its window (for an even count, the upper of the two
///   middle values). This is exactly what pcl::MedianFilter does on the organized form.
/// Windows with a known centre and unknown cells go through a median-of-9 sorting network
/// with the unknown cells replaced by +-inf: gathered eight at a time where a row holds few
/// of them, a whole row at once where it holds many (a sparse far floor); all others, the
/// border ones included (through virtual +-inf cells, see prepareBorder), take the
/// column-reuse path. Known heights
/// are expected to be finite, as the projection produces them.
class MedianFilter3x3 {
public:
  using Ptr = std::shared_ptr<MedianFilter3x3>;
  using ConstPtr = std::shared_ptr<const MedianFilter3x3>;

  /// Filters in into out (resized to in's geometry). in and out may be the same object.
  void filter(const HeightGrid& in, HeightGrid& out);

private:
  void prepareBorder(int cols);
  void filterRow(const HeightGrid& in, int r, float* out);
  void fixPartialWindows(const HeightGrid& in, HeightGrid& out);
  static float windowMedian(const HeightGrid& in, int r, int c);

  // Scratch rows reused between calls so that a cycle does not allocate.
  std::vector<float> lo_, mid_, hi_, border_row_;
  std::vector<int> unknown_, fix_;
  std::vector<Index> partial_;  // windows with a known centre and unknown cells
  HeightGrid copy_;             // used only when filtering in place
};

}  // namespace predmap
