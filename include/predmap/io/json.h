#pragma once
/// \file json.h
/// \brief The pieces every JSON file predmap writes is made of (segments.json, plan.json,
/// ground_truth.json): numbers that are not finite written as null (JSON has no NaN or
/// infinity), strings quoted and escaped, arrays of numbers.
#include <ostream>
#include <string>

namespace predmap {

/// A number for a JSON stream: `out << JsonNumber{x}` writes x, or null when x is NaN or
/// infinite.
struct JsonNumber {
  double value;
};
std::ostream& operator<<(std::ostream& out, JsonNumber n);

/// text as a JSON string literal: quoted, with '"', '\\' and control characters escaped.
std::string jsonString(const std::string& text);

/// The first n elements of v (anything with operator[] giving numbers) as a JSON array of
/// JsonNumbers: [1, null, 2.5].
template <typename V>
void writeJsonArray(std::ostream& out, const V& v, int n) {
  out << '[';
  for (int i = 0; i < n; ++i) out << (i ? ", " : "") << JsonNumber{static_cast<double>(v[i])};
  out << ']';
}

}  // namespace predmap
