#include <predmap/common/error.h>
#include <predmap/prediction/prediction_map_set.h>

#include <algorithm>
#include <cmath>

namespace predmap {

void PredictionMapSet::assign(Data data) {
  d_ = Data();  // empty on a throw
  const char* w = "PredictionMapSet";
  if (!std::isfinite(data.t0)) detail::throwInvalid(w, "t0", data.t0, "must be finite");
  if (!(data.dt >= kMinTimeStep && data.dt <= kMaxTimeStep))
    detail::throwInvalid(w, "dt", data.dt, "must be in [0.001, 60] s");
  if (data.maps < 1 || data.maps > kMaxMaps)
    detail::throwInvalid(w, "maps", data.maps, "must be in [1, 64]");
  if (!(data.inflation_radius >= 0.f) || !std::isfinite(data.inflation_radius))
    detail::throwInvalid(w, "inflation_radius", data.inflation_radius, "must be finite and >= 0");
  const GridGeometry& g = data.base_height.geometry();
  if (data.base_label.geometry() != g || data.base_class.geometry() != g ||
      data.base_edge.geometry() != g || data.occupancy.geometry() != g)
    throw Error("PredictionMapSet: the base layers are not all on one grid");
  if (data.window_distance.size() != data.window_height.size())
    throw Error("PredictionMapSet: the template distances and heights differ in size");
  if (data.placements.size() != data.objects.size() * static_cast<std::size_t>(data.maps))
    throw Error("PredictionMapSet: " + std::to_string(data.placements.size()) + " placements for " +
                std::to_string(data.objects.size()) + " objects in " + std::to_string(data.maps) +
                " maps");
  for (std::size_t k = 0; k < data.objects.size(); ++k) {
    const PredictedObject& o = data.objects[k];
    const std::size_t cells =
        static_cast<std::size_t>(std::max(0, o.window_rows)) * std::max(0, o.window_cols);
    if (o.window_rows <= 0 || o.window_cols <= 0 || o.window_offset > data.window_distance.size() ||
        cells > data.window_distance.size() - o.window_offset)
      throw Error("PredictionMapSet: object " + std::to_string(k) +
                  "'s template window lies outside the template cells");
    if (o.first_placement > data.placements.size() ||
        static_cast<std::size_t>(data.maps) > data.placements.size() - o.first_placement)
      throw Error("PredictionMapSet: object " + std::to_string(k) +
                  "'s placements lie outside the placements");
  }
  d_ = std::move(data);
}

PredictionMapSet::Data PredictionMapSet::release() {
  Data out = std::move(d_);
  d_ = Data();
  return out;
}

std::size_t PredictionMapSet::predictedTracks() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < d_.objects.size(); ++i)
    n += i == 0 || d_.objects[i - 1].track_id != d_.objects[i].track_id;
  return n;
}

PredictionMapSet::MapIndex PredictionMapSet::mapIndex(double t) const {
  MapIndex m;
  const double x = (t - d_.t0) / d_.dt;
  if (!(x >= 0.0)) {  // before t0, or NaN
    m.before_start = true;
    return m;
  }
  const int last = d_.maps - 1;
  if (t > horizon() + 1e-9) {
    m.index = last;
    m.beyond_horizon = true;
    return m;
  }
  // Compared as a double before the cast: with a tiny time step x can exceed any int.
  const double nearest = std::floor(x + 0.5);
  m.index = nearest >= last ? last : static_cast<int>(nearest);
  return m;
}

void PredictionMapSet::applyPlacements(const Index& i, int k, CellState& s) const {
  bool dynamic = false;
  float top = -INFINITY;
  float edge = s.edge_distance;
  const float res = geometry().resolution();
  for (const PredictedObject& o : d_.objects) {
    const Placement& pl = d_.placements[o.first_placement + k];
    const int lr = i.row - (o.window_origin.row + pl.shift.row);
    const int lc = i.col - (o.window_origin.col + pl.shift.col);
    if (lr < 0 || lc < 0 || lr >= o.window_rows || lc >= o.window_cols) continue;
    const std::size_t off = o.window_offset + static_cast<std::size_t>(lr) * o.window_cols + lc;
    const float d = d_.window_distance[off];
    if (d <= pl.growth_cells) {
      dynamic = true;
      const float h = d_.window_height[off];
      top = std::max(top, std::isnan(h) ? o.top : h);
    } else {
      // Both sides of an edge count as edge cells (as in the base map): the first cell
      // outside the grown footprint is at distance 0.
      edge = std::min(edge, std::max(0.f, d - pl.growth_cells - 1.f) * res);
    }
  }
  if (dynamic) {
    s.height = top;
    s.label = kDynamicLabel;
    s.cls = CellClass::NonPlanar;
    s.edge_distance = 0.f;
    s.dynamic = true;
  } else {
    s.edge_distance = edge;
  }
}

PredictionMapSet::CellState PredictionMapSet::cell(const Index& i, int k) const {
  CellState s;
  if (!geometry().contains(i) || k < 0 || k >= d_.maps) return s;
  s.height = d_.base_height(i);
  s.label = d_.base_label(i);
  s.cls = d_.base_class(i);
  s.edge_distance = d_.base_edge(i);
  if (!d_.objects.empty()) applyPlacements(i, k, s);
  return s;
}

void PredictionMapSet::rowSpan(int row, int c0, int c1, int k, CellState* out) const {
  const float* h = d_.base_height.row(row);
  const std::uint32_t* l = d_.base_label.row(row);
  const CellClass* cls = d_.base_class.row(row);
  const float* e = d_.base_edge.row(row);
  for (int c = c0; c <= c1; ++c) {
    CellState& s = out[c - c0];
    s.height = h[c], s.label = l[c], s.cls = cls[c], s.edge_distance = e[c], s.dynamic = false;
  }
  // Only the cells inside an object's window at map k can change. A cell inside two
  // windows is done twice: applyPlacements looks at every object, and its result does not
  // change when applied again.
  for (const PredictedObject& o : d_.objects) {
    const Index origin = o.window_origin + d_.placements[o.first_placement + k].shift;
    if (row < origin.row || row >= origin.row + o.window_rows) continue;
    const int a = std::max(c0, origin.col), b = std::min(c1, origin.col + o.window_cols - 1);
    for (int c = a; c <= b; ++c) applyPlacements(Index(row, c), k, out[c - c0]);
  }
}

PredictionMapSet::CellState PredictionMapSet::at(const Position& p, double t) const {
  Index i;
  if (!geometry().index(p, i)) return CellState();
  return cell(i, mapIndex(t).index);
}

bool PredictionMapSet::placementsTouch(const Index& lo, const Index& hi, int k) const {
  if (k < 0 || k >= d_.maps) return false;
  for (const PredictedObject& o : d_.objects) {
    const Index origin = o.window_origin + d_.placements[o.first_placement + k].shift;
    if (lo.row < origin.row + o.window_rows && hi.row >= origin.row &&
        lo.col < origin.col + o.window_cols && hi.col >= origin.col)
      return true;
  }
  return false;
}

std::uint64_t PredictionMapSet::mapMask(double t1, double t2) const {
  if (std::isnan(t1) || std::isnan(t2) || t2 < t1)
    throw Error("PredictionMapSet: the interval [" + std::to_string(t1) + ", " +
                std::to_string(t2) + "] is not an interval");
  const int last = d_.maps - 1;
  const auto clampIndex = [&](double x) {
    return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(std::max(last, 0))));
  };
  const int k1 = clampIndex(std::floor((t1 - d_.t0) / d_.dt));
  const int k2 = clampIndex(std::ceil((t2 - d_.t0) / d_.dt));
  const std::uint64_t upto = k2 >= 63 ? ~std::uint64_t{0} : (std::uint64_t{1} << (k2 + 1)) - 1;
  return upto & ~((std::uint64_t{1} << k1) - 1);
}

bool PredictionMapSet::isFree(const Position& p, double t1, double t2) const {
  const std::uint64_t mask = mapMask(t1, t2);  // validates the interval
  Index i;
  if (!geometry().index(p, i)) return true;
  return (d_.occupancy(i) & mask) == 0;
}

bool PredictionMapSet::occupiedInterval(const Position& p, double& first, double& last) const {
  Index i;
  if (!geometry().index(p, i)) return false;
  const std::uint64_t bits = d_.occupancy(i);
  if (bits == 0) return false;
  first = mapTime(__builtin_ctzll(bits));
  last = mapTime(63 - __builtin_clzll(bits));
  return true;
}

void PredictionMapSet::materialize(int k, HeightGrid* height, ClassGrid* classes,
                                   DistanceGrid* edge_distance, LabelGrid* labels) const {
  if (k < 0 || k >= d_.maps)
    detail::throwInvalid("PredictionMapSet::materialize", "k", k, "is not a map index");
  if (height) *height = d_.base_height;
  if (classes) *classes = d_.base_class;
  if (edge_distance) *edge_distance = d_.base_edge;
  if (labels) *labels = d_.base_label;
  // Only the cells under the objects' windows can differ from the base map.
  for (const PredictedObject& o : d_.objects) {
    const Placement& pl = d_.placements[o.first_placement + k];
    const Index origin = o.window_origin + pl.shift;
    for (int r = std::max(0, origin.row);
         r < std::min(geometry().rows(), origin.row + o.window_rows); ++r)
      for (int c = std::max(0, origin.col);
           c < std::min(geometry().cols(), origin.col + o.window_cols); ++c) {
        const CellState s = cell(Index(r, c), k);
        if (height) (*height)(r, c) = s.height;
        if (classes) (*classes)(r, c) = s.cls;
        if (edge_distance) (*edge_distance)(r, c) = s.edge_distance;
        if (labels) (*labels)(r, c) = s.label;
      }
  }
}

std::size_t PredictionMapSet::memoryBytes() const {
  const std::size_t cells = geometry().size();
  return sizeof(*this) +
         cells * (sizeof(float) + sizeof(std::uint32_t) + sizeof(CellClass) + sizeof(float) +
                  sizeof(std::uint64_t)) +
         d_.objects.capacity() * sizeof(PredictedObject) +
         d_.placements.capacity() * sizeof(Placement) +
         (d_.window_distance.capacity() + d_.window_height.capacity()) * sizeof(float);
}

}  // namespace predmap
