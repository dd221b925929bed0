#include "output_files.h"

#include <predmap/common/error.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace predmap_apps {

void writeAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
  // The temporary name keeps the extension (some writers choose a format by it).
  const fs::path p(path);
  const fs::path tmp = p.parent_path() / (".tmp" + std::to_string(::getpid()) + "." + p.filename().string());
  std::error_code ec;
  try {
    write(tmp.string());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, p, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw predmap::Error("cannot write '" + path + "' (" + ec.message() + ")");
  }
}

void writeTextAtomically(const std::string& path, const std::string& text) {
  writeAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw predmap::Error("cannot write '" + path + "'");
  });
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

}  // namespace predmap_apps
