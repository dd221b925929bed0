find_package(benchmark REQUIRED)
add_executable(predmap_bench
  bench_main.cpp
  bench_foundation.cpp
  bench_sim.cpp
  bench_segmentation.cpp
  bench_tracking.cpp
  bench_pipeline.cpp
  bench_io.cpp
  bench_mapping.cpp
  bench_demo_grids.cpp
)
# The PCL baselines run in the same program (PCL's filters, features, search, segmentation).
target_link_libraries(predmap_bench PRIVATE predmap pcl_io pcl_filters pcl_features pcl_search
                                            pcl_kdtree pcl_segmentation benchmark::benchmark)
target_include_directories(predmap_bench PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_compile_definitions(predmap_bench PRIVATE PREDMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
predmap_target_options(predmap_bench)
