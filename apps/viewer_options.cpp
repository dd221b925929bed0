#include "viewer_options.h"

#include "cli.h"

#include <predmap/io/grid_png.h>

namespace predmap_apps {

ViewerOptions parseViewerOptions(int argc, char** argv) {
  ViewerOptions o;
  GridOptions grid;
  using Source = ViewerOptions::Source;
  for (ArgReader args(argc, argv); !args.done();) {
    const std::string a = args.next();
    if (a == "--replay")
      o.source = Source::Replay, o.path = args.value(a);
    else if (a == "--oni")
      o.source = Source::Oni, o.path = args.value(a);
    else if (a == "--rate")
      o.rate = static_cast<float>(args.number(a, 0.1, 1000));
    else if (a == "--loop")
      o.loop = true;
    else if (a == "--height")
      o.height = static_cast<float>(args.number(a, 0, 10)), o.fixed_pose = true;
    else if (a == "--pitch")
      o.pitch_deg = static_cast<float>(args.number(a, -90, 90)), o.fixed_pose = true;
    else if (a == "--roll")
      o.roll_deg = static_cast<float>(args.number(a, -180, 180)), o.fixed_pose = true;
    else if (a == "--level")
      o.level = true;
    else if (a == "--headless")
      o.headless = true;
    else if (a == "--out")
      o.out = args.value(a);
    else if (a == "--png-every")
      o.png_every = static_cast<int>(args.integer(a, 1, 1000000));
    else if (a == "--image-scale")
      o.image_scale = static_cast<int>(args.integer(a, 1, predmap::kMaxImageScale));
    else if (a == "--screenshot")
      o.screenshot = args.value(a);
    else if (a == "--frames")
      o.max_frames = static_cast<long>(args.integer(a, 0, 1000000000));
    else if (a == "--timeout")
      o.timeout = args.number(a, 0, 86400);
    else if (a == "--stop-on-bad-frame")
      o.stop_on_bad_frame = true;
    else if (parsePlannerOption(a, args, o.planning) ||
             parseMappingOption(a, args, o.mapping, o.config.mapping) ||
             parsePipelineOption(a, args, grid, o.config))
      continue;
    else
      throw predmap::Error("unknown argument '" + a.substr(0, 40) + "'; see --help");
  }
  if (o.fixed_pose && o.level)
    throw predmap::Error("choose --height/--pitch/--roll or --level, not both");
  if (o.stop_on_bad_frame && o.source != Source::Replay)
    throw predmap::Error("--stop-on-bad-frame applies to --replay only");
  finishPipelineOptions(grid, o.mapping, o.config);
  checkPlannerOptions(o.planning, o.config.grid, o.config.follow.enabled);
  return o;
}

}  // namespace predmap_apps
