# libFuzzer targets (issue 28), built only with -DPITLAB_FUZZ=ON by clang (scripts/fuzz), each
# linked with -fsanitize=fuzzer on libraries compiled with -fsanitize=address,undefined and
# fuzzer-no-link (the build's CMAKE_CXX_FLAGS, set by scripts/fuzz).
set(PITLAB_FUZZ_TARGETS ply las cloud_csv cloud_xyz gcp_csv polygon_csv polygon_geojson image_list colmap bundler opensfm metashape yaml gates helmert_pairs odm_coords)
add_custom_target(pitlab_fuzz_all)
foreach(t IN LISTS PITLAB_FUZZ_TARGETS)
  add_executable(fuzz_${t} fuzz_target.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE PITLAB_FUZZ_${t})
  target_link_libraries(fuzz_${t} PRIVATE pitlab::core pitlab::validation)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(pitlab_fuzz_all fuzz_${t})
endforeach()
# The Helmert pairs reader (estimators/helmert_io.cpp, which needs nothing of estimators but a
# header) is compiled into its target rather than building the whole estimators library sanitized.
target_sources(fuzz_helmert_pairs PRIVATE ${PROJECT_SOURCE_DIR}/estimators/src/helmert_io.cpp)
target_include_directories(fuzz_helmert_pairs PRIVATE ${PROJECT_SOURCE_DIR}/estimators/include)

# The unit tests (tests/unit_tests.cmake: those of every library, none that runs povray or the
# pitlab executable; less the few too slow under ASan, PITLAB_UNIT_<library>_HEAVY) under the same sanitizers (issue 28: a sanitizer stage in CI); scripts/fuzz
# runs them before the fuzzers.
find_package(GTest REQUIRED)
include(GoogleTest)
enable_testing()
include(${PROJECT_SOURCE_DIR}/tests/unit_tests.cmake)
foreach(t IN LISTS PITLAB_UNIT_TESTS)
  add_executable(sanitized_${t}_tests ${PITLAB_UNIT_${t}_SOURCES})
  pitlab_unit_test_settings(${t} sanitized_${t}_tests)
  target_link_libraries(sanitized_${t}_tests PRIVATE GTest::gtest_main GTest::gmock)
  target_compile_definitions(sanitized_${t}_tests PRIVATE PITLAB_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
                             PITLAB_TEST_CACHE="${CMAKE_BINARY_DIR}/test_cache")
  add_dependencies(pitlab_fuzz_all sanitized_${t}_tests)
  set(filter "*")
  if(PITLAB_UNIT_${t}_HEAVY)
    list(JOIN PITLAB_UNIT_${t}_HEAVY ":" heavy)
    set(filter "*-${heavy}")
  endif()
  gtest_discover_tests(sanitized_${t}_tests TEST_PREFIX "sanitized/${t}/" TEST_FILTER "${filter}" DISCOVERY_TIMEOUT 120)
endforeach()
