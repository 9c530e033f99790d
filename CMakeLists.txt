cmake_minimum_required(VERSION 3.25)

# C is enabled because VTK's and HDF5's find modules run C try-compiles.
project(Burrow
  VERSION 0.1.0
  DESCRIPTION "Grain-resolved mechanics of ant tunnelling from time-lapse X-ray CT"
  HOMEPAGE_URL "https://example.invalid/burrow"
  LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BURROW_WERROR "Treat compiler warnings as errors" OFF)
option(BURROW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BURROW_FUZZ "Build the libFuzzer harnesses (clang only) with ASan and UBSan" OFF)
option(BURROW_TSAN "Build with ThreadSanitizer" OFF)
option(BURROW_BUILD_UI "Build the VTK scene, the Qt widgets and the desktop app" ON)
option(BURROW_BUILD_TESTS "Build the tests" ON)
option(BURROW_BUILD_BENCHMARKS "Build the benchmark executable" ON)

include(GNUInstallDirs)
include(cmake/BurrowCompilerSettings.cmake)
include(cmake/BurrowDependencies.cmake)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Installed binaries find the project's shared libraries next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}/burrow")

if(BURROW_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(core)
if(BURROW_BUILD_UI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
add_subdirectory(resources)
if(BURROW_BUILD_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(packaging)
