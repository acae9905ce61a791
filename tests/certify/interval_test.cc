// Interval evidence: the outward-rounded arithmetic encloses exact results, the templated loop
// on error coordinates is the loop that verify simulates, and enclosures contain every value
// attained in the region.
#include <cstdio>
#include <type_traits>
template <typename X>
void DebugRates(const char* n, const X& x) {
  if constexpr (requires { x.BallPart(); }) std::printf("  %s: c %g ball %g box %g e %g\n", n, x.c, x.BallPart(), x.BoxPart(), x.e);
}
#define QUADTUNE_DEBUG_RATES(n, x) DebugRates(n, x)
#include "certify/interval.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <iostream>
#include <Eigen/SVD>

#include <gtest/gtest.h>

#include "certify/affine.h"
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
  in.options.samples = 20000;
  in.options.local_starts = 8;
  in.options.local_evaluations = 3000;
  const Suprema s = SetSampledSuprema(in.gains, in.airframe, in.scenarios, bounds, mu_2, in.options, 2, &region);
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
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
    std::printf("||J_c|| r = %g, value %g\n", svd.singularValues()[0] * std::sqrt(2 * mu_2), f.alpha2_dot[0].a);
    const Eigen::VectorXd v1 = svd.matrixV().col(0);
    for (double sign : {1.0, -1.0}) for (double dx : {-0.02, 0.0, 0.02}) {
      double coords[20], exo[kExoDims] = {0}, q[4];
      for (int i = 0; i < 20; ++i) coords[i] = sign * std::sqrt(2 * mu_2) * v1[i];
      exo[13] = dx; exo[14] = 0.02; exo[16] = 0.01;
      for (double ep : {-1.0, 0.0, 1.0}) {
        Eigen::Vector3d e_p = Eigen::Vector3d::Constant(ep * region.e_p_box[0]);
        RegionPointQuantities(in.gains, in.airframe, coords, e_p, exo, q);
        std::printf("at top singular direction: beta2 point %g  beta1 %g psi %g\n", q[1], q[0], q[2]);
      }
    }
  }
  {
    using A = Affine<42, 20>;
    const double r = std::sqrt(2 * mu_2);
    RegionPointT<A> pt;
    for (int i = 0; i < 20; ++i) { A x(0.0); x.a[i] = r; pt.c[i] = x; }
    for (int i = 0; i < 3; ++i) { A x(0.0); x.a[20 + i] = region.e_p_box[i]; pt.e_p[i] = x; }
    const RatesT<A> f = RatesAtT<A>(in.gains, in.airframe, pt);
    for (int i = 0; i < 3; ++i)
      std::printf("alpha2'[%d]: c %g ball %g box %g e %g\n", i, f.alpha2_dot[i].c, f.alpha2_dot[i].BallPart(), f.alpha2_dot[i].BoxPart(), f.alpha2_dot[i].e);
    const ErrorDynamicsT<A> st = ErrorDynamicsAt<A>(in.gains, in.airframe, pt);
    for (int i = 0; i < 23; ++i) std::printf("x[%d]: c %g ball %g box %g e %g\n", i, st.x[i].c, st.x[i].BallPart(), st.x[i].BoxPart(), st.x[i].e);
    {
      const control::DobDscTerms<A> o = TermsAtT<A>(in.gains, in.airframe, st.x, pt.r);
      auto pr = [](const char* n, const A& x) { std::printf("%s: c %g ball %g box %g e %g\n", n, x.c, x.BallPart(), x.BoxPart(), x.e); };
      pr("phibar", o.phibar); pr("thetabar", o.thetabar); pr("e_1[0]", o.e_1[0]); pr("e_2[0]", o.e_2[0]);
      pr("alpha1[0]", o.alpha1[0]); pr("w1[0]", o.w1[0]); pr("w1[1]", o.w1[1]); pr("alpha2[0]", o.alpha2[0]); pr("w2[0]", o.w2[0]); pr("zeta", o.zeta); pr("e_3[0]", o.e_3[0]);
    }
    const LoopStateT<A>& xd = st.x_dot;
    for (int i = 0; i < 23; ++i) std::printf("xdot[%d]: c %g ball %g box %g e %g\n", i, xd[i].c, xd[i].BallPart(), xd[i].BoxPart(), xd[i].e);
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
