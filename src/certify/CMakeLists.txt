# quadtune_certify: Theorem 1 of [HaPark2022] as a checkable certificate (issue 3).
# Ceres (only its header-only Jet type, included in .cc files: Debian's Ceres 2.1 pulls glog),
# NLopt (local maximisation of the set-sampled suprema) and OpenMP stay PRIVATE.
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(quadtune_certify STATIC options.cc theorem.cc bounds.cc lyapunov.cc suprema.cc
  certificate.cc verify.cc interval.cc region.cc enclosure.cc quadratic.cc
  quadratic_certificate.cc goal.cc)
add_library(quadtune::certify ALIAS quadtune_certify)
target_link_libraries(quadtune_certify PUBLIC quadtune::cost
  PRIVATE quadtune::cluster Ceres::ceres NLopt::nlopt OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
target_compile_definitions(quadtune_certify PRIVATE QUADTUNE_CERTIFY_VERSION="${PROJECT_VERSION}")
# Interval evidence: MPFR gives correctly rounded ends of sin, cos and atan (interval.cc);
# no fused multiply-add in the outward-rounded arithmetic (each operation rounds once).
find_library(QUADTUNE_MPFR_LIBRARY mpfr REQUIRED)
find_path(QUADTUNE_MPFR_INCLUDE mpfr.h REQUIRED)
target_include_directories(quadtune_certify PRIVATE ${QUADTUNE_MPFR_INCLUDE})
target_link_libraries(quadtune_certify PRIVATE ${QUADTUNE_MPFR_LIBRARY})
set_source_files_properties(interval.cc region.cc enclosure.cc quadratic.cc
  quadratic_certificate.cc PROPERTIES COMPILE_OPTIONS
  -ffp-contract=off)
