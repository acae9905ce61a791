#include "model/mixer.h"

namespace quadtune::model {

Eigen::Matrix4d MixerMatrix(const Airframe& a) {
  const double lb = a.l * a.b;
  Eigen::Matrix4d M;
  M << a.b, a.b, a.b, a.b,  //
      0.0, -lb, 0.0, lb,    //
      -lb, 0.0, lb, 0.0,    //
      -a.c, a.c, -a.c, a.c;
  return M;
}

Eigen::Vector4d MixForward(const Airframe& a, const Eigen::Vector4d& w_squared) {
  return MixerMatrix(a) * w_squared;
}

RotorCommand MixInverse(const Airframe& a, double F, const Eigen::Vector3d& tau) {
  const double f = F / (4.0 * a.b);
  const double r = tau[0] / (2.0 * a.l * a.b);
  const double s = tau[1] / (2.0 * a.l * a.b);
  const double y = tau[2] / (4.0 * a.c);
  RotorCommand out;
  out.w_squared << f - s - y, f - r + y, f + s - y, f + r + y;
  const double w2_max = a.w_max * a.w_max;
  out.negative = (out.w_squared.array() < 0.0).any();
  out.above_limit = (out.w_squared.array() > w2_max).any();
  return out;
}

}  // namespace quadtune::model
