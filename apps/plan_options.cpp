#include "plan_options.h"

#include "cli.h"

namespace predmap_apps {

PlanOptions parsePlanOptions(int argc, char** argv) {
  PlanOptions o;
  GridOptions grid;
  bool pipeline_given = false;  // a grid or threshold option
  for (ArgReader args(argc, argv); !args.done();) {
    const std::string a = args.next();
    if (a == "--scenario")
      o.scenario = args.value(a);
    else if (a == "--pcd")
      o.pcd = args.value(a);
    else if (a == "--maps")
      o.maps = args.value(a);
    else if (a == "--poses")
      o.poses_file = args.value(a);
    else if (a == "--out")
      o.out = args.value(a);
    else if (a == "--seed")
      o.seed = static_cast<std::uint32_t>(args.integer(a, 0, 4294967295LL));
    else if (a == "--observe")
      o.observe = args.number(a, 0, 600);
    else if (a == "--fps")
      o.fps = args.number(a, 0.01, 1000), o.fps_given = true;
    else if (a == "--stop-on-bad-frame")
      o.stop_on_bad_frame = true;
    else if (parsePlannerOption(a, args, o.planning) ||
             parseMappingOption(a, args, o.mapping, o.config.mapping))
      continue;
    else if (parsePipelineOption(a, args, grid, o.config))
      pipeline_given = true;
    else
      throw predmap::Error("unknown argument '" + a.substr(0, 40) + "'; see --help");
  }
  if (!o.scenario.empty() + !o.pcd.empty() + !o.maps.empty() != 1)
    throw predmap::Error("give one of --scenario, --pcd and --maps");
  if (o.out.empty()) throw predmap::Error("no --out DIR given");
  if (!o.poses_file.empty() && o.pcd.empty()) throw predmap::Error("--poses needs --pcd");
  if (o.pcd.empty() && (!o.mapping.load.empty() || !o.mapping.save.empty()))
    throw predmap::Error(
        "--global-map and --save-global-map need --pcd (a scenario is planned on top views, "
        "saved maps as they are)");
  if (pipeline_given && o.pcd.empty())
    throw predmap::Error(
        "the grid and threshold options need --pcd (a scenario has its own grid, saved maps "
        "are planned as they are)");
  o.origin_given = grid.origin_given;
  if (!o.pcd.empty()) finishPipelineOptions(grid, o.mapping, o.config);
  predmap::FootstepPlanner check(o.planning.params);  // validates the budget
  return o;
}

}  // namespace predmap_apps
