#include "input_files.h"

#include <predmap/common/error.h>

#include <algorithm>

namespace fs = std::filesystem;

namespace predmap_apps {

bool isDirectory(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && !ec;
}

bool isRegularFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec) && !ec;
}

std::vector<fs::path> pcdFilesIn(const std::string& dir, const std::string& option) {
  const std::string what = option + " '" + dir.substr(0, 200) + "'";
  if (!isDirectory(dir)) throw predmap::Error(what + " is not a directory");
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".pcd") files.push_back(it->path());
  if (ec) throw predmap::Error(what + " cannot be listed (" + ec.message() + ")");
  std::sort(files.begin(), files.end());
  if (files.empty()) throw predmap::Error(what + " holds no .pcd files");
  return files;
}

}  // namespace predmap_apps
