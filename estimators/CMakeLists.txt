# estimators: what a survey does with its data. Depends on core only, so that it runs on real
# survey data as well as on simulated data.
add_library(pitlab_estimators STATIC
  src/bundle.cpp
  src/dem.cpp
  src/dense.cpp
  src/features.cpp
  src/filter.cpp
  src/georef.cpp
  src/helmert.cpp
  src/helmert_io.cpp
  src/icp.cpp
  src/m3c2.cpp
  src/model_io.cpp
  src/patchmatch.cpp
  src/planes.cpp
  src/reconstruction.cpp
  src/records.cpp
  src/sfm.cpp
  src/targets.cpp
  src/two_view.cpp
  src/variogram.cpp
  src/video.cpp
  src/volume.cpp
)
add_library(pitlab::estimators ALIAS pitlab_estimators)
target_include_directories(pitlab_estimators PUBLIC include)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d flann calib3d video)
find_package(Ceres REQUIRED)
find_package(TBB REQUIRED)
find_package(spdlog REQUIRED)
target_link_libraries(pitlab_estimators PUBLIC pitlab::core opencv_core
                      PRIVATE pitlab_warnings Ceres::ceres TBB::tbb spdlog::spdlog opencv_imgproc opencv_imgcodecs opencv_features2d opencv_flann opencv_calib3d opencv_video)
target_include_directories(pitlab_estimators SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
