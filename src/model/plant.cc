#include "model/plant.h"

namespace quadtune::model {

void PlantAccelerations(const Airframe& airframe, const RigidState& x, double F,
                        const Eigen::Vector3d& tau, const Eigen::Vector3d& d,
                        const Eigen::Vector3d& tau_d, Eigen::Vector3d* p_ddot,
                        Eigen::Vector3d* q_ddot) {
  PlantAccelerations(airframe, x, AngleTrig::Of(x.q), F, tau, d, tau_d, p_ddot, q_ddot);
}

void PlantAccelerations(const Airframe& airframe, const RigidState& x, const AngleTrig& trig,
                        double F, const Eigen::Vector3d& tau, const Eigen::Vector3d& d,
                        const Eigen::Vector3d& tau_d, Eigen::Vector3d* p_ddot,
                        Eigen::Vector3d* q_ddot) {
  // (1)
  *p_ddot = ThrustDirection(trig) * (F / airframe.m) + d;
  (*p_ddot)[2] -= airframe.g;
  // (2)
  *q_ddot = (Gyroscopic<double>(airframe.J, x.q_dot) + tau).cwiseQuotient(airframe.J) + tau_d;
}

}  // namespace quadtune::model
