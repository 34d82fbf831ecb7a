# Strict warnings for Diskify's own targets; third-party headers are included as system headers.
function(diskify_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12's -Wmaybe-uninitialized fires inside libstdc++ and OpenMesh templates (e.g.
    # new_allocator.h for vectors of aggregates, PropertyT<Vec2>::push_back) on correct code.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  if(DISKIFY_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
