# libFuzzer targets (PREDMAP_BUILD_FUZZERS=ON with clang; scripts/fuzz builds and runs
# them). Every predmap target of such a build carries the fuzzer coverage and ASan + UBSan
# (cmake/PredmapCompilerOptions.cmake).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "PREDMAP_BUILD_FUZZERS needs clang (CXX=clang++): the fuzzers are skipped")
  return()
endif()
foreach(target fuzz_pcd_loader fuzz_pipeline fuzz_options fuzz_prediction_maps)
  add_executable(predmap_${target} ${target}.cpp)
  target_link_libraries(predmap_${target} PRIVATE predmap_app_options)
  predmap_target_options(predmap_${target})
  target_link_options(predmap_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(predmap_fuzz_seeds make_seeds.cpp)
target_link_libraries(predmap_fuzz_seeds PRIVATE predmap pcl_io)
predmap_target_options(predmap_fuzz_seeds)
