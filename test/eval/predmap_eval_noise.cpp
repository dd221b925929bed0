// predmap_eval_noise: the paper's noise-robustness protocol over many maps.
// Usage: predmap_eval_noise [MAPS] [SIGMA_CM ...] [--random] [--first K] [name=value ...]
//   (default 10000 maps, 1.0 to 3.0 cm; --random: map k is random scene k (its own
//    objects, boxes and cylinders from 0.16 m across) instead of fig5 with noise seed k;
//    name=value sets a PlanarSegmentation parameter: seed, grow, slope (degrees),
//    deviation (m), min_cells, attach (m), plateau_cells, plateau_step (m), plateau_reach
//    (m), plateau_share, plateau_tilt (degrees), coplanar (ratio), coplanar_floor (m),
//    on_plane (ratio);
//    --first K: the maps are K .. K + MAPS - 1 (default 1); PREDMAP_EVAL_VERBOSE=1 prints
//    every failure)
// Prints, per sigma, how many maps were robustly segmented and the first failure reasons.
#include "noise_robustness.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

int main(int argc, char** argv) {
  const int maps = argc > 1 ? std::atoi(argv[1]) : 10000;
  std::vector<float> sigmas;
  predmap::PlanarSegmentation::Parameters p;
  bool random = false;
  int first = 1;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--random") == 0) {
      random = true;
      continue;
    }
    if (std::strcmp(argv[i], "--first") == 0 && i + 1 < argc) {
      first = std::atoi(argv[++i]);
      continue;
    }
    const char* eq = std::strchr(argv[i], '=');
    if (!eq) {
      sigmas.push_back(static_cast<float>(std::atof(argv[i])));
      continue;
    }
    const std::string name(argv[i], static_cast<std::size_t>(eq - argv[i]));
    const float v = static_cast<float>(std::atof(eq + 1));
    if (name == "seed")
      p.seed_angle_deg = v;
    else if (name == "grow")
      p.grow_angle_deg = v;
    else if (name == "slope")
      p.max_slope_deg = v;
    else if (name == "deviation")
      p.max_deviation = v;
    else if (name == "min_cells")
      p.min_planar_cells = static_cast<int>(v);
    else if (name == "attach")
      p.attach_tolerance = v;
    else if (name == "plateau_cells")
      p.min_plateau_cells = static_cast<int>(v);
    else if (name == "plateau_step")
      p.plateau_step = v;
    else if (name == "plateau_reach")
      p.plateau_reach = v;
    else if (name == "plateau_share")
      p.plateau_rim_share = v;
    else if (name == "plateau_tilt")
      p.plateau_max_tilt_deg = v;
    else if (name == "coplanar")
      p.coplanar_ratio = v;
    else if (name == "coplanar_floor")
      p.coplanar_floor = v;
    else if (name == "on_plane")
      p.on_plane_ratio = v;
    else {
      std::fprintf(stderr, "predmap_eval_noise: unknown parameter '%s'\n", name.c_str());
      return 2;
    }
  }
  if (sigmas.empty()) sigmas = {1.0f, 1.5f, 2.0f, 2.5f, 3.0f};
  if (maps <= 0 || first < 1) {
    std::fprintf(stderr, "predmap_eval_noise: MAPS = %d must be > 0, --first %d >= 1\n", maps,
                 first);
    return 2;
  }
  const bool verbose = std::getenv("PREDMAP_EVAL_VERBOSE") != nullptr;
  predmap_eval::NoiseRobustness fig5(p);
  std::printf("sigma_cm robust maps share failures\n");
  for (const float s : sigmas) {
    int ok = 0;
    std::map<std::string, int> reasons;
    for (int k = 0; k < maps; ++k) {
      const auto seed = static_cast<std::uint32_t>(k + first);
      std::string why, detail;
      bool robust;
      if (random) {
        predmap_eval::NoiseRobustness scene(predmap::sim::randomScenario(seed), p);
        robust = scene.robust(s * 0.01f, seed, &why, &detail);
      } else {
        robust = fig5.robust(s * 0.01f, seed, &why, &detail);
      }
      if (robust) {
        ++ok;
      } else {
        ++reasons[why];
        if (verbose)
          std::printf("  sigma %.2f map %u: %s: %s\n", s, seed, why.c_str(), detail.c_str());
      }
    }
    std::printf("%.2f %d %d %.4f", s, ok, maps, static_cast<double>(ok) / maps);
    for (const auto& [why, n] : reasons) std::printf(" [%s: %d]", why.c_str(), n);
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}
