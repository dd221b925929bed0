# The layers of src/CMakeLists.txt, checked two ways:
# - layers.headers_alone: every public header compiles on its own (included twice, so its
#   guard holds) against only its own layer's usage requirements; a core header that
#   includes PCL fails here, as PCL's headers are not on core's include path;
# - layers.include_arrows: every header belongs to a layer, includes predmap headers only of
#   its own layer and those it builds on, and no header includes OctoMap (or, in core and
#   io, PCL or FLANN).

set(manifest "${CMAKE_CURRENT_BINARY_DIR}/layers.txt")
set(lines "")
set(alone_targets "")
foreach(layer IN LISTS PREDMAP_LAYERS)
  string(REPLACE ";" "," deps "${PREDMAP_LAYER_DEPS_${layer}}")
  string(APPEND lines "layer ${layer} ${deps}\n")
  set(sources "")
  foreach(header IN LISTS PREDMAP_HEADERS_${layer})
    string(APPEND lines "header ${layer} ${header}\n")
    string(MAKE_C_IDENTIFIER "${header}" stem)
    set(source "${CMAKE_CURRENT_BINARY_DIR}/alone/${layer}/${stem}.cpp")
    file(CONFIGURE OUTPUT "${source}"
         CONTENT "#include <predmap/${header}>\n#include <predmap/${header}>\n")
    list(APPEND sources "${source}")
  endforeach()
  add_library(predmap_headers_alone_${layer} OBJECT EXCLUDE_FROM_ALL ${sources})
  target_link_libraries(predmap_headers_alone_${layer} PRIVATE predmap::${layer})
  predmap_target_options(predmap_headers_alone_${layer})
  list(APPEND alone_targets predmap_headers_alone_${layer})
endforeach()
file(CONFIGURE OUTPUT "${manifest}" CONTENT "${lines}")

add_custom_target(predmap_headers_alone)
add_dependencies(predmap_headers_alone ${alone_targets})
# A compile check, the same in every build: not repeated under the sanitizers.
if(NOT PREDMAP_SANITIZE AND NOT PREDMAP_SANITIZE_THREAD)
  add_test(NAME layers.headers_alone
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target predmap_headers_alone)
  set_tests_properties(layers.headers_alone PROPERTIES TIMEOUT 900)
endif()

add_test(NAME layers.include_arrows
         COMMAND ${CMAKE_COMMAND} -DMANIFEST=${manifest} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_include_arrows.cmake)
# The checker must itself fail on a header that breaks the rules.
add_test(NAME layers.include_arrows_catch_a_bad_header
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_arrows.sh ${CMAKE_COMMAND}
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_include_arrows.cmake)
