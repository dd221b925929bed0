#include <predmap/common/error.h>
#include <predmap/io/map_images.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace predmap {

namespace {

using Rgb = std::array<std::uint8_t, 3>;

Rgb classColour(CellClass c) {
  switch (c) {
    case CellClass::Planar: return {60, 170, 80};
    case CellClass::NonPlanar: return {200, 60, 50};
    default: return {0, 0, 0};
  }
}

// Red (t = 0) -> yellow -> cyan -> blue (t = 1).
Rgb timeColour(float t) {
  static constexpr float stops[4][3] = {
      {230, 30, 30}, {240, 220, 40}, {40, 200, 220}, {40, 60, 220}};
  t = std::clamp(t, 0.f, 1.f) * 3.f;
  const int i = std::min(static_cast<int>(t), 2);
  const float f = t - i;
  Rgb c;
  for (int k = 0; k < 3; ++k)
    c[k] =
        static_cast<std::uint8_t>(std::lround(stops[i][k] + f * (stops[i + 1][k] - stops[i][k])));
  return c;
}

// An image of the grid's size; set(r, c, colour) addresses cells (row 0 at the bottom).
struct Canvas {
  RgbImage img;
  int rows;
  explicit Canvas(const GridGeometry& g) : rows(g.rows()) {
    img.width = g.cols();
    img.height = g.rows();
    img.rgb.assign(3 * g.size(), 0);
  }
  void set(int r, int c, const Rgb& colour) {
    std::uint8_t* p = img.rgb.data() + 3 * (static_cast<std::size_t>(rows - 1 - r) * img.width + c);
    p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
  }
};

// Well-separated hues for successive ids (golden-angle steps around the hue circle).
Rgb idColour(int id) {
  const float hue = std::fmod(static_cast<float>(id) * 137.508f, 360.f) / 60.f;
  const float x = 1.f - std::fabs(std::fmod(hue, 2.f) - 1.f);
  const int sector = static_cast<int>(hue) % 6;
  static constexpr int kR[6] = {0, 1, 2, 2, 1, 0}, kG[6] = {1, 0, 0, 1, 2, 2},
                       kB[6] = {2, 2, 1, 0, 0, 1};  // per sector: which of (1, x, 0) each gets
  const float v[3] = {1.f, x, 0.f};
  const auto level = [](float f) { return static_cast<std::uint8_t>(std::lround(60 + 195 * f)); };
  return {level(v[kR[sector]]), level(v[kG[sector]]), level(v[kB[sector]])};
}

void dim(Rgb& colour) {
  for (auto& v : colour) v = static_cast<std::uint8_t>(v / 3);
}

}  // namespace

RgbImage renderClasses(const ClassGrid& classes) {
  Canvas canvas(classes.geometry());
  for (int r = 0; r < classes.rows(); ++r)
    for (int c = 0; c < classes.cols(); ++c) canvas.set(r, c, classColour(classes(r, c)));
  return canvas.img;
}

RgbImage renderEdges(const ClassGrid& classes, const DistanceGrid& edge_distance, float radius) {
  if (edge_distance.geometry() != classes.geometry())
    throw Error("renderEdges: the edge distances' grid is not the classes' grid");
  if (!(radius > 0.f)) detail::throwInvalid("renderEdges", "radius", radius, "must be > 0");
  Canvas canvas(classes.geometry());
  for (int r = 0; r < classes.rows(); ++r)
    for (int c = 0; c < classes.cols(); ++c) {
      const float f = std::clamp(edge_distance(r, c) / radius, 0.f, 1.f);
      Rgb colour = classColour(classes(r, c));
      for (auto& v : colour) v = static_cast<std::uint8_t>(std::lround(v * f));
      canvas.set(r, c, colour);
    }
  return canvas.img;
}

RgbImage renderPredictions(const PredictionMapSet& set) {
  const GridGeometry& g = set.geometry();
  Canvas canvas(g);
  const int last = std::max(1, set.mapCount() - 1);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const std::uint64_t bits = set.occupancy(Index(r, c));
      Rgb colour;
      if (bits) {
        colour = timeColour(static_cast<float>(__builtin_ctzll(bits)) / last);
      } else {
        colour = classColour(set.baseClasses()(r, c));
        for (auto& v : colour) v = static_cast<std::uint8_t>(v / 2);
      }
      canvas.set(r, c, colour);
    }
  return canvas.img;
}

RgbImage renderObjects(const ClassGrid& classes, const std::vector<Object>& objects,
                       const std::vector<int>& ids) {
  if (ids.size() != objects.size())
    throw Error("renderObjects: " + std::to_string(ids.size()) + " ids for " +
                std::to_string(objects.size()) + " objects");
  const GridGeometry& g = classes.geometry();
  Canvas canvas(g);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      Rgb colour = classColour(classes(r, c));
      dim(colour);
      canvas.set(r, c, colour);
    }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const Rgb colour = idColour(ids[i]);
    for (const Object::Cell& cell : objects[i].cells) {
      const int r = objects[i].cell.row + cell.dr, c = objects[i].cell.col + cell.dc;
      if (r < 0 || c < 0 || r >= g.rows() || c >= g.cols())
        throw Error("renderObjects: object " + std::to_string(i) + " has a cell outside the grid");
      canvas.set(r, c, colour);
    }
  }
  return canvas.img;
}

}  // namespace predmap
