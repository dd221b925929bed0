// predmap_eval_tracking: MOTA and identity switches of the Pipeline's tracking against the
// simulator's truth, on the true top views and through the simulated head camera, side by
// side.
// PREDMAP_EVAL_VERBOSE=1 prints every miss, false positive and switch to stderr;
// PREDMAP_EVAL_MAPS=1 with it draws each false positive's cells against the truth.
// Usage: predmap_eval_tracking [--seconds S] [--fps F] [--drop P] [--random N] [--noise SIGMA]
//        [--first-seed N] [--presets LIST] [--camera-only] [--survey] [--walking]
//        [--min-mota M] [--max-switches K]
// Scenarios: the presets (comma-separated, default crossing,fig5,gap,oncoming; 'none') and
// N random scenes from seed N0 (--first-seed, default 1; N default 4), S seconds
// each (default 4) at F fps (default 30), each frame after the first lost with
// probability P (default 0, from a fixed seed). The camera path renders 640 x 480 clouds
// with depth noise SIGMA z^2 (default 0.002) and runs the Pipeline from them with its
// online global map. Scoring: tracking_score.h ("still moving": the frames in which an
// object that never moves is found with a dynamic track; "unseen": detections on an object
// out of sight, which the map remembers, neither hits nor false positives). --survey: each
// scenario's survey instead (sim::surveyScene, surveyPoseAt: its static objects, seen by its
// camera circling the grid once over the S seconds, as a robot turning its head), where every
// dynamic track is a false one. --walking: the camera moves as the scenario's head camera
// does (Scenario::cameraPoseAt: the walk preset's robot walks its 6 m hall; the others'
// cameras stand) and the grid follows it (PipelineConfig::follow), as `predmap_process
// --follow` runs a walking robot's recording. The bars (--min-mota, --max-switches) apply to the
// camera path's totals and make it a test: exit 1 when missed.
#include <predmap/common/error.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "eval/camera_path.h"
#include "eval/tracking_score.h"

using namespace predmap;
using predmap_eval::InputPath;
using predmap_eval::TrackingScore;

namespace {

struct Options {
  double seconds = 4.0, fps = 30.0, drop = 0.0, min_mota = -1.0;
  int random = 4, first_seed = 1, max_switches = -1;
  float noise = 0.002f;
  bool camera_only = false, survey = false, walking = false;
  std::vector<std::string> presets = {"crossing", "fig5", "gap", "oncoming"};
};

double number(int argc, char** argv, int& i, double lo, double hi) {
  if (i + 1 >= argc) throw Error(std::string(argv[i]) + " needs a value");
  char* end = nullptr;
  const double v = std::strtod(argv[++i], &end);
  if (end == argv[i] || *end || !(v >= lo && v <= hi))
    throw Error(std::string(argv[i - 1]) + " must be a number in [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "], got '" + argv[i] + "'");
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds")
      o.seconds = number(argc, argv, i, 0.1, 60.0);
    else if (a == "--fps")
      o.fps = number(argc, argv, i, 1.0, 120.0);
    else if (a == "--drop")
      o.drop = number(argc, argv, i, 0.0, 0.9);
    else if (a == "--random")
      o.random = static_cast<int>(number(argc, argv, i, 0, 10000));
    else if (a == "--first-seed")
      o.first_seed = static_cast<int>(number(argc, argv, i, 1, 1e6));
    else if (a == "--noise")
      o.noise = static_cast<float>(number(argc, argv, i, 0.0, 0.1));
    else if (a == "--min-mota")
      o.min_mota = number(argc, argv, i, -1e9, 1.0);
    else if (a == "--max-switches")
      o.max_switches = static_cast<int>(number(argc, argv, i, 0, 1e9));
    else if (a == "--camera-only")
      o.camera_only = true;
    else if (a == "--survey")
      o.survey = true;
    else if (a == "--walking")
      o.walking = true;
    else if (a == "--presets") {
      if (i + 1 >= argc) throw Error("--presets needs a comma-separated list (or 'none')");
      o.presets.clear();
      std::string list = argv[++i], name;
      for (std::size_t start = 0; start <= list.size();) {
        const std::size_t end = std::min(list.find(',', start), list.size());
        name = list.substr(start, end - start);
        if (name != "none") o.presets.push_back(name);
        start = end + 1;
      }
    } else
      throw Error("unknown option '" + a + "'");
  }
  if (o.survey && o.walking) throw Error("choose --survey or --walking, not both");
  return o;
}

TrackingScore run(const sim::Scenario& scenario, InputPath path, const Options& o) {
  sim::Scenario sc = scenario;
  if (o.survey) sc.scene = sim::surveyScene(scenario);
  predmap::PipelineConfig config;
  config.follow.enabled = o.walking;
  predmap_eval::ScenarioRun run(sc, path, o.noise, config);
  const int frames = static_cast<int>(o.seconds * o.fps);
  const bool verbose = std::getenv("PREDMAP_EVAL_VERBOSE") != nullptr;
  predmap_eval::TrackingScorer scorer(20, verbose);
  std::vector<char> still;
  for (const sim::Primitive& p : sc.scene.objects)
    still.push_back(p.motion.type == sim::Motion::Type::Static);
  scorer.setStill(still);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k <= frames; ++k) {
    if (k > 0 && u(rng) < o.drop) continue;
    if (o.survey) run.setCameraPose(sim::surveyPoseAt(scenario, k / (frames + 1.0)));
    if (o.walking) run.setCameraPose(sc.cameraPoseAt(k / o.fps));
    if (verbose)
      std::fprintf(stderr, "%s %s t = %.3f\n", sc.name.c_str(), predmap_eval::pathName(path),
                   k / o.fps);
    run.step(k / o.fps, static_cast<std::uint32_t>(k + 1));
    scorer.frame(run.truth().labels, run.visibleCells(), run.pipeline().objects(),
                 run.pipeline().tracker());
  }
  return scorer.score();
}

void printRow(const std::string& name, const TrackingScore* s, int paths) {
  std::printf("| %s |", name.c_str());
  for (int p = 0; p < paths; ++p)
    std::printf(" %d | %d | %d | %d | %.3f | %d / %d | %d |", s[p].gt, s[p].misses,
                s[p].false_positives, s[p].switches, s[p].mota(), s[p].still_moving, s[p].still,
                s[p].unseen);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    std::vector<sim::Scenario> scenes;
    for (const std::string& name : o.presets) {
      if (name == "random") throw Error("--presets: random scenes come from --random");
      scenes.push_back(sim::scenarioByName(name));  // throws naming an unknown one
    }
    for (int seed = o.first_seed; seed < o.first_seed + o.random; ++seed) {
      scenes.push_back(sim::randomScenario(static_cast<std::uint32_t>(seed)));
      scenes.back().name += " " + std::to_string(seed);
    }
    std::vector<InputPath> paths = {InputPath::TopView, InputPath::Camera};
    if (o.camera_only) paths = {InputPath::Camera};
    const int np = static_cast<int>(paths.size());
    std::printf(
        "%.1f s per scenario at %.1f fps, %.0f%% of frames dropped; camera noise %.4f z^2%s\n",
        o.seconds, o.fps, 100 * o.drop, o.noise,
        o.survey    ? "; surveys: the static objects, the camera circling the grid once"
        : o.walking ? "; the camera walking, the grid following it"
                    : "");
    std::printf("| scenario |");
    for (InputPath p : paths) {
      const char* n = predmap_eval::pathName(p);
      std::printf(" %s: objects | misses | false pos. | switches | MOTA | still moving | unseen |",
                  n);
    }
    std::printf("\n|---|");
    for (int p = 0; p < np; ++p) std::printf("---|---|---|---|---|---|---|");
    std::printf("\n");
    TrackingScore total[2];
    for (const sim::Scenario& sc : scenes) {
      TrackingScore s[2];
      for (int p = 0; p < np; ++p) total[p] += s[p] = run(sc, paths[p], o);
      printRow(sc.name, s, np);
      std::fflush(stdout);
    }
    printRow("all", total, np);
    const TrackingScore& cam = total[np - 1];
    bool ok = true;
    if (o.min_mota > -1.0 && cam.mota() < o.min_mota) {
      std::fprintf(stderr, "camera MOTA %.3f < %.3f\n", cam.mota(), o.min_mota);
      ok = false;
    }
    if (o.max_switches >= 0 && cam.switches > o.max_switches) {
      std::fprintf(stderr, "camera identity switches %d > %d\n", cam.switches, o.max_switches);
      ok = false;
    }
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "predmap_eval_tracking: %s\n", e.what());
    return 2;
  }
}
