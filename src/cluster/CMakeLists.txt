# The job a process belongs to (cluster.h). With QUADTUNE_MPI=ON, cluster.cc is the only file
# that includes mpi.h; MPI is linked privately here and reaches the binary through this library.
add_library(quadtune_cluster STATIC cluster.cc)
add_library(quadtune::cluster ALIAS quadtune_cluster)
target_link_libraries(quadtune_cluster PUBLIC quadtune::common)
if(QUADTUNE_MPI)
  target_compile_definitions(quadtune_cluster PRIVATE QUADTUNE_HAVE_MPI)
  target_link_libraries(quadtune_cluster PRIVATE MPI::MPI_CXX)
endif()
