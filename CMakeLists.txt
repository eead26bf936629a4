cmake_minimum_required(VERSION 3.22)
# C is enabled because Debian's VTK 9.1 package needs MPI::MPI_C found before VTK (docs/dependencies.md).
project(mmt VERSION 0.1.0 DESCRIPTION "Markerless human motion transfer" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MMT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MMT_BUILD_BENCHMARKS "Build the Google Benchmark kernels" ON)
option(MMT_BUILD_NOTEBOOKS "Build the literate notebooks in notebooks_cpp/" ON)
# Ranks of a job under mpirun / srun (modules/dist, docs/scale.md); OFF: one process only.
option(MMT_WITH_MPI "Spread long jobs over MPI ranks" ON)
# libFuzzer harnesses (tests/fuzz): clang only; every module is built with coverage for the fuzzer
# and AddressSanitizer + UndefinedBehaviorSanitizer (scripts/fuzz.sh).
option(MMT_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (scripts/test.sh --sanitize).
option(MMT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(MMT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MMT_FUZZ needs clang (CXX=clang++ CC=clang)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MMT_SANITIZE)
  # -g1: line tables for the reports' stack traces, at a fraction of full debug information's size.
  # GCC's -Wmaybe-uninitialized turns into false alarms under the sanitizers' instrumentation.
  # Without stack use-after-scope checks: they made the suite's rasteriser 3x slower than ASan's
  # other checks together (measured, docs/reliability.md); heap, stack and global overflows, heap
  # use-after-free, leaks and undefined behaviour are still caught.
  # -O2 rather than Release's -O3: the instrumented build compiles faster and runs about as fast.
  set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
  set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-sanitize-address-use-after-scope
                      -fno-omit-frame-pointer -g1 $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(MmtHelpers)
include(MmtDependencies)

# Version string compiled into `mmt --version`.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE MMT_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT MMT_GIT_DESCRIBE)
  set(MMT_GIT_DESCRIBE "unknown")
endif()
# A new commit (HEAD or its branch moved) configures again, so the string names the commit built.
set(git_dir ${CMAKE_CURRENT_SOURCE_DIR}/.git)
if(EXISTS ${git_dir}/HEAD)
  set(git_deps ${git_dir}/HEAD)
  file(READ ${git_dir}/HEAD git_head)
  if(git_head MATCHES "^ref: ([^\n]+)" AND EXISTS ${git_dir}/${CMAKE_MATCH_1})
    list(APPEND git_deps ${git_dir}/${CMAKE_MATCH_1})
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${git_deps})
endif()

if(MMT_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(modules)
add_subdirectory(apps)
if(MMT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(MMT_BUILD_NOTEBOOKS)
  add_subdirectory(notebooks_cpp)
endif()
if(MMT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
