#include "output_files.h"

#include <predmap/common/error.h>

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace predmap_apps {

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string& tmp)>& write) {
  // The temporary name keeps the extension (some writers choose a format by it).
  const fs::path p(path);
  const fs::path tmp =
      p.parent_path() / (".tmp" + std::to_string(::getpid()) + "." + p.filename().string());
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

}  // namespace predmap_apps
