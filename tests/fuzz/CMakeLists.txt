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

# The unit tests of the parsers' libraries (core, validation) under the same sanitizers (issue 28:
# a sanitizer stage in CI): scripts/fuzz runs them before the fuzzers. The other libraries'
# unit tests are not built here: estimators, scenes and sim would double the CI build.
find_package(GTest REQUIRED)
include(GoogleTest)
enable_testing()
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
set(tests ${PROJECT_SOURCE_DIR}/tests)
add_executable(sanitized_core_tests ${tests}/core/camera_test.cpp ${tests}/core/config_test.cpp ${tests}/core/csv_io_test.cpp
               ${tests}/core/frame_test.cpp ${tests}/core/helpers_test.cpp ${tests}/core/las_test.cpp ${tests}/core/metashape_io_test.cpp ${tests}/core/ply_test.cpp ${tests}/core/polygon_test.cpp
               ${tests}/core/quote_test.cpp ${tests}/core/raster_io_test.cpp ${tests}/core/test_util.cpp)
target_link_libraries(sanitized_core_tests PRIVATE pitlab::core GTest::gtest_main GTest::gmock opencv_core opencv_calib3d GDAL::GDAL
                      ${GeographicLib_LIBRARIES})
target_include_directories(sanitized_core_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${GeographicLib_INCLUDE_DIRS})
add_executable(sanitized_validation_tests ${tests}/validation/accuracy_test.cpp ${tests}/validation/gates_test.cpp
               ${tests}/validation/poses_test.cpp ${tests}/validation/doming_test.cpp ${tests}/validation/surface_test.cpp
               ${tests}/validation/dense_score_test.cpp ${tests}/core/test_util.cpp)
target_link_libraries(sanitized_validation_tests PRIVATE pitlab::validation GTest::gtest_main GTest::gmock)
foreach(t sanitized_core_tests sanitized_validation_tests)
  target_compile_definitions(${t} PRIVATE PITLAB_TEST_DATA="${tests}/data" PITLAB_TEST_CACHE="${CMAKE_BINARY_DIR}/test_cache")
  add_dependencies(pitlab_fuzz_all ${t})
endforeach()
gtest_discover_tests(sanitized_core_tests TEST_PREFIX "sanitized/core/" DISCOVERY_TIMEOUT 120)
gtest_discover_tests(sanitized_validation_tests TEST_PREFIX "sanitized/validation/" DISCOVERY_TIMEOUT 120)
