# reports: report.json's HTML page, method comparisons (see README.md). Charts by gnuplot at run
# time (SVG), raster maps by OpenCV.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(pitlab_reports STATIC
  src/figures.cpp
  src/html.cpp
  src/sweep.cpp
)
add_library(pitlab::reports ALIAS pitlab_reports)
target_include_directories(pitlab_reports PUBLIC include)
target_include_directories(pitlab_reports SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(pitlab_reports PUBLIC pitlab::core PRIVATE pitlab_warnings ${OpenCV_LIBS})
