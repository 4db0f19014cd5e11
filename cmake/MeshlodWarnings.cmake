# Warnings and sanitizers live in interface targets, never in global flags.
add_library(meshlod_warnings INTERFACE)
target_compile_options(meshlod_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align>
  # GCC 12 reports -Wrestrict and -Wstringop-overflow false positives inside std::string (GCC bug 105329).
  # -Wmaybe-uninitialized misfires on Eigen's fixed-size vectors in optimised builds.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict -Wno-stringop-overflow -Wno-maybe-uninitialized>
  $<$<AND:$<CXX_COMPILER_ID:GNU,Clang>,$<BOOL:${MESHLOD_WARNINGS_AS_ERRORS}>>:-Werror>)

add_library(meshlod_sanitizers INTERFACE)
if(MESHLOD_SANITIZE)
  target_compile_options(meshlod_sanitizers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                      -fno-sanitize-recover=all)
  target_link_options(meshlod_sanitizers INTERFACE -fsanitize=address,undefined)
  # The expensive invariant tier (full validation after mutations) runs in sanitizer builds.
  target_compile_definitions(meshlod_sanitizers INTERFACE MESHLOD_EXPENSIVE_CHECKS=1)
endif()
