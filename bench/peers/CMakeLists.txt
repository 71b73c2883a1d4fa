# Peer ICP programs (PCL, Open3D), each reading ref.ply and mov.ply and writing the 4 x 4
# ref_from_mov matrix. Built only where the library is installed; no pitlab code links them.
# Debian's VTK (pulled in by PCL's io component) names MPI::MPI_C in a link interface, and pitlab
# is a C++-only project, so FindMPI's C component is not available: an empty stand-in target lets
# VTK's config load (its own shared libraries carry their MPI dependency).
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(PCL 1.13 QUIET COMPONENTS common io kdtree features filters registration)
if(PCL_FOUND)
  add_executable(pcl_icp pcl_icp.cpp)
  target_include_directories(pcl_icp SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(pcl_icp PRIVATE ${PCL_LIBRARIES})
  target_compile_definitions(pcl_icp PRIVATE ${PCL_DEFINITIONS})
endif()
find_package(Open3D QUIET)
if(Open3D_FOUND)
  add_executable(open3d_icp open3d_icp.cpp)
  target_link_libraries(open3d_icp PRIVATE Open3D::Open3D)
endif()
