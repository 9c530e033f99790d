# Compiler launcher, warnings and sanitizers shared by every Burrow target.

find_program(BURROW_CCACHE ccache)
if(BURROW_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${BURROW_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${BURROW_CCACHE})
endif()

add_library(burrow_warnings INTERFACE)
target_compile_options(burrow_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wcast-align -Wimplicit-fallthrough
  $<$<BOOL:${BURROW_WERROR}>:-Werror>)

if(BURROW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer instruments every Burrow target for coverage; only the harnesses link its
# main (tests/fuzz/CMakeLists.txt).
if(BURROW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BURROW_FUZZ needs clang (libFuzzer); configure with the fuzz preset")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(BURROW_TSAN)
  if(BURROW_SANITIZE OR BURROW_FUZZ)
    message(FATAL_ERROR "ThreadSanitizer cannot be combined with AddressSanitizer")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Results must not depend on whether the compiler fuses multiply-adds.
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
