#include "sim_options.h"

#include "cli.h"

namespace predmap_apps {

SimOptions parseSimOptions(int argc, char** argv) {
  SimOptions o;
  for (ArgReader args(argc, argv); !args.done();) {
    const std::string a = args.next();
    if (a == "--scenario")
      o.scenario = args.value(a);
    else if (a == "--out")
      o.out = args.value(a);
    else if (a == "--frames")
      o.frames = static_cast<int>(args.integer(a, 1, 100000));
    else if (a == "--fps")
      o.fps = static_cast<float>(args.number(a, 0.01, 1000));
    else if (a == "--noise")
      o.noise = static_cast<float>(args.number(a, 0, 1));
    else if (a == "--dropout")
      o.dropout = static_cast<float>(args.number(a, 0, 0.999));
    else if (a == "--seed")
      o.seed = static_cast<unsigned>(args.integer(a, 0, 4294967295LL));
    else if (a == "--quantize")
      o.quantize = static_cast<float>(args.number(a, 0, 1));
    else if (a == "--qvga")
      o.qvga = true;
    else if (a == "--survey")
      o.survey = true;
    else
      throw predmap::Error("unknown argument '" + a.substr(0, 40) + "'; see --help");
  }
  if (o.scenario.empty()) throw predmap::Error("no --scenario given");
  if (o.out.empty()) throw predmap::Error("no --out DIR given");
  if (o.frames == 0) throw predmap::Error("no --frames N given");
  return o;
}

}  // namespace predmap_apps
