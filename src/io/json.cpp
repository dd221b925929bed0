#include <predmap/io/json.h>

#include <cmath>
#include <cstdio>

namespace predmap {

std::ostream& operator<<(std::ostream& out, JsonNumber n) {
  if (std::isfinite(n.value)) return out << n.value;
  return out << "null";
}

std::string jsonString(const std::string& text) {
  std::string s = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      s += '\\';
      s += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      s += buf;
    } else {
      s += ch;
    }
  }
  return s + "\"";
}

}  // namespace predmap
