# The programs' shared command-line code (cli.h: one strict argument reader and the main()
# wrapper) and each program's option parser, in one library so that the fuzzers
# (test/fuzz) reach exactly the code the programs run.
add_library(predmap_app_options STATIC cli.cpp frame_checks.cpp input_files.cpp output_files.cpp mapping_options.cpp pipeline_options.cpp
                                       process_options.cpp
                                       sim_options.cpp
                                       plan_options.cpp planner_options.cpp plan_worker.cpp
                                       viewer_options.cpp)
target_include_directories(predmap_app_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(predmap_app_options PUBLIC predmap)
predmap_target_options(predmap_app_options)
if(NOT PREDMAP_BUILD_APPS)
  return()  # a fuzzing build: the option parsers only
endif()

add_executable(predmap_process predmap_process.cpp)
add_executable(predmap_sim predmap_sim.cpp)
add_executable(predmap_plan predmap_plan.cpp)
foreach(app predmap_process predmap_sim predmap_plan)
  target_link_libraries(${app} PRIVATE predmap_app_options)
  predmap_target_options(${app})
  install(TARGETS ${app} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

# The embedding example of docs/architecture.md: compiled (and run by a test) so that the
# documentation cannot rot.
add_executable(example_embed example_embed.cpp)
target_link_libraries(example_embed PRIVATE predmap)
predmap_target_options(example_embed)

# The live demo: PCL's grabbers and visualizer (VTK), linked only here, never into the
# library.
find_package(PCL 1.13 REQUIRED COMPONENTS visualization)
add_executable(predmap_openni_viewer predmap_openni_viewer.cpp pcd_replay_grabber.cpp)
target_link_libraries(predmap_openni_viewer PRIVATE predmap_app_options pcl_io pcl_visualization)
target_include_directories(predmap_openni_viewer PRIVATE ${PCL_INCLUDE_DIRS})
predmap_target_options(predmap_openni_viewer)
if(PREDMAP_SANITIZE)
  # Two of PCL's header templates instantiated here break UBSan rules, not ours:
  # pcl::PCDGrabber<T>::publish builds an OpenNI xn::DepthMetaData whose header binds a
  # misaligned reference (alignment), and PCLVisualizer::updatePointCloud calls a
  # vtkDataSetMapper through a vtkPolyDataMapper pointer (vptr). Everything else stays
  # checked.
  target_compile_options(predmap_openni_viewer PRIVATE -fno-sanitize=alignment,vptr)
endif()
install(TARGETS predmap_openni_viewer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
