# Per-target warnings, sanitizers and code generation (never in CMAKE_CXX_FLAGS).
function(damprig_target_options target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wold-style-cast
    -Wnon-virtual-dtor -Woverloaded-virtual -Wdouble-promotion)
  # No fused multiply-add contraction: a processor with FMA (or DAMPRIG_NATIVE_ARCH) computes the
  # same numbers as one without.
  target_compile_options(${target} PRIVATE -ffp-contract=off)
  if(DAMPRIG_NATIVE_ARCH)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
  if(DAMPRIG_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(DAMPRIG_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
