#include "input_files.h"

#include <predmap/common/error.h>

#include <algorithm>
#include <cctype>
#include <cstdint>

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

namespace {
// Days from 1970-01-01 to y-m-d of the proleptic Gregorian calendar (H. Hinnant's
// days_from_civil): stamps across midnight, month and year ends stay in order.
std::int64_t daysFromCivil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

// Seconds since 1970 of the first `YYYYMMDDTHHMMSS[.ffffff]` in name (no time zone: only
// differences are used); false if there is none or its fields are out of range.
bool isoStamp(const std::string& name, double& seconds) {
  const auto digits = [&](std::size_t at, std::size_t n) {
    for (std::size_t k = at; k < at + n; ++k)
      if (k >= name.size() || !std::isdigit(static_cast<unsigned char>(name[k]))) return false;
    return true;
  };
  for (std::size_t t = name.find('T'); t != std::string::npos; t = name.find('T', t + 1)) {
    if (t < 8 || !digits(t - 8, 8) || !digits(t + 1, 6)) continue;
    const auto field = [&](std::size_t at, std::size_t n) { return std::stoi(name.substr(at, n)); };
    const int y = field(t - 8, 4), mo = field(t - 4, 2), d = field(t - 2, 2);
    const int h = field(t + 1, 2), mi = field(t + 3, 2), s = field(t + 5, 2);
    if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || s > 60) continue;
    double fraction = 0.0;
    std::size_t f = t + 7;
    if (f < name.size() && (name[f] == '.' || name[f] == ',')) {
      double scale = 0.1;
      for (++f; f < name.size() && std::isdigit(static_cast<unsigned char>(name[f])); ++f)
        fraction += scale * (name[f] - '0'), scale *= 0.1;
    }
    seconds = static_cast<double>(daysFromCivil(y, mo, d)) * 86400.0 + h * 3600.0 + mi * 60.0 + s +
              fraction;
    return true;
  }
  return false;
}
}  // namespace

std::vector<double> stampsFromFileNames(const std::vector<fs::path>& files) {
  std::vector<double> stamps;
  for (const fs::path& f : files) {
    double t = 0.0;
    if (!isoStamp(f.stem().string(), t) || (!stamps.empty() && !(t > stamps.back()))) return {};
    stamps.push_back(t);
  }
  const double first = stamps.empty() ? 0.0 : stamps.front();
  for (double& t : stamps) t -= first;
  return stamps;
}

}  // namespace predmap_apps
