#pragma once
/// \file fnv1a.h
/// \brief The 64-bit FNV-1a hash that ends a saved PredictionMapSet (prediction_map_set.h):
/// one definition for the loader, and for tests and fuzzers that rewrite a file's hash.
#include <cstddef>
#include <cstdint>

namespace predmap::detail {

inline std::uint64_t fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace predmap::detail
