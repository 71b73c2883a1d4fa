# cli: the one `pitlab` executable. Argument parsing and wiring only; logic lives in the libraries.
add_executable(pitlab
  main.cpp
  cmd_accuracy.cpp
  cmd_convert.cpp
  cmd_import.cpp
  cmd_ortho.cpp
  cmd_dem.cpp
  cmd_densify.cpp
  cmd_dense_score.cpp
  cmd_gate.cpp
  cmd_icp.cpp
  cmd_profile.cpp
  cmd_volume.cpp
  cmd_filter.cpp
  cmd_m3c2.cpp
  cmd_orient.cpp
  cmd_fly.cpp
  cmd_helmert.cpp
  cmd_georef.cpp
  cmd_info.cpp
  cmd_pose_accuracy.cpp
  cmd_reconstruct.cpp
  cmd_scan.cpp
  cmd_scene.cpp
  cmd_study.cpp
  cmd_sweep.cpp
  sweep.cpp
  study.cpp
  study_report.cpp
  options.cpp
)
target_link_libraries(pitlab PRIVATE pitlab_warnings opencv_imgcodecs pitlab::core pitlab::scenes pitlab::sim pitlab::estimators
                      pitlab::validation pitlab::reports CLI11::CLI11 spdlog::spdlog TBB::tbb)
target_compile_options(pitlab PRIVATE ${PITLAB_WIRING_OPT})
# Shipped realism profiles (a study's `realism: NAME`), found in the source tree unless
# $PITLAB_REALISM_DIR says otherwise.
set_property(SOURCE study.cpp APPEND PROPERTY COMPILE_DEFINITIONS PITLAB_REALISM_DIR="${PROJECT_SOURCE_DIR}/scenes/realism")
