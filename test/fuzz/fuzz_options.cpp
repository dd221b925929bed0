// libFuzzer target: the four programs' option parsers on arbitrary argument vectors. The
// first byte picks the parser, the rest splits at NUL bytes into argv. Only
// predmap::Error may come out.
#include "plan_options.h"
#include "process_options.h"
#include "sim_options.h"
#include "viewer_options.h"

#include <predmap/common/error.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::string> args{"program"};
  std::string current;
  for (std::size_t i = 1; i < size && args.size() < 40; ++i) {
    if (data[i] == 0) {
      args.push_back(current);
      current.clear();
    } else {
      current += static_cast<char>(data[i]);
    }
  }
  args.push_back(current);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int argc = static_cast<int>(args.size());
  try {
    switch (data[0] % 4) {
      case 0: {
        predmap_apps::Options o;
        predmap_apps::parseProcessOptions(argc, argv.data(), o);
        break;
      }
      case 1: predmap_apps::parseSimOptions(argc, argv.data()); break;
      case 2: predmap_apps::parsePlanOptions(argc, argv.data()); break;
      default: predmap_apps::parseViewerOptions(argc, argv.data()); break;
    }
  } catch (const predmap::Error&) {}
  return 0;
}
