#pragma once
// predmap_sim's command line.
#include <string>

namespace predmap_apps {

struct SimOptions {
  std::string scenario, out;
  int frames = 0;
  float fps = 30.f, noise = 0.f, dropout = 0.f, quantize = 0.f;
  unsigned seed = 1;
  bool qvga = false;
  bool survey = false;  ///< the static scene from a camera walking around the grid
};

/// Parses argv (help is handled before). Throws predmap::Error naming the option for
/// unknown options, bad or out-of-range numbers and missing required options.
SimOptions parseSimOptions(int argc, char** argv);

}  // namespace predmap_apps
