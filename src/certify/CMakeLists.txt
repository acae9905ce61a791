# quadtune_certify: Theorem 1 of [HaPark2022] as a checkable certificate (issue 3).
# Ceres (only its header-only Jet type, included in .cc files: Debian's Ceres 2.1 pulls glog),
# NLopt (local maximisation of the set-sampled suprema) and OpenMP stay PRIVATE.
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(quadtune_certify STATIC options.cc theorem.cc bounds.cc lyapunov.cc suprema.cc
  certificate.cc verify.cc)
add_library(quadtune::certify ALIAS quadtune_certify)
target_link_libraries(quadtune_certify PUBLIC quadtune::cost
  PRIVATE Ceres::ceres NLopt::nlopt OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
target_compile_definitions(quadtune_certify PRIVATE QUADTUNE_CERTIFY_VERSION="${PROJECT_VERSION}")
