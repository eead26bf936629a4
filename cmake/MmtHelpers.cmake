# mmt_add_module(NAME <name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
#   One library per pipeline stage: target mmt_<name>, alias mmt::<name>.
#   Public headers live in modules/<name>/include/mmt/<name>/ and use only std, Eigen and mmt.
function(mmt_add_module)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target mmt_${ARG_NAME})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(mmt::${ARG_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${target} PUBLIC Eigen3::Eigen ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  # -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105329).
  target_compile_options(${target} PRIVATE -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# mmt_add_test(NAME <name> SOURCES ... [DEPS ...] [XVFB])
#   One GoogleTest executable; every test case becomes one ctest entry, labelled <name>. XVFB
#   runs the executable under `xvfb-run -a`, its Xvfb started with -noreset (VTK renders through X,
#   see docs/dependencies.md).
#   Tests find the project, the build and mmt through tests/support/paths.h, ../shared/realdata
#   through MMT_REALDATA.
function(mmt_add_test)
  cmake_parse_arguments(ARG "XVFB" "NAME" "SOURCES;DEPS" ${ARGN})
  set(target test_${ARG_NAME})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} mmt_test_paths GTest::gtest GTest::gtest_main Threads::Threads)
  if(ARG_XVFB)
    if(NOT MMT_XVFB_RUN)
      message(FATAL_ERROR "xvfb-run is needed for ${target}: install xvfb (scripts/setup.sh does)")
    endif()
    set_target_properties(${target} PROPERTIES CROSSCOMPILING_EMULATOR "${MMT_XVFB_RUN};-a;-s;${MMT_XVFB_SERVER_ARGS}")
  endif()
  gtest_discover_tests(${target}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS ${ARG_NAME}
    DISCOVERY_TIMEOUT 60)
endfunction()

# mmt_add_benchmark(NAME <name> SOURCES ... [DEPS ...]): a Google Benchmark executable.
function(mmt_add_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(bench_${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(bench_${ARG_NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark benchmark::benchmark_main)
endfunction()

# mmt_add_notebook(NAME <NNN_topic> SOURCES ... [DEPS ...] [QUICK_ARGS ...] [LABELS ...] [XVFB])
#   A literate experiment program. ctest runs it at its quick size and checks it writes a report.
function(mmt_add_notebook)
  cmake_parse_arguments(ARG "XVFB" "NAME" "SOURCES;DEPS;QUICK_ARGS;LABELS" ${ARGN})
  set(target notebook_${ARG_NAME})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS})
  if(MMT_BUILD_TESTS)
    set(out ${PROJECT_BINARY_DIR}/notebooks/${ARG_NAME})
    set(cmd $<TARGET_FILE:${target}> --out ${out} ${ARG_QUICK_ARGS})
    if(ARG_XVFB)
      set(cmd ${MMT_XVFB_RUN} -a -s ${MMT_XVFB_SERVER_ARGS} ${cmd})
    endif()
    add_test(NAME notebook.${ARG_NAME} COMMAND ${cmd} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(notebook.${ARG_NAME} PROPERTIES LABELS "notebook;${ARG_LABELS}")
  endif()
endfunction()
