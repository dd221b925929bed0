// libFuzzer target: the Pipeline on arbitrary height grids and time stamps. The bytes give
// the grid's size and resolution, then frames of (stamp, heights); heights are decoded so
// that NaN, infinities, huge values and flat plateaus all occur. Each snapshot is queried.
// Only predmap::Error may come out.
#include <predmap/common/error.h>
#include <predmap/pipeline/pipeline.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace {

class Bytes {
public:
  Bytes(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  bool empty() const { return i_ >= n_; }
  std::uint8_t byte() { return i_ < n_ ? d_[i_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }
  double real() {
    std::uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits |= static_cast<std::uint64_t>(byte()) << (8 * k);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }

private:
  const std::uint8_t* d_;
  std::size_t n_, i_ = 0;
};

float height(Bytes& b) {
  const std::uint8_t code = b.byte();
  if (code == 255) return std::numeric_limits<float>::quiet_NaN();
  if (code == 254) return std::numeric_limits<float>::infinity();
  if (code == 253) return 1e30f;
  if (code >= 200) return 0.f;  // plateaus: planar regions to segment
  return (code - 100) * 0.01f;  // -1 .. +1 m in 1 cm steps
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes b(data, size);
  const int rows = 3 + b.byte() % 48, cols = 3 + b.byte() % 48;
  const float res = 0.01f * (1 + b.byte() % 10);
  predmap::PipelineConfig config;
  config.grid = predmap::GridGeometry(predmap::Position(0.f, 0.f), res, rows, cols);
  config.median_filter = b.byte() % 2 == 0;
  predmap::Pipeline pipeline(config);
  predmap::HeightGrid grid(config.grid);
  for (int frame = 0; frame < 8 && !b.empty(); ++frame) {
    // Stamps: mostly increasing, sometimes arbitrary doubles (NaN, backwards, huge).
    const std::uint8_t mode = b.byte();
    const double stamp = mode < 200 ? frame * 0.033 * (1 + mode % 4) : b.real();
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) grid(r, c) = height(b);
    try {
      const auto set = pipeline.update(grid, stamp);
      const predmap::Position p = config.grid.cellCentre(predmap::Index(rows / 2, cols / 2));
      (void)set->height(p, stamp + 1.0);
      (void)set->isFree(p, stamp, stamp + 5.0);
    } catch (const predmap::Error&) {}
  }
  return 0;
}
