# Warnings and sanitizers for predmap's own targets only (never set globally, so that
# dependencies and consumers keep their own flags).
function(predmap_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(PREDMAP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
