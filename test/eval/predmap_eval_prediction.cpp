// predmap_eval_prediction: ADE / FDE of the motion prediction against the simulator's
// true trajectories.
// Usage: predmap_eval_prediction [SCENES]   (random scenes, seeds 1..SCENES; default 100)
// Each scene's true height grids go through median, normals, segmentation, detection and
// the tracker at 30 fps for 0.3 s (10 frames, the paper's Fig. 8 window); then every track
// of a moving object is predicted 1, 2, 5 and 10 s ahead. ADE: mean error over the
// horizon's 0.1 s steps; FDE: the error at the horizon. Tracks are matched to objects by
// their centroid (within 0.1 m) at the last frame.
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>
#include <predmap/tracking/object_detection.h>
#include <predmap/tracking/object_tracker.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace predmap;

int main(int argc, char** argv) {
  const int scenes = argc > 1 ? std::atoi(argv[1]) : 100;
  if (scenes <= 0) {
    std::fprintf(stderr, "predmap_eval_prediction: SCENES = %d must be > 0\n", scenes);
    return 2;
  }
  const double horizons[4] = {1.0, 2.0, 5.0, 10.0};
  std::vector<double> ade[4], fde[4];
  for (int seed = 1; seed <= scenes; ++seed) {
    const sim::Scenario sc = sim::randomScenario(static_cast<std::uint32_t>(seed));
    const sim::Simulation sim(sc.scene);
    MedianFilter3x3 median;
    GridNormals normals;
    PlanarSegmentation segmentation;
    ObjectDetection detection;
    ObjectTracker tracker;
    HeightGrid filtered;
    NormalGrid n;
    SegmentationResult seg;
    std::vector<Object> objects;
    double t = 0.0;
    for (int k = 0; k < 10; ++k) {
      t = k / 30.0;
      median.filter(sim::renderTopView(sim.sceneAt(t), sc.grid).heights, filtered);
      normals.compute(filtered, n);
      segmentation.segment(filtered, n, seg);
      detection.detect(filtered, seg, t, objects);
      tracker.update(objects, t);
    }
    for (std::size_t i = 0; i < sc.scene.objects.size(); ++i) {
      if (sc.scene.objects[i].motion.type == sim::Motion::Type::Static) continue;
      const Eigen::Vector2f now = sim.state(i, t).position.head<2>();
      const Track* match = nullptr;
      for (const Track& tr : tracker.tracks())
        if (tr.unseen == 0 && (tr.last.centroid.head<2>() - now).norm() < 0.1f) match = &tr;
      if (!match || !match->model.valid()) continue;
      for (int h = 0; h < 4; ++h) {
        double sum = 0.0, last = 0.0;
        int steps = 0;
        for (double dt = 0.1; dt <= horizons[h] + 1e-9; dt += 0.1, ++steps) {
          last = (match->model.predict(t + dt) - sim.state(i, t + dt).position.head<2>()).norm();
          sum += last;
        }
        ade[h].push_back(sum / steps);
        fde[h].push_back(last);
      }
    }
  }
  std::printf("| horizon | tracks | ADE mean | ADE median | FDE mean | FDE median |\n|---|---|---|---|---|---|\n");
  for (int h = 0; h < 4; ++h) {
    auto stats = [](std::vector<double> v, double& mean, double& med) {
      mean = 0.0;
      for (double x : v) mean += x;
      mean /= std::max<std::size_t>(1, v.size());
      std::sort(v.begin(), v.end());
      med = v.empty() ? 0.0 : v[v.size() / 2];
    };
    double am, amed, fm, fmed;
    stats(ade[h], am, amed);
    stats(fde[h], fm, fmed);
    std::printf("| %.0f s | %zu | %.3f m | %.3f m | %.3f m | %.3f m |\n", horizons[h], ade[h].size(), am, amed, fm, fmed);
  }
  return 0;
}
