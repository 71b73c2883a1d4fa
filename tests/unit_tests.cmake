# The unit test executables (no external programs run), one per library folder: their sources
# (relative to tests/), libraries and build settings, in one place for the main suite
# (tests/CMakeLists.txt) and for the sanitized build of the same tests (tests/fuzz/CMakeLists.txt).
#   pitlab_unit_test_settings(NAME TARGET): links TARGET (NAME's executable) with what its tests
#   need and sets their includes; GoogleTest and the test data's paths are the caller's.
find_package(OpenCV REQUIRED COMPONENTS core calib3d imgproc imgcodecs)
set(PITLAB_TESTS_DIR ${CMAKE_CURRENT_LIST_DIR})
set(PITLAB_UNIT_TESTS core scenes estimators estimators_clouds validation sim reports)

set(PITLAB_UNIT_core_SOURCES core/camera_test.cpp core/config_test.cpp core/csv_io_test.cpp core/frame_test.cpp
    core/helpers_test.cpp core/las_test.cpp core/metashape_io_test.cpp core/ply_test.cpp core/polygon_test.cpp
    core/quote_test.cpp core/raster_io_test.cpp)
set(PITLAB_UNIT_core_LIBS pitlab::core opencv_core opencv_calib3d GDAL::GDAL ${GeographicLib_LIBRARIES})

set(PITLAB_UNIT_scenes_SOURCES scenes/haul_ramp_test.cpp scenes/dump_test.cpp scenes/open_pit_test.cpp scenes/pool_test.cpp
    scenes/rock_face_test.cpp scenes/sun_test.cpp scenes/targets_test.cpp)
set(PITLAB_UNIT_scenes_LIBS pitlab::scenes)

set(PITLAB_UNIT_estimators_SOURCES estimators/features_test.cpp estimators/helmert_test.cpp estimators/two_view_test.cpp
    estimators/bundle_test.cpp estimators/sfm_test.cpp estimators/model_io_test.cpp estimators/self_calibration_test.cpp
    estimators/georef_test.cpp estimators/doming_test.cpp)
set(PITLAB_UNIT_estimators_LIBS pitlab::estimators pitlab::validation opencv_imgproc opencv_imgcodecs)

# Point-cloud estimators (ICP, DEMs, volumes, dense matching) on clouds and images made from
# scenes/ truth surfaces.
set(PITLAB_UNIT_estimators_clouds_SOURCES estimators/dense_test.cpp estimators/dense_synthetic_test.cpp estimators/filter_test.cpp
    estimators/icp_test.cpp estimators/m3c2_test.cpp estimators/m3c2_scene_test.cpp estimators/planes_test.cpp
    estimators/pit_epochs_test.cpp estimators/dem_test.cpp estimators/volume_test.cpp estimators/variogram_test.cpp)
set(PITLAB_UNIT_estimators_clouds_LIBS pitlab::estimators pitlab::scenes pitlab::sim pitlab::validation opencv_imgcodecs)

set(PITLAB_UNIT_validation_SOURCES validation/accuracy_test.cpp validation/gates_test.cpp validation/poses_test.cpp
    validation/doming_test.cpp validation/surface_test.cpp validation/dense_score_test.cpp)
set(PITLAB_UNIT_validation_LIBS pitlab::validation)

set(PITLAB_UNIT_sim_SOURCES sim/dataset_test.cpp sim/flight_test.cpp sim/noise_test.cpp sim/raycast_test.cpp)
set(PITLAB_UNIT_sim_LIBS pitlab::sim opencv_imgproc GDAL::GDAL)

set(PITLAB_UNIT_reports_SOURCES reports/figures_test.cpp)
set(PITLAB_UNIT_reports_LIBS pitlab::reports)

# Unit tests left out of the sanitized run: each takes 15 s to 4.5 minutes under ASan + UBSan (16
# to 40 times its plain time: ray casting, PatchMatch, SfM blocks and ICP on 10^5 points), and
# their code paths are run there by lighter tests (tests/fuzz/CMakeLists.txt; docs/reliability.md).
set(PITLAB_UNIT_scenes_HEAVY OpenPitEpochs.ChangesAreExactAndVisibleInTheDsm HaulRamp.VolumeEqualsTheDsmDifference
    OpenPitEpochsBadInput.EachErrorNamesTheEdit)
set(PITLAB_UNIT_estimators_HEAVY Doming.ParallelNadirLinesDomeCrossHatchingReducesItObliquesRemoveIt
    SelfCalibration.ObliquesRecoverTheFocalLengthThatANadirBlockCannot Georef.GcpBundleStatesItsDatumSigmaAsTheSurveysScatter)
set(PITLAB_UNIT_estimators_clouds_HEAVY DenseSynthetic.* PitEpochs.* PitScans.* Icp.ReportedSigmaMatchesTheScatterOfEstimates
    Icp.CorrelatedErrorsAreCoveredByTheCorrelatedCovariance Icp.PointToPointRecoversAKnownTransform
    Icp.CloudsThatDoNotOverlapAreNotAligned M3C2OnSceneEdits.SlidingBlockVersusLoweredFloor
    JointSets.RockFaceScanRecoversTheSeedsJointSets PoolVolume.BelowTheDeckFromASimulatedCloudWithinHalfAPercent
    Variogram.DifferenceOfMeansMatchesClosedFormAndRandomFields)
set(PITLAB_UNIT_sim_HEAVY FlightPlan.CoverageFractionsOfAnOverlapPattern)

foreach(t IN LISTS PITLAB_UNIT_TESTS)
  list(TRANSFORM PITLAB_UNIT_${t}_SOURCES PREPEND ${PITLAB_TESTS_DIR}/)
  list(APPEND PITLAB_UNIT_${t}_SOURCES ${PITLAB_TESTS_DIR}/core/test_util.cpp)
endforeach()

function(pitlab_unit_test_settings name target)
  target_link_libraries(${target} PRIVATE ${PITLAB_UNIT_${name}_LIBS})
  target_include_directories(${target} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${GeographicLib_INCLUDE_DIRS})
  target_compile_definitions(${target} PRIVATE PITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(name STREQUAL "reports")
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/reports/src)
  endif()
endfunction()
