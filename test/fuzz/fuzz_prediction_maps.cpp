// libFuzzer target: arbitrary bytes as a saved PredictionMapSet (PredictionMapSet::load),
// then, when they load, every query a planner makes on every map. The format ends in a
// hash, which random bytes never match; the target rewrites it over the input first, so
// that the fuzzer reaches the range checks behind it. Only predmap::Error may come out.
#include <predmap/common/error.h>
#include <predmap/common/fnv1a.h>
#include <predmap/planning/foothold.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (bytes.size() >= 8) {  // the format's FNV-1a hash of everything before it
    const std::uint64_t h = predmap::detail::fnv1a(bytes.data(), bytes.size() - 8);
    std::memcpy(&bytes[bytes.size() - 8], &h, 8);
  }
  predmap::PredictionMapSet::ConstPtr set;
  try {
    std::istringstream in(bytes);
    set = predmap::PredictionMapSet::load(in, "fuzz.bin");
  } catch (const predmap::Error&) {
    return 0;
  }
  const predmap::GridGeometry& g = set->geometry();
  if (g.size() > 4096) return 0;  // large grids load fine; keep each run fast
  predmap::HeightGrid h;
  predmap::ClassGrid c;
  predmap::DistanceGrid d;
  predmap::LabelGrid l;
  for (int k = 0; k < set->mapCount(); ++k) set->materialize(k, &h, &c, &d, &l);
  const predmap::Sole foot{g.centre(), 0.3f};
  double first = 0.0, last = 0.0;
  for (int k = 0; k < set->mapCount(); ++k) {
    const double t = set->mapTime(k);
    try {
      checkFoothold(*set, foot, t, 0.5f * set->inflationRadius());
      set->isFree(g.centre(), t, set->horizon());
    } catch (const predmap::Error&) {}
    set->occupiedInterval(g.centre(), first, last);
  }
  for (const auto& o : set->objects())
    for (int k = 0; k < set->mapCount(); ++k) {
      (void)o.model.predict(set->mapTime(k));
      (void)o.model.uncertainty(set->mapTime(k));
    }
  return 0;
}
