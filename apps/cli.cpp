#include "cli.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace predmap_apps {

namespace {
std::string range(double min, double max) {
  std::ostringstream s;
  s << "[" << min << ", " << max << "]";
  return s.str();
}
}  // namespace

double parseNumber(const std::string& option, const std::string& text, double min, double max) {
  const std::string what = option + " = '" + text.substr(0, 40) + "'";
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  const bool space = !text.empty() && std::isspace(static_cast<unsigned char>(text[0]));
  if (text.empty() || space || *end != '\0' || end != text.c_str() + text.size())
    throw predmap::Error(what + " is not a number");
  if (!std::isfinite(v) || errno == ERANGE) throw predmap::Error(what + " is not a finite number");
  if (!(v >= min && v <= max)) throw predmap::Error(what + " is outside " + range(min, max));
  return v;
}

long long parseInteger(const std::string& option, const std::string& text, long long min,
                       long long max) {
  const double v = parseNumber(option, text, static_cast<double>(min), static_cast<double>(max));
  if (v != std::floor(v))
    throw predmap::Error(option + " = '" + text.substr(0, 40) + "' is not a whole number");
  return static_cast<long long>(v);  // in range: checked above against min and max
}

const std::string& ArgReader::value(const std::string& option) {
  if (done()) throw predmap::Error(option + " needs a value");
  return next();
}

std::vector<double> ArgReader::numbers(const std::string& option, int n, double min, double max) {
  std::vector<std::string> parts;
  if (!done() && args_[i_].find(',') != std::string::npos) {
    std::stringstream s(next());
    for (std::string p; std::getline(s, p, ',');) parts.push_back(p);
  } else {
    for (int k = 0; k < n && !done(); ++k) parts.push_back(next());
  }
  if (static_cast<int>(parts.size()) != n)
    throw predmap::Error(option + " needs " + std::to_string(n) + " values");
  std::vector<double> v;
  v.reserve(parts.size());
  for (const auto& p : parts) v.push_back(parseNumber(option, p, min, max));
  return v;
}

bool wantsHelp(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "-h") || !std::strcmp(argv[i], "--help")) return true;
  return false;
}

}  // namespace predmap_apps
