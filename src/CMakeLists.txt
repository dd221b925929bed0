# predmap's libraries, one per layer (docs/architecture.md, "Targets"). Each links PUBLIC
# exactly what its public headers include, so that a user of one layer compiles and links
# against nothing more; test/layers checks both (every header alone, and the include arrows).

# The tracker uses FLANN's KD-tree, which is header-only but for its serialization code (lz4).
find_path(PREDMAP_FLANN_INCLUDE_DIR flann/flann.hpp REQUIRED)
find_library(PREDMAP_LZ4_LIBRARY lz4 REQUIRED)
find_package(PNG REQUIRED)

# predmap_layer(NAME SOURCES...): the static library libpredmap_NAME.a, used as predmap::NAME
# (the target itself is predmap_layer_NAME, since predmap_sim is also a program's name) and
# exported in its own set, so that find_package(predmap COMPONENTS core) loads only that one.
function(predmap_layer name)
  set(t predmap_layer_${name})
  add_library(${t} ${ARGN})
  add_library(predmap::${name} ALIAS ${t})
  predmap_target_options(${t})
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${t} PROPERTIES OUTPUT_NAME predmap_${name} EXPORT_NAME ${name}
                                        POSITION_INDEPENDENT_CODE ON)
  install(TARGETS ${t} EXPORT predmap_${name}Targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT predmap_${name}Targets NAMESPACE predmap::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/predmap)
endfunction()

# core: grids, the grid filters, segmentation, tracking, prediction, planning. Eigen only in
# its headers; no PCL, no OctoMap.
predmap_layer(core
  grid/grid_geometry.cpp
  filters/median_filter_3x3.cpp
  filters/shadow_filling.cpp
  filters/hole_filling.cpp
  segmentation/grid_normals.cpp
  segmentation/planar_segmentation.cpp
  segmentation/planar_segmentation_join.cpp
  segmentation/planar_segmentation_rows.cpp
  tracking/assignment.cpp
  tracking/motion_predictor.cpp
  tracking/object_detection.cpp
  tracking/object_detection_parts.cpp
  tracking/object_detection_isolated.cpp
  tracking/object_detection_rows.cpp
  tracking/object_top.cpp
  tracking/object_splitting.cpp
  tracking/object_tracker.cpp
  prediction/edge_distance.cpp
  prediction/prediction_map_set.cpp
  prediction/prediction_map_file.cpp
  prediction/prediction_map_builder.cpp
  planning/foothold.cpp
  planning/footstep_heuristic.cpp
  planning/footstep_planner.cpp
  planning/footstep_search.cpp
  planning/replanning_planner.cpp
  planning/step_validator.cpp
)
target_include_directories(predmap_layer_core PRIVATE ${PREDMAP_FLANN_INCLUDE_DIR})
# By name, not path: the installed package then asks the linker for -llz4 wherever it is.
target_link_libraries(predmap_layer_core PUBLIC Eigen3::Eigen PRIVATE lz4)
# The detection's row kernels (SIMD clones) must compute the heights above the support that
# its cell-level passes do, to the bit: no FMA contraction in either.
set_source_files_properties(tracking/object_detection.cpp tracking/object_detection_isolated.cpp
                            tracking/object_detection_rows.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# mapping: the OctoMap global map. OctoMap stays behind GlobalMap's pimpl; the header's
# insertCloud<PointT> needs pcl::PointCloud.
predmap_layer(mapping
  mapping/global_map.cpp
  mapping/global_map_columns.cpp
  mapping/global_map_integration.cpp
  mapping/global_map_raster.cpp
)
target_link_libraries(predmap_layer_mapping PUBLIC predmap_layer_core pcl_common
                                            PRIVATE octomap octomath)
# Its SIMD clones must compute the same floats as the baseline: no FMA contraction there.
set_source_files_properties(mapping/global_map_columns.cpp PROPERTIES COMPILE_OPTIONS
                                                                      -ffp-contract=off)

# pcl: what takes or gives PCL clouds: projection, grid <-> cloud, PCD io, levelling, the
# segmentation's PCL forms, and the pipeline's cloud entry.
predmap_layer(pcl
  filters/grid_cloud.cpp
  filters/height_grid_projection.cpp
  io/pcd_file.cpp
  io/pcd_reader.cpp
  io/grid_pcd.cpp
  mapping/level_pose.cpp
  segmentation/pcl_labels.cpp
  pipeline/pipeline.cpp
)
target_link_libraries(predmap_layer_pcl PUBLIC predmap_layer_core predmap_layer_mapping pcl_common
                                        PRIVATE pcl_io pcl_filters pcl_segmentation)
# The depth smoothing's kernel selects with float comparisons, which may raise FP exceptions
# on NaN; GCC will not turn such a select into a blend under -ftrapping-math unless the target
# has masked adds (AVX-512), so its AVX2 and SSE2 clones ran scalar with a branch per
# neighbour (1.02 against 0.42 ms for a VGA cloud). Nothing of ours enables FP traps, and the
# option changes no value (bit-identical grids).
set_source_files_properties(filters/height_grid_projection.cpp PROPERTIES COMPILE_OPTIONS
                                                                        -fno-trapping-math)

# io: PNG renderings, the per-frame JSON and the JSON pieces every writer uses.
predmap_layer(io
  io/grid_png.cpp
  io/map_images.cpp
  io/frame_json.cpp
  io/json.cpp
  io/plan_image.cpp
)
target_link_libraries(predmap_layer_io PUBLIC predmap_layer_core PRIVATE PNG::PNG)

# sim: scenes, physics, the virtual depth camera (pcl::PointCloud out), the static map
# (a GlobalMap), plan execution against the truth.
predmap_layer(sim
  sim/scene.cpp
  sim/depth_camera.cpp
  sim/scenarios.cpp
  sim/simulation.cpp
  sim/top_view.cpp
  sim/static_map.cpp
  sim/execution.cpp
)
target_link_libraries(predmap_layer_sim PUBLIC predmap_layer_core predmap_layer_mapping
                                        pcl_common)

# predmap::predmap: everything, for users who do not care to choose.
add_library(predmap INTERFACE)
add_library(predmap::predmap ALIAS predmap)
target_link_libraries(predmap INTERFACE predmap_layer_core predmap_layer_mapping predmap_layer_pcl
                                        predmap_layer_io predmap_layer_sim)
install(TARGETS predmap EXPORT predmapTargets)
install(EXPORT predmapTargets NAMESPACE predmap:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/predmap)

# Which public header belongs to which layer, and which layers each may include; read by
# test/layers (the header-alone build and the include-arrow check).
set(PREDMAP_LAYERS core mapping pcl io sim PARENT_SCOPE)
set(PREDMAP_LAYER_DEPS_core "" PARENT_SCOPE)
set(PREDMAP_LAYER_DEPS_mapping core PARENT_SCOPE)
set(PREDMAP_LAYER_DEPS_pcl core mapping PARENT_SCOPE)
set(PREDMAP_LAYER_DEPS_io core PARENT_SCOPE)
set(PREDMAP_LAYER_DEPS_sim core mapping PARENT_SCOPE)
set(PREDMAP_HEADERS_core
  common/error.h common/fnv1a.h common/robot_model.h common/simd.h
  grid/grid_geometry.h grid/grid_layer.h grid/oriented_rectangle.h grid/types.h
  filters/median_filter_3x3.h filters/shadow_filling.h filters/hole_filling.h
  segmentation/grid_normals.h segmentation/planar_segmentation.h segmentation/segment.h
  tracking/assignment.h tracking/motion_predictor.h tracking/object_detection.h
  tracking/object_splitting.h tracking/object_tracker.h
  prediction/edge_distance.h prediction/prediction_map_builder.h
  prediction/prediction_map_set.h
  planning/foothold.h planning/footstep.h planning/footstep_heuristic.h planning/footstep_planner.h
  planning/replanning_planner.h planning/step_validator.h
  PARENT_SCOPE)
set(PREDMAP_HEADERS_mapping mapping/global_map.h mapping/impl/global_map.hpp PARENT_SCOPE)
set(PREDMAP_HEADERS_pcl
  filters/grid_cloud.h filters/height_grid_projection.h filters/impl/height_grid_projection.hpp
  io/pcd_file.h io/pcd_reader.h io/grid_pcd.h
  mapping/level_pose.h mapping/impl/level_pose.hpp
  segmentation/pcl_labels.h
  pipeline/pipeline.h pipeline/pipeline_config.h pipeline/snapshot_pool.h
  pipeline/impl/pipeline.hpp
  PARENT_SCOPE)
set(PREDMAP_HEADERS_io io/grid_png.h io/map_images.h io/frame_json.h io/json.h io/plan_image.h
    PARENT_SCOPE)
set(PREDMAP_HEADERS_sim
  sim/depth_camera.h sim/execution.h sim/scenarios.h sim/scene.h sim/simulation.h
  sim/static_map.h sim/top_view.h
  PARENT_SCOPE)
