# Warnings and sanitizers for predmap's own targets only (never set globally, so that
# dependencies and consumers keep their own flags).
function(predmap_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  # No code of ours reads errno after a math call; without this, std::sqrt keeps the grid
  # kernels (normals) from vectorizing.
  target_compile_options(${target} PRIVATE -fno-math-errno)
  # Every function starts on a cache line: a kernel's loops then sit the same way in every
  # build. Without it, unrelated changes elsewhere moved the segmentation's loops and its
  # benchmarks by 12% from one build to the next (BM_Segmentation/200 0.198 or 0.222 ms).
  target_compile_options(${target} PRIVATE -falign-functions=64)
  if(PREDMAP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    # Eigen turns off "malloc is already aligned" under ASan and then frees with its own
    # offset header, while the (unsanitized) PCL libraries allocate with plain malloc: clouds
    # allocated in PCL and freed in our code would corrupt the heap. Keep Eigen's ABI.
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
  if(PREDMAP_BUILD_FUZZERS)
    # Coverage for libFuzzer plus ASan and UBSan in every predmap target; the fuzz targets
    # themselves link -fsanitize=fuzzer (test/fuzz).
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                             -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
  if(PREDMAP_SANITIZE_THREAD)
    # PCL and octomap stay uninstrumented; the state shared between threads (snapshots,
    # their reference counts, the pool's flags) is all in predmap's own code and headers.
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=thread)
    # The SIMD clones' ifunc resolvers run before the sanitizer's runtime is up and crash
    # when instrumented: the TSan build uses the portable code path.
    target_compile_definitions(${target} PRIVATE PREDMAP_NO_SIMD_CLONES=1)
  endif()
endfunction()
