find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per library folder; ctest names are "<folder>/<Suite>.<Test>" and carry a label
# (unit: fast, no external programs; integration: runs the pitlab executable).
# LOCK <name>: the executable's tests run one at a time (ctest RESOURCE_LOCK), so that tests sharing a
# render cache in the build tree (PITLAB_TEST_CACHE) render once, not once per test process.
function(pitlab_add_test_exe name label)
  cmake_parse_arguments(ARG "" "LOCK" "" ${ARGN})
  add_executable(${name}_tests ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name}_tests PRIVATE pitlab_warnings GTest::gtest_main GTest::gmock)
  target_compile_options(${name}_tests PRIVATE ${PITLAB_WIRING_OPT})
  target_compile_definitions(${name}_tests PRIVATE PITLAB_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                             PITLAB_TEST_CACHE="${CMAKE_BINARY_DIR}/test_cache")
  set(props LABELS ${label})
  if(ARG_LOCK)
    list(APPEND props RESOURCE_LOCK ${ARG_LOCK})
  endif()
  gtest_discover_tests(${name}_tests TEST_PREFIX "${name}/" PROPERTIES ${props} DISCOVERY_TIMEOUT 60)
endfunction()

# The unit tests (tests/unit_tests.cmake, shared with their sanitized build in tests/fuzz).
include(unit_tests.cmake)
foreach(t IN LISTS PITLAB_UNIT_TESTS)
  pitlab_add_test_exe(${t} unit ${PITLAB_UNIT_${t}_SOURCES})
  pitlab_unit_test_settings(${t} ${t}_tests)
endforeach()

# Scene renders through the real povray binary (a few seconds): integration label.
pitlab_add_test_exe(scenes_render integration scenes/render_test.cpp core/test_util.cpp)
target_link_libraries(scenes_render_tests PRIVATE pitlab::scenes opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(scenes_render_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Matching on POV-Ray renders of a scene (integration: runs povray).
# and the sparse reconstruction of a rendered flight (flights/pool_quick.yaml, about a minute).
pitlab_add_test_exe(estimators_render integration estimators/matching_render_test.cpp estimators/reconstruction_render_test.cpp estimators/video_render_test.cpp
                    core/test_util.cpp LOCK pool_quick_cache)
target_link_libraries(estimators_render_tests PRIVATE pitlab::estimators pitlab::sim pitlab::scenes pitlab::validation opencv_imgcodecs)
target_compile_definitions(estimators_render_tests PRIVATE PITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Simulated flights rendered through the real povray binary (integration).
pitlab_add_test_exe(sim_render integration sim/projection_test.cpp core/test_util.cpp)
target_link_libraries(sim_render_tests PRIVATE pitlab::sim pitlab::scenes opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(sim_render_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

pitlab_add_test_exe(cli integration cli/cli_test.cpp cli/malformed_test.cpp core/test_util.cpp)
# GeographicLib: the Metashape import's geocentric truth comes from it, not from pitlab's frames.
target_link_libraries(cli_tests PRIVATE pitlab::core opencv_core opencv_imgcodecs ${GeographicLib_LIBRARIES})
target_include_directories(cli_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${GeographicLib_INCLUDE_DIRS})
target_compile_definitions(cli_tests PRIVATE PITLAB_EXE="$<TARGET_FILE:pitlab>" PITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_tests pitlab)

# Studies end to end on the fast pool study, and the HTML report opened in headless Chromium
# (tests/reports/html_check.py: no console errors, no broken images, every section shown; skipped,
# exit 77, where chromium is not installed).
pitlab_add_test_exe(study integration cli/study_test.cpp core/test_util.cpp)
target_link_libraries(study_tests PRIVATE pitlab::core)
target_compile_definitions(study_tests PRIVATE PITLAB_EXE="$<TARGET_FILE:pitlab>" PITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(study_tests pitlab)
pitlab_add_test_exe(sweep integration cli/sweep_test.cpp core/test_util.cpp)
target_link_libraries(sweep_tests PRIVATE pitlab::core)
target_compile_definitions(sweep_tests PRIVATE PITLAB_EXE="$<TARGET_FILE:pitlab>" PITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(sweep_tests pitlab)
# The same sweep through a one-node Slurm cluster on localhost (skipped, exit 77, where Slurm is
# not installed or does not start).
add_test(NAME sweep/SlurmSweepMatchesTheLocalRun COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/slurm_sweep.sh $<TARGET_FILE:pitlab> ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep/SlurmSweepMatchesTheLocalRun PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 900)
pitlab_add_test_exe(study_render integration cli/study_render_test.cpp core/test_util.cpp LOCK pool_quick_cache)
target_link_libraries(study_render_tests PRIVATE pitlab::core opencv_imgcodecs)
target_compile_definitions(study_render_tests PRIVATE PITLAB_EXE="$<TARGET_FILE:pitlab>" PITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(study_render_tests pitlab)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME reports/HtmlReportRendersInChromium
         COMMAND sh -c "rm -rf '${CMAKE_BINARY_DIR}/test_study_html' && '$<TARGET_FILE:pitlab>' --log-level warn study '${PROJECT_SOURCE_DIR}/scenes/studies/pool_raycast.yaml' -o '${CMAKE_BINARY_DIR}/test_study_html' > /dev/null && '${Python3_EXECUTABLE}' '${CMAKE_CURRENT_SOURCE_DIR}/reports/html_check.py' '${CMAKE_BINARY_DIR}/test_study_html/report/report.html' --sections summary,flight,cloud,dsm,volume,stages,config")
set_tests_properties(reports/HtmlReportRendersInChromium PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)

# A survey of images pitlab did not make: a pool written by hand for POV-Ray, rendered by povray,
# surveyed with the shipped defaults (about a minute; renders cached in the build tree).
pitlab_add_test_exe(handmade integration cli/handmade_test.cpp core/test_util.cpp)
target_link_libraries(handmade_tests PRIVATE pitlab::core)
target_compile_definitions(handmade_tests PRIVATE PITLAB_EXE="$<TARGET_FILE:pitlab>" PITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(handmade_tests pitlab)
