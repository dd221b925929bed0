add_library(predmap
  grid/grid_geometry.cpp
  filters/grid_cloud.cpp
  filters/height_grid_projection.cpp
  filters/median_filter_3x3.cpp
  filters/shadow_filling.cpp
  filters/hole_filling.cpp
  mapping/global_map.cpp
  mapping/global_map_integration.cpp
  mapping/level_pose.cpp
  segmentation/grid_normals.cpp
  segmentation/planar_segmentation.cpp
  tracking/assignment.cpp
  tracking/motion_predictor.cpp
  tracking/object_detection.cpp
  tracking/object_splitting.cpp
  tracking/object_tracker.cpp
  prediction/edge_distance.cpp
  prediction/prediction_map_set.cpp
  prediction/prediction_map_file.cpp
  prediction/prediction_map_builder.cpp
  pipeline/pipeline.cpp
  planning/footstep_planner.cpp
  sim/scene.cpp
  sim/depth_camera.cpp
  sim/scenarios.cpp
  sim/simulation.cpp
  sim/top_view.cpp
  sim/static_map.cpp
  sim/execution.cpp
  io/grid_png.cpp
  io/grid_pcd.cpp
  io/pcd_file.cpp
  io/pcd_reader.cpp
  io/map_images.cpp
  io/frame_json.cpp
  io/plan_image.cpp
)
add_library(predmap::predmap ALIAS predmap)
predmap_target_options(predmap)
target_include_directories(predmap PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

target_link_libraries(predmap PUBLIC pcl_common pcl_io pcl_filters pcl_features pcl_search
                                     pcl_kdtree pcl_segmentation FLANN::FLANN octomap octomath
                                     Eigen3::Eigen)
set_target_properties(predmap PROPERTIES POSITION_INDEPENDENT_CODE ON)

install(TARGETS predmap EXPORT predmapTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
