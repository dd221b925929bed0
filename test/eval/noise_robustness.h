#pragma once
// The paper's noise-robustness protocol (its section VI): the fig5 scene (or any
// scenario's, e.g. the random scenes) as true height grids with added Gaussian height
// noise, through the 3x3 median, normals and segmentation. Shared by the unit test (few
// maps) and predmap_eval_noise (10 000 maps).
//
// A map is robustly segmented when
//  - the floor is one planar segment: the segment holding most of the floor cells that
//    lie at least 2 cells from every object and the grid border is planar and holds at
//    least 98% of them;
//  - every object is separated from the floor: no object cell is in that segment (object
//    cells on the object's outline, whose 2 cm cell the object covers only in part and
//    whose corners the 3x3 median legitimately rounds off, are not counted);
//  - flat object tops are planar: for each box and cylinder, the segment holding most of
//    its top's interior (its cells at least 2 cells from its rim) is planar, is not the
//    floor segment, and holds at least 90% of that interior.
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/top_view.h>

#include <map>
#include <random>
#include <string>
#include <vector>

namespace predmap_eval {

class NoiseRobustness {
public:
  explicit NoiseRobustness(const predmap::PlanarSegmentation::Parameters& params = {})
      : NoiseRobustness(predmap::sim::fig5Scenario(), params) {}
  /// The same protocol on another scenario's scene at time 0 (random scenes: issue 16).
  NoiseRobustness(const predmap::sim::Scenario& scenario,
                  const predmap::PlanarSegmentation::Parameters& params)
      : scenario_(scenario),
        truth_(predmap::sim::renderTopView(scenario_.scene, scenario_.grid)),
        segmentation_(params) {
    const auto& g = scenario_.grid;
    for (int r = 0; r < g.rows(); ++r)
      for (int c = 0; c < g.cols(); ++c) {
        const std::uint32_t l = truth_.labels(r, c);
        const int margin = distanceToOther(r, c, l);
        if (l == 0 && margin >= 2) floor_core_.push_back(r * g.cols() + c);
        if (l != 0 && margin >= 1) object_cells_.push_back(r * g.cols() + c);
        if (l != 0 && truth_.planar(r, c) && margin >= 2) tops_[l].push_back(r * g.cols() + c);
      }
  }

  /// Whether map `seed` at noise sigma is robustly segmented; why receives the reason.
  /// detail receives the failing object's shape and size and its top's segment.
  bool robust(float sigma, std::uint32_t seed, std::string* why = nullptr,
              std::string* detail = nullptr) {
    noisy_ = truth_.heights;
    std::mt19937 rng(seed);
    std::normal_distribution<float> gauss(0.f, sigma);
    for (int i = 0; i < noisy_.data().size(); ++i) noisy_.data().data()[i] += gauss(rng);
    median_.filter(noisy_, filtered_);
    normals_.compute(filtered_, n_);
    segmentation_.segment(filtered_, n_, result_);
    const std::uint32_t* label = result_.labels.data().data();
    const std::uint32_t floor = majority(floor_core_);
    if (floor == 0 || result_.segments[floor - 1].cls != predmap::CellClass::Planar)
      return fail(why, "floor segment is not planar");
    if (share(floor_core_, floor) < 0.98) return fail(why, "floor split");
    for (const std::uint32_t i : object_cells_)
      if (label[i] == floor) {
        const std::uint32_t id = truth_.labels.data().data()[i];
        if (detail)
          *detail = describe(id, tops_.count(id) ? tops_.at(id) : std::vector<int>(), 0, floor);
        return fail(why, "cell of object " + std::to_string(id) + " in the floor segment");
      }
    for (const auto& [id, cells] : tops_) {
      const std::uint32_t top = majority(cells);
      if (top == 0 || top == floor || result_.segments[top - 1].cls != predmap::CellClass::Planar ||
          share(cells, top) < 0.9) {
        if (detail) *detail = describe(id, cells, top, floor);
        return fail(why, "top of object " + std::to_string(id) + " not one planar segment");
      }
    }
    return true;
  }

  const predmap::SegmentationResult& lastResult() const { return result_; }

private:
  std::string describe(std::uint32_t id, const std::vector<int>& cells, std::uint32_t top,
                       std::uint32_t floor) const {
    const predmap::sim::Primitive& o = scenario_.scene.objects[id - 1];
    const char* shape = o.shape == predmap::sim::Primitive::Shape::Box        ? "box"
                        : o.shape == predmap::sim::Primitive::Shape::Cylinder ? "cylinder"
                                                                              : "other";
    std::string d = std::string(shape) + " " + std::to_string(o.size.x()) + " x " +
                    std::to_string(o.size.y()) + " x " + std::to_string(o.size.z()) +
                    ", top interior " + std::to_string(cells.size()) + " cells";
    if (top != 0) {
      const predmap::Segment& s = result_.segments[top - 1];
      d += "; its segment " + std::to_string(s.cell_count) + " cells, " +
           (s.cls == predmap::CellClass::Planar ? "planar" : "non-planar") + ", deviation " +
           std::to_string(s.deviation) + ", share " + std::to_string(share(cells, top)) +
           (top == floor ? " (the floor)" : "");
    }
    // Every segment under the top's interior, so that a top split in parts shows its parts.
    std::map<std::uint32_t, int> count;
    for (const int i : cells) ++count[result_.labels.data().data()[i]];
    d += "; under it:";
    for (const auto& [l, n] : count) {
      d += " " + std::to_string(n) + " in ";
      if (l == 0) {
        d += "none";
        continue;
      }
      const predmap::Segment& s = result_.segments[l - 1];
      d += std::to_string(l) +
           (s.cls == predmap::CellClass::Planar ? " (planar, " : " (non-planar, ") +
           std::to_string(s.cell_count) + ")";
    }
    return d;
  }
  // Chebyshev distance (up to 3) from (r, c) to a cell of another label or the border.
  int distanceToOther(int r, int c, std::uint32_t l) const {
    const auto& g = scenario_.grid;
    for (int d = 1; d <= 3; ++d)
      for (int dr = -d; dr <= d; ++dr)
        for (int dc = -d; dc <= d; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= g.rows() || cc >= g.cols()) return d - 1;
          if (truth_.labels(rr, cc) != l) return d - 1;
        }
    return 3;
  }
  std::uint32_t majority(const std::vector<int>& cells) const {
    std::map<std::uint32_t, int> count;
    for (const int i : cells) ++count[result_.labels.data().data()[i]];
    std::uint32_t best = 0;
    int most = 0;
    for (const auto& [l, n] : count)
      if (l != 0 && n > most) best = l, most = n;
    return best;
  }
  double share(const std::vector<int>& cells, std::uint32_t l) const {
    int n = 0;
    for (const int i : cells) n += result_.labels.data().data()[i] == l;
    return cells.empty() ? 1.0 : static_cast<double>(n) / cells.size();
  }
  static bool fail(std::string* why, const std::string& reason) {
    if (why) *why = reason;
    return false;
  }

  predmap::sim::Scenario scenario_;
  predmap::sim::TopView truth_;
  std::vector<int> floor_core_, object_cells_;
  std::map<std::uint32_t, std::vector<int>> tops_;
  predmap::PlanarSegmentation segmentation_;
  predmap::MedianFilter3x3 median_;
  predmap::GridNormals normals_;
  predmap::HeightGrid noisy_, filtered_;
  predmap::NormalGrid n_;
  predmap::SegmentationResult result_;
};

}  // namespace predmap_eval
