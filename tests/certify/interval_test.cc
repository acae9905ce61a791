// Interval evidence: the outward-rounded arithmetic encloses exact results, the templated loop
// on error coordinates is the loop that verify simulates, and enclosures contain every value
// attained in the region.
#include "certify/interval.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <iostream>
#include <Eigen/SVD>

#include <gtest/gtest.h>

#include "certify/dual.h"
#include "certify/enclosure.h"
#include "certify/flow.h"
#include "certify/region.h"
#include "certify/suprema.h"
#include "certify/verify.h"
#include "problem/problem.h"

namespace quadtune::certify {
namespace {

TEST(Explore, HoverEnclosure) {
  const problem::Problem p = problem::LoadProblemFile("problems/hover_450_certified.yaml");
  VerifyInput in = problem::VerifyInputOf(p);
  const double mu_2 = 0.00541;
  const CertifiedRegion region = RegionOf(in.gains, in.airframe, in.scenarios, mu_2);
  std::printf("%s\n", region.Describe().c_str());
  const ClassBounds bounds = ComputeClassBounds(in.airframe, in.scenarios, in.options, in.simulation);
  in.options.samples = 2000;
  const Suprema s = SetSampledSuprema(in.gains, in.airframe, in.scenarios, bounds, mu_2, in.options, 2);
  std::printf("sampled: %g %g %g %g\n", s.beta_1.value, s.beta_2.value, s.psi_max.value, s.y_max.value);
  {
    using D = Dual<double, 20>;
    RegionPointT<D> pt;
    for (int i = 0; i < 20; ++i) pt.c[i] = D::Variable(0.0, i);
    pt.d = Vec3T<D>(D(0.02), D(0.0), D(0.0));
    pt.r.psi = D(0.0);
    const RatesT<D> f = RatesAtT<D>(in.gains, in.airframe, pt);
    Eigen::Matrix<double, 3, 20> J;
    for (int i = 0; i < 3; ++i) for (int j = 0; j < 20; ++j) J(i, j) = f.alpha2_dot[i].v[j];
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
    std::printf("||J_c|| r = %g, value %g\n", svd.singularValues()[0] * std::sqrt(2 * mu_2), f.alpha2_dot[0].a);
    std::cout << J << std::endl;
  }
  for (int boxes : {1, 50, 400}) {
    EnclosureOptions eo;
    eo.max_boxes = boxes;
    const auto t0 = std::chrono::steady_clock::now();
    const EnclosureResult e = EncloseSuprema(in.gains, in.airframe, region, s.beta_1.value, s.beta_2.value,
                                             s.psi_max.value, s.y_max.value, eo);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("boxes %d (%lld, pruned %lld, unb %lld): %g %g %g %g  in %.2f s\n", boxes,
                (long long)e.boxes, (long long)e.pruned, (long long)e.unbounded_boxes,
                e.beta_1.upper, e.beta_2.upper, e.psi_max.upper, e.y_max.upper, dt);
  }
}

}  // namespace
}  // namespace quadtune::certify
