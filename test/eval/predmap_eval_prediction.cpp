// predmap_eval_prediction: how well the motion prediction matches the simulator's true
// trajectories, on the true top views and through the simulated head camera, side by side.
// Usage: predmap_eval_prediction [SCENES] [--observe SECONDS] [--boxes N] [--camera-only]
// [--bars] [--calibration]
//   SCENES         random scenes for ADE / FDE, seeds 1..SCENES (default 100)
//   --observe S    how long each scene is observed before predicting, s (default 0.3, the
//                  paper's Fig. 8 window; longer observations use the whole track)
//   --boxes N      only the first N of the 80 sliding boxes (default 80; the sanitizer test)
//   --camera-only  skip the top-view path
//   --bars         exit 1 unless the camera path meets issue 16's bars: FDE median <= 0.30 m
//                  at 5 s and <= 0.60 m at 10 s, stopping points median <= 0.03 m and worst
//                  <= 0.15 m (every box tracked)
//   --calibration  exit 1 unless the camera path's uncertainty is calibrated (issue 16): the
//                  true position lies within the 2 sigma radius for 95 +- 3% of the tracks at
//                  1, 2 and 5 s
//
// ADE / FDE: each random scene runs through the Pipeline at 30 fps for the observation
// time (0.3 s = 10 frames by default, the paper's Fig. 8 window); then every track of a
// moving object is predicted 1, 2, 5 and 10 s ahead. ADE: mean error over the horizon's
// 0.1 s steps; FDE: the error at the horizon; "within 2 sigma": the share of tracks whose
// true position at the horizon lies within the model's uncertainty radius
// (MotionModel::uncertainty, 2 sigma: 95% if calibrated). The track of a moving object is
// the one that the tracking score assigns to it (the detection holding most of its cells,
// tracking_score.h's rule).
//
// Stopping points: a 0.3 x 0.3 x 0.2 m box slides from (2.5, 0) with friction 0.2-0.6 from
// 0.5-2 m/s in four directions (80 boxes, the MotionPredictor test's set), observed for
// the same time; the error is the distance from the track's predicted position 30 s on to where
// the box comes to rest. PREDMAP_EVAL_VERBOSE=1 prints each box and each track's 10 s FDE.
#include <predmap/common/error.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "eval/camera_path.h"

using namespace predmap;
using predmap_eval::InputPath;

namespace {

constexpr int kPaperWindowFrames = 10;  // 0.3 s at 30 fps, the paper's Fig. 8 window

struct Stats {
  double mean = 0.0, median = 0.0, worst = 0.0;
  std::size_t n = 0;
};

Stats stats(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  for (double x : v) s.mean += x / v.size();
  std::sort(v.begin(), v.end());
  s.median = v[v.size() / 2];
  s.worst = v.back();
  return s;
}

// The track of object i after the last frame: the one assigned to the detection that holds
// most of the object's cells in the true top view; nullptr if none (or it has no model).
const Track* trackOf(const predmap_eval::ScenarioRun& run, std::size_t i) {
  const Pipeline& p = run.pipeline();
  const LabelGrid& truth = run.truth().labels;
  const std::uint32_t label = static_cast<std::uint32_t>(i + 1);
  const Track* best = nullptr;
  std::size_t best_cells = 0;
  for (std::size_t k = 0; k < p.objects().size(); ++k) {
    const Object& o = p.objects()[k];
    std::size_t on = 0;
    for (const Object::Cell& c : o.cells) {
      const Index at(o.cell.row + c.dr, o.cell.col + c.dc);
      on += truth.geometry().contains(at) && truth.data()(at.row, at.col) == label;
    }
    if (2 * on > o.cells.size() && on > best_cells) {
      best_cells = on;
      best = &p.tracker().tracks()[static_cast<std::size_t>(p.tracker().objectTracks()[k])];
    }
  }
  return best && best->model.valid() ? best : nullptr;
}

struct Horizons {
  static constexpr int kCount = 4;
  const double seconds[kCount] = {1.0, 2.0, 5.0, 10.0};
  std::vector<double> ade[kCount], fde[kCount];
  std::vector<double> fde_by_motion[2][kCount];  // [sliding, rolling]
  std::size_t inside[kCount] = {};  // tracks whose truth lies within the uncertainty radius
};

void predictRandomScenes(int scenes, int window_frames, InputPath path, Horizons& out) {
  for (int seed = 1; seed <= scenes; ++seed) {
    const sim::Scenario sc = sim::randomScenario(static_cast<std::uint32_t>(seed));
    predmap_eval::ScenarioRun run(sc, path);
    double t = 0.0;
    for (int k = 0; k < window_frames; ++k)
      run.step(t = k / 30.0, static_cast<std::uint32_t>(seed * 1000 + k));
    for (std::size_t i = 0; i < sc.scene.objects.size(); ++i) {
      if (sc.scene.objects[i].motion.type == sim::Motion::Type::Static) continue;
      const Track* track = trackOf(run, i);
      if (!track) continue;
      for (int h = 0; h < Horizons::kCount; ++h) {
        double sum = 0.0, last = 0.0;
        int steps = 0;
        for (double dt = 0.1; dt <= out.seconds[h] + 1e-9; dt += 0.1, ++steps) {
          last =
              (track->model.predict(t + dt) - run.simulation().state(i, t + dt).position.head<2>())
                  .norm();
          sum += last;
        }
        out.ade[h].push_back(sum / steps);
        out.fde[h].push_back(last);
        out.fde_by_motion[sc.scene.objects[i].motion.type == sim::Motion::Type::Rolling][h]
            .push_back(last);
        out.inside[h] += last <= track->model.uncertainty(t + out.seconds[h]);
        if (std::getenv("PREDMAP_EVAL_VERBOSE"))
          std::fprintf(
              stderr,
              "%s seed %d object %zu (%s): model %d (prior %d), FDE %.0f s %.3f m (2 sigma %.3f "
              "m)\n",
              predmap_eval::pathName(path), seed, i,
              sc.scene.objects[i].motion.type == sim::Motion::Type::Rolling ? "ball" : "box",
              static_cast<int>(track->model.kind), static_cast<int>(track->model.physics),
              out.seconds[h], last, track->model.uncertainty(t + out.seconds[h]));
      }
    }
  }
}

sim::Scenario slidingBoxScenario(const Eigen::Vector2f& velocity, float mu) {
  sim::Scenario sc = sim::fig5Scenario();  // the default head camera and grid
  sc.name = "sliding box";
  sc.scene.objects.clear();
  sim::Primitive box = sim::Primitive::box({2.5f, 0.f, 0.1f}, {0.3f, 0.3f, 0.2f});
  box.motion = sim::Motion::sliding(velocity, mu);
  sc.scene.objects.push_back(box);
  return sc;
}

// Stopping-point errors of the first `boxes` of the 80 boxes; boxes whose track was lost
// count as misses.
std::vector<double> stoppingPoints(InputPath path, int window_frames, int boxes, int& lost) {
  std::vector<double> errors;
  lost = 0;
  std::uint32_t seed = 1;
  for (float mu : {0.2f, 0.3f, 0.4f, 0.5f, 0.6f})
    for (float v : {0.5f, 1.f, 1.5f, 2.f})
      for (float heading : {0.f, 1.f, 2.5f, 4.f}) {
        if (static_cast<int>(seed) > boxes) return errors;
        const sim::Scenario sc =
            slidingBoxScenario(v * Eigen::Vector2f(std::cos(heading), std::sin(heading)), mu);
        predmap_eval::ScenarioRun run(sc, path);
        double t = 0.0;
        for (int k = 0; k < window_frames; ++k) run.step(t = k / 30.0, seed * 1000 + k);
        ++seed;
        const Track* track = trackOf(run, 0);
        if (!track) {
          ++lost;
          continue;
        }
        const Eigen::Vector2f rest = run.simulation().state(0, 30.0).position.head<2>();
        errors.push_back((track->model.predict(30.0) - rest).norm());
        if (std::getenv("PREDMAP_EVAL_VERBOSE"))
          std::fprintf(stderr,
                       "%s mu %.1f v %.1f heading %.1f: model %d (prior %d), deceleration %.2f "
                       "m/s^2 (true %.2f), error %.3f m\n",
                       predmap_eval::pathName(path), mu, v, heading,
                       static_cast<int>(track->model.kind), static_cast<int>(track->model.physics),
                       -2.0 * track->model.half_acceleration, mu * sim::Simulation::kGravity,
                       errors.back());
        if (std::getenv("PREDMAP_EVAL_VERBOSE") && errors.back() > 0.15)
          for (const TrackSample& s : track->history)
            std::fprintf(stderr, "  %.3f %.4f %.4f  truth %.4f\n", s.stamp, s.position.x(),
                         s.position.y(), run.simulation().state(0, s.stamp).position.x());
      }
  return errors;
}

}  // namespace

int main(int argc, char** argv) {
  int scenes = 100, window_frames = kPaperWindowFrames, boxes = 80;
  bool camera_only = false, bars = false, calibration = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--camera-only"))
      camera_only = true;
    else if (!std::strcmp(argv[i], "--observe") && i + 1 < argc) {
      char* end = nullptr;
      const double seconds = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end || !(seconds >= 0.1 && seconds <= 5.0)) {
        std::fprintf(stderr, "predmap_eval_prediction: --observe must be in [0.1, 5] s, got '%s'\n",
                     argv[i]);
        return 2;
      }
      window_frames = static_cast<int>(std::lround(seconds * 30.0));
    } else if (!std::strcmp(argv[i], "--boxes") && i + 1 < argc) {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end || n < 0 || n > 80) {
        std::fprintf(stderr, "predmap_eval_prediction: --boxes must be in [0, 80], got '%s'\n",
                     argv[i]);
        return 2;
      }
      boxes = static_cast<int>(n);
    } else if (!std::strcmp(argv[i], "--bars"))
      bars = true;
    else if (!std::strcmp(argv[i], "--calibration"))
      calibration = true;
    else {
      char* end = nullptr;
      const long n = std::strtol(argv[i], &end, 10);
      if (end == argv[i] || *end || n <= 0 || n > 100000) {
        std::fprintf(
            stderr, "predmap_eval_prediction: SCENES must be an integer in [1, 100000], got '%s'\n",
            argv[i]);
        return 2;
      }
      scenes = static_cast<int>(n);
    }
  }
  std::vector<InputPath> paths = {InputPath::TopView, InputPath::Camera};
  if (camera_only) paths = {InputPath::Camera};
  try {
    const double observed = window_frames / 30.0;
    std::printf(
        "ADE / FDE over random scenes 1..%d, %.1f s observed at 30 fps (camera: 640 x 480, noise "
        "0.002 z^2)\n",
        scenes, observed);
    std::printf(
        "| horizon | path | tracks | ADE median | FDE median | FDE mean | FDE median boxes / balls "
        "| within 2 sigma |\n"
        "|---|---|---|---|---|---|---|---|\n");
    std::vector<Horizons> results(paths.size());
    for (std::size_t p = 0; p < paths.size(); ++p)
      predictRandomScenes(scenes, window_frames, paths[p], results[p]);
    const Horizons& camera_fde = results.back();  // the camera path is always the last
    for (int h = 0; h < Horizons::kCount; ++h)
      for (std::size_t p = 0; p < paths.size(); ++p) {
        const Stats a = stats(results[p].ade[h]), f = stats(results[p].fde[h]);
        const Stats boxes = stats(results[p].fde_by_motion[0][h]),
                    balls = stats(results[p].fde_by_motion[1][h]);
        std::printf(
            "| %.0f s | %s | %zu | %.3f m | %.3f m | %.3f m | %.3f / %.3f m (%zu / %zu) | %.1f%% "
            "|\n",
            results[p].seconds[h], predmap_eval::pathName(paths[p]), f.n, a.median, f.median,
            f.mean, boxes.median, balls.median, boxes.n, balls.n,
            100.0 * results[p].inside[h] / std::max<std::size_t>(1, f.n));
      }
    std::printf(
        "\nStopping points of %d sliding boxes (friction 0.2-0.6, 0.5-2 m/s), %.1f s observed\n",
        boxes, observed);
    std::printf("| path | boxes tracked | median | worst |\n|---|---|---|---|\n");
    Stats camera;
    for (InputPath path : paths) {
      int lost = 0;
      const Stats s = stats(stoppingPoints(path, window_frames, boxes, lost));
      std::printf("| %s | %zu / %zu | %.3f m | %.3f m |\n", predmap_eval::pathName(path), s.n,
                  s.n + lost, s.median, s.worst);
      if (path == InputPath::Camera) camera = s;
      if (path == InputPath::Camera && lost > 0)
        camera.worst = INFINITY;  // a lost box misses the bar
    }
    int status = 0;
    for (int h = 0; calibration && h < 3; ++h) {  // 1, 2 and 5 s
      const double share =
          100.0 * camera_fde.inside[h] / std::max<std::size_t>(1, camera_fde.fde[h].size());
      if (!(share >= 92.0 && share <= 98.0)) {
        std::fprintf(stderr,
                     "camera: %.1f%% of the tracks within 2 sigma at %.0f s (bar 95 +- 3%%)\n",
                     share, camera_fde.seconds[h]);
        status = 1;
      }
    }
    if (bars) {
      const double fde5 = stats(camera_fde.fde[2]).median, fde10 = stats(camera_fde.fde[3]).median;
      if (!(fde5 <= 0.30 && fde10 <= 0.60 && camera.median <= 0.03 && camera.worst <= 0.15)) {
        std::fprintf(stderr,
                     "camera: FDE median %.3f m at 5 s (bar 0.30), %.3f m at 10 s (bar 0.60); "
                     "stopping points median "
                     "%.3f m (bar 0.03), worst %.3f m (bar 0.15)\n",
                     fde5, fde10, camera.median, camera.worst);
        status = 1;
      }
    }
    return status;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "predmap_eval_prediction: %s\n", e.what());
    return 2;
  }
}
