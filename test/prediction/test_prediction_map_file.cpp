// PredictionMapSet::save / load: a saved set answers every query bit for bit as the
// original, and every kind of damaged file is a clear error, never a crash.
#include <predmap/common/error.h>
#include <predmap/common/fnv1a.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/planning/foothold.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <sstream>

using namespace predmap;

namespace {

// fig5 after `frames` frames (10: 0.3 s, three moving objects; 1: none yet), 21 maps.
PredictionMapSet::ConstPtr fig5Set(int frames = 10) {
  const sim::Scenario sc = sim::fig5Scenario();
  PipelineConfig c;
  c.grid = sc.grid;
  Pipeline pipeline(c);
  const sim::Simulation sim(sc.scene);
  PredictionMapSet::ConstPtr set;
  for (int f = 0; f < frames; ++f)
    set = pipeline.update(sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights, f / 30.0);
  return set;
}

std::string saved(const PredictionMapSet& set) {
  std::ostringstream out;
  set.save(out);
  return out.str();
}

PredictionMapSet::ConstPtr loaded(const std::string& bytes) {
  std::istringstream in(bytes);
  return PredictionMapSet::load(in, "test");
}

template <typename T>
bool sameBits(const GridLayer<T>& a, const GridLayer<T>& b) {
  return a.geometry().rows() == b.geometry().rows() && a.geometry().cols() == b.geometry().cols() &&
         std::memcmp(a.data().data(), b.data().data(), a.size() * sizeof(T)) == 0;
}

// The FNV-1a hash the format ends with, recomputed after an edit (to test the range checks
// behind it).
void rehash(std::string& b) {
  const std::uint64_t h = detail::fnv1a(b.data(), b.size() - 8);
  std::memcpy(&b[b.size() - 8], &h, 8);
}

}  // namespace

TEST(PredictionMapFile, RoundTripIsBitExact) {
  const auto set = fig5Set();
  ASSERT_EQ(set->predictedTracks(), 3u);
  const std::string bytes = saved(*set);
  const auto back = loaded(bytes);
  EXPECT_EQ(saved(*back), bytes) << "saving the loaded set writes the same bytes";
  EXPECT_EQ(back->stamp(), set->stamp());
  EXPECT_EQ(back->timeStep(), set->timeStep());
  EXPECT_EQ(back->mapCount(), set->mapCount());
  EXPECT_EQ(back->inflationRadius(), set->inflationRadius());
  const GridGeometry& g = set->geometry();
  EXPECT_EQ(back->geometry().origin(), g.origin());
  EXPECT_EQ(back->geometry().resolution(), g.resolution());
  EXPECT_TRUE(sameBits(back->baseHeights(), set->baseHeights()));
  EXPECT_TRUE(sameBits(back->baseLabels(), set->baseLabels()));
  EXPECT_TRUE(sameBits(back->baseClasses(), set->baseClasses()));
  EXPECT_TRUE(sameBits(back->baseEdgeDistance(), set->baseEdgeDistance()));
  for (int k = 0; k < set->mapCount(); ++k) {
    HeightGrid h0, h1;
    ClassGrid c0, c1;
    DistanceGrid d0, d1;
    LabelGrid l0, l1;
    set->materialize(k, &h0, &c0, &d0, &l0);
    back->materialize(k, &h1, &c1, &d1, &l1);
    ASSERT_TRUE(sameBits(h0, h1) && sameBits(c0, c1) && sameBits(d0, d1) && sameBits(l0, l1))
        << "map " << k;
  }
  for (int r = 0; r < g.rows(); r += 7)
    for (int c = 0; c < g.cols(); c += 7)
      ASSERT_EQ(back->occupancy(Index(r, c)), set->occupancy(Index(r, c)));
  for (std::size_t i = 0; i < set->objects().size(); ++i) {
    const auto &a = set->objects()[i], &b = back->objects()[i];
    EXPECT_EQ(a.track_id, b.track_id);
    for (double t = a.model.t_ref; t < a.model.t_ref + 12.0; t += 0.7) {
      EXPECT_EQ(a.model.predict(t), b.model.predict(t));
      EXPECT_EQ(a.model.uncertainty(t), b.model.uncertainty(t));
    }
    for (int k = 0; k < set->mapCount(); ++k)
      EXPECT_EQ(set->placement(a, k).growth, back->placement(b, k).growth);
  }
  const Sole foot{Position(1.f, 0.f), 0.f};
  for (double t = set->stamp(); t <= set->horizon(); t += 0.5)
    EXPECT_EQ(checkFoothold(*back, foot, t, 0.02f).reason,
              checkFoothold(*set, foot, t, 0.02f).reason);
}

TEST(PredictionMapFile, SavesAndLoadsFiles) {
  const auto set = fig5Set();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "predmap_map_file_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "maps.bin").string();
  set->save(path);
  EXPECT_EQ(saved(*PredictionMapSet::load(path)), saved(*set));
  EXPECT_THROW(PredictionMapSet::load((dir / "missing.bin").string()), Error);
  EXPECT_THROW(set->save((dir / "no_such_dir" / "maps.bin").string()), Error);
  EXPECT_THROW(PredictionMapSet::load(dir.string()), Error) << "a directory";
  // A set without dynamic objects (no templates, no placements) round-trips too.
  const auto still = fig5Set(1);
  ASSERT_TRUE(still->objects().empty());
  still->save(path);
  EXPECT_EQ(saved(*PredictionMapSet::load(path)), saved(*still));
  std::filesystem::remove_all(dir);
}

// Every cut of the file, a flipped byte anywhere, a wrong magic or version: each is an
// Error naming what is wrong.
TEST(PredictionMapFile, DamagedFilesAreClearErrors) {
  const std::string bytes = saved(*fig5Set());
  const auto message = [](const std::string& b) {
    try {
      loaded(b);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  EXPECT_NE(message("").find("truncated"), std::string::npos) << message("");
  for (std::size_t cut = 0; cut < bytes.size(); cut += 1 + cut / 3)
    ASSERT_NE(message(bytes.substr(0, cut)), "loaded") << cut;
  ASSERT_NE(message(bytes.substr(0, bytes.size() - 1)), "loaded");
  for (std::size_t at = 0; at < bytes.size(); at += 4999) {
    std::string b = bytes;
    b[at] = static_cast<char>(b[at] ^ 0x5a);
    ASSERT_NE(message(b), "loaded") << at;
  }
  EXPECT_NE(message(bytes + "x").find("hash"), std::string::npos);
  std::string b = bytes;
  b[0] = 'X';
  EXPECT_NE(message(b).find("magic"), std::string::npos) << message(b);
  b = bytes;
  b[8] = 2;  // version 2
  EXPECT_NE(message(b).find("version 2"), std::string::npos) << message(b);
  // Behind a valid hash: fields out of range are still caught.
  b = bytes;
  const std::int32_t maps = 999;
  std::memcpy(&b[32], &maps, 4);  // after magic, version, byte order, t0, dt
  rehash(b);
  EXPECT_NE(message(b).find("maps 999"), std::string::npos) << message(b);
  // Found by the fuzzer: a tiny time step or cell size overflowed the map and column
  // indices of every query.
  b = bytes;
  const double dt = 1e-300;
  std::memcpy(&b[24], &dt, 8);  // after t0
  rehash(b);
  EXPECT_NE(message(b).find("outside [0.001, 60] s"), std::string::npos) << message(b);
  b = bytes;
  const float res = 1e-30f;
  std::memcpy(&b[48], &res, 4);  // after origin x/y
  rehash(b);
  EXPECT_NE(message(b).find("resolution"), std::string::npos) << message(b);
  b = bytes;
  const std::int32_t rows = 1 << 30;
  std::memcpy(&b[52], &rows, 4);  // after maps, inflation, origin x/y, resolution
  rehash(b);
  EXPECT_NE(message(b).find("bad grid"), std::string::npos) << message(b);
  b = bytes;
  const std::uint64_t objects = 1ull << 40;
  std::memcpy(&b[60], &objects, 8);  // after rows, cols
  rehash(b);
  EXPECT_NE(message(b).find("counts out of range"), std::string::npos) << message(b);
}
