// predmap_eval_real: segmentation quality on the real recordings.
// Usage: predmap_eval_real REAL_DATA_DIR   (the folder ../shared/data/real)
#include "real_segmentation.h"

#include <cstdio>
#include <filesystem>

int main(int argc, char** argv) {
  if (argc != 2 || !std::filesystem::is_directory(argv[1])) {
    std::fprintf(stderr, "usage: predmap_eval_real REAL_DATA_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  std::printf("| file | table IoU | table planar | objects separated |\n|---|---|---|---|\n");
  int objects = 0, separated = 0;
  double iou = 0;
  int files = 0;
  for (int k : {0, 5, 10, 17, 20, 25, 30, 33, 38, 44}) {
    const std::string name = "learn" + std::to_string(k) + ".pcd";
    const auto s = predmap_eval::scoreMosd(dir + "/mosd_learn/" + name);
    std::printf("| %s | %.3f | %s | %d / %d |\n", name.c_str(), s.table_iou,
                s.table_planar ? "yes" : "no", s.separated, s.objects);
    objects += s.objects, separated += s.separated, iou += s.table_iou, ++files;
  }
  std::printf("| all | %.3f (mean) | | %d / %d |\n", iou / files, separated, objects);
  return 0;
}
