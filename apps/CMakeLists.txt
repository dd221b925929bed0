add_executable(predmap_process predmap_process.cpp process_options.cpp)
add_executable(predmap_sim predmap_sim.cpp)
add_executable(predmap_plan predmap_plan.cpp)
foreach(app predmap_process predmap_sim predmap_plan)
  target_link_libraries(${app} PRIVATE predmap)
  predmap_target_options(${app})
  install(TARGETS ${app} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

# The embedding example of docs/architecture.md: compiled (and run by a test) so that the
# documentation cannot rot.
add_executable(example_embed example_embed.cpp)
target_link_libraries(example_embed PRIVATE predmap)
predmap_target_options(example_embed)
