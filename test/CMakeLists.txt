find_package(GTest REQUIRED)
# jsoncpp parses the JSON the library writes back, strictly. PCL's VTK may have defined its
# target already (and jsoncpp's own config then fails to define it again).
if(NOT TARGET JsonCpp::JsonCpp)
  find_package(jsoncpp REQUIRED)
endif()
include(GoogleTest)

# One executable for the suite keeps the PCL-heavy link steps few; ctest lists every test.
add_executable(predmap_tests
  grid/test_grid_geometry.cpp
  grid/test_grid_layer.cpp
  grid/test_oriented_rectangle.cpp
  filters/test_grid_cloud.cpp
  filters/test_depth_smoothing.cpp
  filters/test_height_grid_projection.cpp
  filters/test_median_filter_3x3.cpp
  filters/test_hole_filling.cpp
  segmentation/test_grid_normals.cpp
  segmentation/test_planar_segmentation.cpp
  tracking/test_assignment.cpp
  tracking/test_motion_predictor.cpp
  tracking/test_object_splitting.cpp
  tracking/test_object_tracking.cpp
  tracking/test_object_detection_shortcut.cpp
  sim/test_depth_camera.cpp
  sim/test_scene.cpp
  sim/test_simulation.cpp
  sim/test_top_view.cpp
  sim/test_scenarios.cpp
  io/test_grid_png.cpp
  io/test_map_images.cpp
  io/test_frame_json.cpp
  mapping/test_global_map.cpp
  mapping/test_global_map_columns.cpp
  mapping/test_voxel_table.cpp
  mapping/test_global_map_online.cpp
  mapping/test_level_pose.cpp
  io/test_pcd_file.cpp
  io/test_pcd_reader.cpp
  real/test_real_recordings.cpp
  real/test_real_segmentation.cpp
  prediction/test_edge_distance.cpp
  prediction/test_prediction_maps.cpp
  prediction/test_prediction_map_file.cpp
  pipeline/test_pipeline.cpp
  pipeline/test_moving_grid.cpp
  planning/test_footstep_planner.cpp
  planning/test_replanning_planner.cpp
  planning/test_step_validator.cpp
  eval/test_tracking_score.cpp
)
# (and the library's sources, for the unit tests of internal helpers: mapping/voxel_table.h)
target_include_directories(predmap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                 ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(predmap_tests PRIVATE PREDMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# PCL's own filters, features and search are the references some tests compare with.
target_link_libraries(predmap_tests PRIVATE predmap pcl_io pcl_filters pcl_features pcl_search
                                            pcl_kdtree pcl_segmentation PNG::PNG JsonCpp::JsonCpp
                                            GTest::gtest_main)
predmap_target_options(predmap_tests)
if(PREDMAP_SANITIZE)
  # Tests that only repeat, minutes slower, code another test already runs under the
  # sanitizers skip themselves (GTEST_SKIP with the reason).
  target_compile_definitions(predmap_tests PRIVATE PREDMAP_SANITIZED=1)
endif()
gtest_discover_tests(predmap_tests DISCOVERY_TIMEOUT 60)

# Custom point types go through PCL_NO_PRECOMPILE, which must be set for the whole TU.
add_executable(predmap_tests_custom_point filters/test_projection_custom_point.cpp)
# With PCL_NO_PRECOMPILE the levelling compiles PCL's RANSAC for the custom type here.
target_link_libraries(predmap_tests_custom_point PRIVATE predmap pcl_segmentation GTest::gtest_main)
predmap_target_options(predmap_tests_custom_point)
# PCL's RANSAC templates, compiled here for the custom type, trip GCC 12's
# -Wmaybe-uninitialized inside Eigen (PCL's code, not ours).
target_compile_options(predmap_tests_custom_point PRIVATE -Wno-maybe-uninitialized)
gtest_discover_tests(predmap_tests_custom_point DISCOVERY_TIMEOUT 60)

# Readers on other threads during updates; scripts/test --tsan builds and runs only this
# under ThreadSanitizer.
add_executable(predmap_tests_threads pipeline/test_snapshot_threads.cpp)
target_link_libraries(predmap_tests_threads PRIVATE predmap GTest::gtest_main)
predmap_target_options(predmap_tests_threads)
if(PREDMAP_SANITIZE_THREAD)
  # GCC 12's ThreadSanitizer cannot map its shadow memory under the kernel's full mmap
  # randomization (vm.mmap_rnd_bits = 32): run it with address randomization off.
  add_test(NAME SnapshotThreads.ReadersNeverSeeAHalfBuiltMap
           COMMAND setarch -R $<TARGET_FILE:predmap_tests_threads>)
else()
  gtest_discover_tests(predmap_tests_threads DISCOVERY_TIMEOUT 60)
endif()
if(PREDMAP_SANITIZE_THREAD)
  # The viewer's planner thread (apps/plan_worker.cpp; the apps are not built here), its
  # tests from predmap_tests_cli.
  set(apps_dir ${PROJECT_SOURCE_DIR}/apps)
  add_executable(predmap_tests_plan_worker apps/test_plan_worker.cpp ${apps_dir}/plan_worker.cpp
                                           ${apps_dir}/planner_options.cpp ${apps_dir}/cli.cpp)
  target_include_directories(predmap_tests_plan_worker PRIVATE ${apps_dir})
  target_link_libraries(predmap_tests_plan_worker PRIVATE predmap GTest::gtest_main)
  predmap_target_options(predmap_tests_plan_worker)
  add_test(NAME PlanWorkerThreads.UnderThreadSanitizer
           COMMAND setarch -R $<TARGET_FILE:predmap_tests_plan_worker>)
endif()

# No heap allocation per Pipeline cycle: malloc is interposed for the whole process, so
# this is its own executable; sanitizers interpose malloc themselves.
if(NOT PREDMAP_SANITIZE AND NOT PREDMAP_SANITIZE_THREAD)
  add_executable(predmap_tests_allocation pipeline/test_no_allocation.cpp)
  target_link_libraries(predmap_tests_allocation PRIVATE predmap GTest::gtest_main)
  predmap_target_options(predmap_tests_allocation)
  gtest_discover_tests(predmap_tests_allocation DISCOVERY_TIMEOUT 60)
endif()

if(PREDMAP_BUILD_APPS)
  # The programs' option parsing and output files (apps/ library predmap_app_options).
  add_executable(predmap_tests_cli apps/test_cli.cpp apps/test_plan_worker.cpp)
  target_link_libraries(predmap_tests_cli PRIVATE predmap_app_options GTest::gtest_main)
  target_compile_definitions(predmap_tests_cli PRIVATE PREDMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  predmap_target_options(predmap_tests_cli)
  gtest_discover_tests(predmap_tests_cli DISCOVERY_TIMEOUT 60)

  add_test(NAME apps.example_embed
           COMMAND $<TARGET_FILE:example_embed> ${PROJECT_SOURCE_DIR}/pcd/fig5/cloud_0000.pcd)
  set_tests_properties(apps.example_embed PROPERTIES PASS_REGULAR_EXPRESSION "foothold at")
  add_test(NAME apps.openni_viewer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/test_viewer.sh
                   $<TARGET_FILE:predmap_openni_viewer> ${PROJECT_SOURCE_DIR}/pcd/fig5
                   $<$<BOOL:${PREDMAP_SANITIZE}>:sanitized>)
  set_tests_properties(apps.openni_viewer PROPERTIES TIMEOUT 600)
  add_test(NAME apps.bad_input
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/test_bad_input.sh
                   $<TARGET_FILE:predmap_process> $<TARGET_FILE:predmap_plan> $<TARGET_FILE:predmap_sim>
                   $<TARGET_FILE:predmap_openni_viewer> ${PROJECT_SOURCE_DIR}/pcd/fig5)
  set_tests_properties(apps.bad_input PROPERTIES TIMEOUT 900)
  add_test(NAME apps.predmap_sim_and_process
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/test_apps.sh
                   $<TARGET_FILE:predmap_sim> $<TARGET_FILE:predmap_process>
                   ${PROJECT_SOURCE_DIR}/pcd/fig5 $<TARGET_FILE:predmap_plan>)
endif()

# Installs into a temporary prefix and builds two tiny consumers with find_package(predmap):
# everything, and predmap::core alone.
# Skipped under sanitizers: it tests packaging, not code, and the consumer is not sanitized.
if(NOT PREDMAP_SANITIZE)
  add_test(NAME install.find_package_consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_consumer.sh
                   ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
                   ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_core)
  set_tests_properties(install.find_package_consumer PROPERTIES TIMEOUT 600)
endif()

# The paper's noise-robustness protocol at full size (10 000 maps per sigma); not a test.
add_executable(predmap_eval_noise eval/predmap_eval_noise.cpp)
target_link_libraries(predmap_eval_noise PRIVATE predmap)
predmap_target_options(predmap_eval_noise)

# Segmentation quality on ../shared/data/real; not a test (the test checks a floor of it).
add_executable(predmap_eval_real eval/predmap_eval_real.cpp)
target_include_directories(predmap_eval_real PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(predmap_eval_real PRIVATE predmap)
predmap_target_options(predmap_eval_real)

# Planner statistics over random scenarios (static vs prediction); not a test.
add_executable(predmap_eval_planning eval/predmap_eval_planning.cpp)
target_include_directories(predmap_eval_planning PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(predmap_eval_planning PRIVATE predmap)
predmap_target_options(predmap_eval_planning)

# Closed-loop walks, replanning every frame (static vs prediction, presets and random
# scenes); not a test (the test walks the presets).
add_executable(predmap_eval_replanning eval/predmap_eval_replanning.cpp)
target_include_directories(predmap_eval_replanning PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(predmap_eval_replanning PRIVATE predmap)
predmap_target_options(predmap_eval_replanning)

# ADE / FDE and stopping points of the motion prediction, top view and camera; not a test.
add_executable(predmap_eval_prediction eval/predmap_eval_prediction.cpp)
target_include_directories(predmap_eval_prediction PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(predmap_eval_prediction PRIVATE predmap)
predmap_target_options(predmap_eval_prediction)

# Soak: many cycles over the looped bundled sequence; memory must stay flat. The test is a
# short version (the full 10^5 cycles: build/test/predmap_soak pcd/fig5 pcd/fig5/poses.txt).
# Not under sanitizers, whose allocators hold freed memory back on purpose.
add_executable(predmap_soak eval/predmap_soak.cpp)
target_link_libraries(predmap_soak PRIVATE predmap)
predmap_target_options(predmap_soak)
if(NOT PREDMAP_SANITIZE AND NOT PREDMAP_SANITIZE_THREAD)
  add_test(NAME soak.short COMMAND predmap_soak ${PROJECT_SOURCE_DIR}/pcd/fig5 ${PROJECT_SOURCE_DIR}/pcd/fig5/poses.txt 5000)
  set_tests_properties(soak.short PROPERTIES TIMEOUT 300)
endif()

# The camera path's floor segmentation on a simulated sequence with ground truth, and as a
# test on the bundled demo data as scripts/demo runs it (with the survey's global map):
# issue 13's bars: known cells, segments, and 98% of the floor that no object covers in
# part in the floor segment (99.5% today); over every floor cell of the label grid (cells
# labelled by their centres, 98.8% today) and for the segments a bar near today's figure
# (docs/results.md). Without the map: the shadows stay unknown.
add_executable(predmap_eval_camera eval/predmap_eval_camera.cpp)
target_link_libraries(predmap_eval_camera PRIVATE predmap JsonCpp::JsonCpp)
predmap_target_options(predmap_eval_camera)
add_test(NAME camera.fig5_floor
         COMMAND predmap_eval_camera ${PROJECT_SOURCE_DIR}/pcd/fig5
                 --global-map ${PROJECT_SOURCE_DIR}/pcd/fig5/global_map.bt
                 --min-floor 98.5 --min-floor-untouched 99.2 --min-known 99.5 --max-segments 24)
add_test(NAME camera.fig5_floor_without_map
         COMMAND predmap_eval_camera ${PROJECT_SOURCE_DIR}/pcd/fig5 --min-floor 88.5 --min-known 89.5
                 --max-segments 30)

# Tracking (MOTA, identity switches) on top views and through the simulated camera, side
# by side; the camera bars make it a test (docs/results.md).
add_executable(predmap_eval_tracking eval/predmap_eval_tracking.cpp)
target_include_directories(predmap_eval_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(predmap_eval_tracking PRIVATE predmap)
predmap_target_options(predmap_eval_tracking)
# Issue 13's bar, MOTA >= 0.98 with no identity switch, on the presets and four random
# scenes together (docs/results.md, "Tracking through the camera"; today 0.987).
# Under the sanitizers (~10 times slower) one preset and one random scene, without the bars:
# memory errors show on any scene.
if(PREDMAP_SANITIZE OR PREDMAP_SANITIZE_THREAD)
  add_test(NAME camera.tracking
           COMMAND predmap_eval_tracking --presets crossing --random 1 --camera-only)
else()
  add_test(NAME camera.tracking
           COMMAND predmap_eval_tracking --presets gap,crossing,fig5,oncoming --random 4
                   --camera-only --min-mota 0.98 --max-switches 0)
endif()
set_tests_properties(camera.tracking PROPERTIES TIMEOUT 600)
# Prediction through the simulated camera: issue 16's bars for the long-horizon motion
# models on 30 random scenes and the 80 sliding boxes (docs/results.md, "Motion models
# over the whole track").
if(PREDMAP_SANITIZE OR PREDMAP_SANITIZE_THREAD)
  add_test(NAME camera.prediction COMMAND predmap_eval_prediction 3 --boxes 8 --camera-only)
else()
  add_test(NAME camera.prediction COMMAND predmap_eval_prediction 30 --camera-only --bars)
endif()
set_tests_properties(camera.prediction PROPERTIES TIMEOUT 600)
# ... and the calibration of its uncertainty on 100 scenes (95 +- 3% within 2 sigma at 1, 2
# and 5 s; "Calibrated uncertainty"). Not under sanitizers: 100 scenes through the camera
# take minutes there, and camera.prediction runs the same code.
if(NOT PREDMAP_SANITIZE AND NOT PREDMAP_SANITIZE_THREAD)
  add_test(NAME camera.calibration COMMAND predmap_eval_prediction 100 --camera-only --calibration)
  set_tests_properties(camera.calibration PROPERTIES TIMEOUT 600)
endif()
add_subdirectory(layers)
