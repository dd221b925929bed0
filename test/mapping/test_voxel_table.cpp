// VoxelTable (GlobalMap's measured heights per voxel) against std::map under random
// insertions, lookups and erasures, dense and sparse key sets, through its growth.
#include "mapping/voxel_table.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <tuple>

namespace {

using Key = std::tuple<int, int, int>;

octomap::OcTreeKey key(const Key& k) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(std::get<0>(k)),
                            static_cast<octomap::key_type>(std::get<1>(k)),
                            static_cast<octomap::key_type>(std::get<2>(k)));
}

// The table holds exactly the reference's entries.
void expectSame(const predmap::detail::VoxelTable<int>& table, const std::map<Key, int>& ref) {
  ASSERT_EQ(table.size(), ref.size());
  std::size_t seen = 0;
  table.forEach([&](const octomap::OcTreeKey& k, const int& v) {
    const auto it = ref.find({k[0], k[1], k[2]});
    ASSERT_NE(it, ref.end());
    EXPECT_EQ(v, it->second);
    ++seen;
  });
  EXPECT_EQ(seen, ref.size());
  for (const auto& [k, v] : ref) {
    const int* found = table.find(key(k));
    ASSERT_NE(found, nullptr);
    EXPECT_EQ(*found, v);
  }
}

}  // namespace

TEST(VoxelTable, AgreesWithAnOrderedMapUnderRandomInsertionsAndErasures) {
  // A dense cube of keys (a map's surface: neighbours share the table's blocks, runs of
  // occupied slots) and keys spread over the whole key range.
  for (const int span : {24, 65535}) {
    SCOPED_TRACE("span " + std::to_string(span));
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> coord(32768 - span / 2, 32768 + span / 2 - 1);
    predmap::detail::VoxelTable<int> table;
    std::map<Key, int> ref;
    EXPECT_EQ(table.find(key({1, 2, 3})), nullptr);
    EXPECT_FALSE(table.erase(key({1, 2, 3})));
    for (int step = 0; step < 60000; ++step) {
      const Key k{coord(rng), coord(rng), coord(rng)};
      const int op = static_cast<int>(rng() % 10);
      if (op < 6) {  // insert or update
        table[key(k)] += step;
        ref[k] += step;
      } else if (op < 9) {  // erase
        EXPECT_EQ(table.erase(key(k)), ref.erase(k) == 1);
      } else {  // look up
        const int* found = table.find(key(k));
        const auto it = ref.find(k);
        ASSERT_EQ(found != nullptr, it != ref.end());
        if (found) {
          EXPECT_EQ(*found, it->second);
        }
      }
      if (step % 10000 == 9999) expectSame(table, ref);
    }
    expectSame(table, ref);
    // Empty it again, in key order: every backward shift leaves the rest findable.
    for (auto it = ref.begin(); it != ref.end();) {
      ASSERT_TRUE(table.erase(key(it->first)));
      it = ref.erase(it);
      if (ref.size() % 1000 == 0) expectSame(table, ref);
    }
    EXPECT_EQ(table.size(), 0u);
  }
}

TEST(VoxelTable, KeysAtTheRangesEndsAreDistinct) {
  predmap::detail::VoxelTable<int> table;
  const int ends[] = {0, 1, 65534, 65535};
  int n = 0;
  for (int x : ends)
    for (int y : ends)
      for (int z : ends) table[key({x, y, z})] = ++n;
  EXPECT_EQ(table.size(), 64u);
  n = 0;
  for (int x : ends)
    for (int y : ends)
      for (int z : ends) {
        const int* v = table.find(key({x, y, z}));
        ASSERT_NE(v, nullptr);
        EXPECT_EQ(*v, ++n);
      }
}
