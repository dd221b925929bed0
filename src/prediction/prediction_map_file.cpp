// PredictionMapSet::save / load: the versioned binary format documented in
// prediction_map_set.h. Loading reads the whole file first and parses it with every read
// bounds-checked, so that a truncated or corrupt file is an error naming the offset, never
// a read past the end or an allocation sized by a corrupt count.
#include <predmap/common/error.h>
#include <predmap/common/fnv1a.h>
#include <predmap/prediction/prediction_map_set.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <iterator>
#include <ostream>
#include <sstream>
#include <type_traits>

namespace predmap {

namespace {

// Window origins and shifts are cell offsets; queries add them to cell indices, so they are
// kept far from int's limits (a grid has at most 2^24 cells).
constexpr std::int32_t kMaxOffset = 1 << 24;
bool offsetOk(std::int32_t v) { return v >= -kMaxOffset && v <= kMaxOffset; }

constexpr char kMagic[8] = {'P', 'R', 'E', 'D', 'M', 'A', 'P', 'S'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kByteOrder = 0x01020304u;

using detail::fnv1a;

class Writer {
public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_arithmetic_v<T>, "fields are written one by one");
    const char* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  template <typename T>
  void putArray(const T* v, std::size_t n) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "plain values only");
    if (n == 0) return;
    buf_.append(reinterpret_cast<const char*>(v), n * sizeof(T));
  }
  std::string& buffer() { return buf_; }

private:
  std::string buf_;
};

class Reader {
public:
  Reader(const std::string& data, const std::string& name) : data_(data), name_(name) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <typename T>
  void getArray(T* v, std::size_t n, const char* what) {
    if (n == 0) return;  // an empty vector's data() may be null, which memcpy must not get
    if (n > (data_.size() - pos_) / sizeof(T)) fail(what, n * sizeof(T));
    std::memcpy(static_cast<void*>(v), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }
  [[noreturn]] void error(const std::string& what) const {
    throw Error("PredictionMapSet::load: '" + name_ + "': " + what);
  }

private:
  void need(std::size_t n, const char* what) const {
    if (n > data_.size() - pos_) fail(what, n);
  }
  [[noreturn]] void fail(const char* what, std::size_t n) const {
    std::ostringstream s;
    s << "truncated: " << what << " needs " << n << " bytes at offset " << pos_ << ", the file has "
      << data_.size() << " bytes";
    error(s.str());
  }
  const std::string& data_;
  std::string name_;
  std::size_t pos_ = 0;
};

void putModel(Writer& w, const MotionModel& m) {
  w.put(static_cast<std::uint8_t>(m.kind));
  w.put(static_cast<std::uint8_t>(m.physics));
  w.put(m.t_ref), w.put(m.since);
  w.putArray(m.origin.data(), 2), w.putArray(m.direction.data(), 2);
  w.put(m.half_acceleration), w.put(m.initial_speed), w.put(m.stop_tau), w.put(m.rms_along),
      w.put(m.rms_across);
  w.put(static_cast<std::int32_t>(m.frames));
  w.putArray(m.inv_normal.data(), 9);
  w.put(m.sigma_along), w.put(m.view_sigma), w.put(m.uncertainty_sigmas);
}

MotionModel getModel(Reader& r) {
  MotionModel m;
  const auto kind = r.get<std::uint8_t>("model kind");
  const auto physics = r.get<std::uint8_t>("model physics");
  if (kind > static_cast<std::uint8_t>(MotionModel::Kind::Parabolic))
    r.error("motion model kind " + std::to_string(kind) + " is not one of 0-3");
  if (physics > static_cast<std::uint8_t>(MotionModel::Physics::Rolling))
    r.error("motion model physics " + std::to_string(physics) + " is not one of 0-2");
  m.kind = static_cast<MotionModel::Kind>(kind);
  m.physics = static_cast<MotionModel::Physics>(physics);
  m.t_ref = r.get<double>("t_ref"), m.since = r.get<double>("since");
  r.getArray(m.origin.data(), 2, "model origin"),
      r.getArray(m.direction.data(), 2, "model direction");
  m.half_acceleration = r.get<double>("half_acceleration"),
  m.initial_speed = r.get<double>("initial_speed"), m.stop_tau = r.get<double>("stop_tau");
  m.rms_along = r.get<double>("rms_along"), m.rms_across = r.get<double>("rms_across");
  m.frames = r.get<std::int32_t>("frames");
  r.getArray(m.inv_normal.data(), 9, "inv_normal");
  m.sigma_along = r.get<double>("sigma_along"), m.view_sigma = r.get<double>("view_sigma");
  m.uncertainty_sigmas = r.get<double>("uncertainty_sigmas");
  return m;
}

}  // namespace

void PredictionMapSet::save(std::ostream& out) const {
  Writer w;
  w.putArray(kMagic, sizeof(kMagic));
  w.put(kVersion), w.put(kByteOrder);
  w.put(d_.t0), w.put(d_.dt), w.put(static_cast<std::int32_t>(d_.maps)), w.put(d_.inflation_radius);
  const GridGeometry& g = geometry();
  w.put(g.origin().x()), w.put(g.origin().y()), w.put(g.resolution());
  w.put(static_cast<std::int32_t>(g.rows())), w.put(static_cast<std::int32_t>(g.cols()));
  w.put(static_cast<std::uint64_t>(d_.objects.size()));
  w.put(static_cast<std::uint64_t>(d_.placements.size()));
  w.put(static_cast<std::uint64_t>(d_.window_distance.size()));
  const std::size_t n = g.size();
  w.putArray(d_.base_height.data().data(), n);
  w.putArray(d_.base_label.data().data(), n);
  w.putArray(d_.base_class.data().data(), n);
  w.putArray(d_.base_edge.data().data(), n);
  w.putArray(d_.occupancy.data().data(), n);
  for (const PredictedObject& o : d_.objects) {
    w.put(static_cast<std::int32_t>(o.track_id));
    w.putArray(o.centroid.data(), 3);
    w.put(o.top);
    w.put(static_cast<std::int32_t>(o.window_origin.row)),
        w.put(static_cast<std::int32_t>(o.window_origin.col));
    w.put(static_cast<std::int32_t>(o.window_rows)),
        w.put(static_cast<std::int32_t>(o.window_cols));
    w.put(static_cast<std::uint64_t>(o.window_offset)),
        w.put(static_cast<std::uint64_t>(o.first_placement));
    putModel(w, o.model);
  }
  for (const Placement& p : d_.placements) {
    w.putArray(p.position.data(), 2);
    w.put(static_cast<std::int32_t>(p.shift.row)), w.put(static_cast<std::int32_t>(p.shift.col));
    w.put(p.growth), w.put(p.growth_cells);
  }
  w.putArray(d_.window_distance.data(), d_.window_distance.size());
  w.putArray(d_.window_height.data(), d_.window_height.size());
  std::string& buf = w.buffer();
  const std::uint64_t hash = fnv1a(buf.data(), buf.size());
  w.put(hash);
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  if (!out)
    throw Error("PredictionMapSet::save: writing " + std::to_string(buf.size()) + " bytes failed");
}

void PredictionMapSet::save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error("PredictionMapSet::save: cannot open '" + path + "' for writing");
  save(out);
  out.close();
  if (!out) throw Error("PredictionMapSet::save: writing '" + path + "' failed");
}

PredictionMapSet::ConstPtr PredictionMapSet::load(std::istream& in, const std::string& name) {
  std::string data;
  try {
    data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception& e) {  // a stream buffer may throw (a directory, an I/O error)
    throw Error("PredictionMapSet::load: '" + name + "': reading failed: " + e.what());
  }
  if (in.bad()) throw Error("PredictionMapSet::load: '" + name + "': reading failed");
  Reader r(data, name);
  char magic[sizeof(kMagic)];
  r.getArray(magic, sizeof(magic), "the magic");
  if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    r.error("not a prediction map file (no PREDMAPS magic)");
  const auto version = r.get<std::uint32_t>("the version");
  if (version != kVersion)
    r.error("format version " + std::to_string(version) + ", this library reads version " +
            std::to_string(kVersion));
  if (r.get<std::uint32_t>("the byte order mark") != kByteOrder)
    r.error("written with another byte order");
  // The hash first: a corrupt count must not size anything.
  if (data.size() < r.position() + sizeof(std::uint64_t)) r.error("truncated: no hash");
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - sizeof(stored), sizeof(stored));
  if (fnv1a(data.data(), data.size() - sizeof(stored)) != stored)
    r.error("the hash does not match: the file is corrupt or truncated");

  Data d;
  d.t0 = r.get<double>("t0");
  d.dt = r.get<double>("dt");
  d.maps = r.get<std::int32_t>("maps");
  d.inflation_radius = r.get<float>("inflation radius");
  if (!std::isfinite(d.t0)) r.error("t0 is not finite");
  if (!(d.dt >= kMinTimeStep) || !(d.dt <= kMaxTimeStep))
    r.error("dt " + std::to_string(d.dt) + " s is outside [0.001, 60] s");
  if (d.maps < 1 || d.maps > kMaxMaps)
    r.error("maps " + std::to_string(d.maps) + " is outside [1, " + std::to_string(kMaxMaps) + "]");
  if (!(d.inflation_radius >= 0.f) || !std::isfinite(d.inflation_radius))
    r.error("inflation radius is not finite and >= 0");
  const float ox = r.get<float>("origin x"), oy = r.get<float>("origin y"),
              res = r.get<float>("resolution");
  const std::int32_t rows = r.get<std::int32_t>("rows"), cols = r.get<std::int32_t>("cols");
  GridGeometry g;
  try {
    g = GridGeometry(Position(ox, oy), res, rows, cols);
  } catch (const Error& e) {
    r.error(std::string("bad grid: ") + e.what());
  }
  const auto n_objects = r.get<std::uint64_t>("the object count");
  const auto n_placements = r.get<std::uint64_t>("the placement count");
  const auto n_window = r.get<std::uint64_t>("the template cell count");
  const std::size_t n = g.size();
  constexpr std::size_t kCellBytes = 4 + 4 + 1 + 4 + 8;
  if (n > r.remaining() / kCellBytes)
    r.error("truncated: " + std::to_string(n) + " cells do not fit in the file");
  if (n_objects > r.remaining() / 100 ||
      n_placements != n_objects * static_cast<std::uint64_t>(d.maps) ||
      n_window > r.remaining() / 8)
    r.error("counts out of range: " + std::to_string(n_objects) + " objects, " +
            std::to_string(n_placements) + " placements for " + std::to_string(d.maps) + " maps, " +
            std::to_string(n_window) + " template cells");
  d.base_height.reset(g), d.base_label.reset(g), d.base_class.reset(g);
  d.base_edge.reset(g), d.occupancy.reset(g);
  r.getArray(d.base_height.data().data(), n, "the height layer");
  r.getArray(d.base_label.data().data(), n, "the label layer");
  r.getArray(d.base_class.data().data(), n, "the class layer");
  for (std::size_t i = 0; i < n; ++i)
    if (static_cast<std::uint8_t>(d.base_class.data().data()[i]) >
        static_cast<std::uint8_t>(CellClass::NonPlanar))
      r.error("cell " + std::to_string(i) + " has class " +
              std::to_string(static_cast<int>(d.base_class.data().data()[i])) + ", not one of 0-2");
  r.getArray(d.base_edge.data().data(), n, "the edge distance layer");
  r.getArray(d.occupancy.data().data(), n, "the occupancy layer");
  d.objects.resize(n_objects);
  for (std::size_t k = 0; k < n_objects; ++k) {
    PredictedObject& o = d.objects[k];
    o.track_id = r.get<std::int32_t>("track id");
    r.getArray(o.centroid.data(), 3, "centroid");
    o.top = r.get<float>("top");
    const std::int32_t wr = r.get<std::int32_t>("window origin row"),
                       wc = r.get<std::int32_t>("window origin col");
    if (!offsetOk(wr) || !offsetOk(wc))
      r.error("object " + std::to_string(k) + ": its window origin is out of range");
    o.window_origin = Index(wr, wc);
    o.window_rows = r.get<std::int32_t>("window rows"),
    o.window_cols = r.get<std::int32_t>("window cols");
    const auto offset = r.get<std::uint64_t>("window offset"),
               first = r.get<std::uint64_t>("first placement");
    o.window_offset = offset, o.first_placement = first;  // checked by assign() below
    o.model = getModel(r);
  }
  d.placements.resize(n_placements);
  for (Placement& p : d.placements) {
    r.getArray(p.position.data(), 2, "placement position");
    const std::int32_t sr = r.get<std::int32_t>("placement shift"),
                       sc = r.get<std::int32_t>("placement shift");
    if (!offsetOk(sr) || !offsetOk(sc)) r.error("a placement's shift is out of range");
    p.shift = Index(sr, sc);
    p.growth = r.get<float>("growth"), p.growth_cells = r.get<float>("growth cells");
    if (!(p.growth_cells >= 0.f && p.growth_cells <= 1e6f))
      r.error("a placement's growth is out of range");
  }
  d.window_distance.resize(n_window), d.window_height.resize(n_window);
  r.getArray(d.window_distance.data(), n_window, "the template distances");
  r.getArray(d.window_height.data(), n_window, "the template heights");
  if (r.remaining() < sizeof(std::uint64_t)) r.error("truncated: the fields run into the hash");
  if (r.remaining() > sizeof(std::uint64_t))
    r.error(std::to_string(r.remaining() - sizeof(std::uint64_t)) + " bytes after the last field");
  try {
    return std::make_shared<const PredictionMapSet>(std::move(d));
  } catch (const Error& e) {
    r.error(e.what());  // the parts disagree: the file names them
  }
}

PredictionMapSet::ConstPtr PredictionMapSet::load(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error("PredictionMapSet::load: '" + path + "' is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("PredictionMapSet::load: cannot open '" + path + "'");
  return load(in, path);
}

}  // namespace predmap
