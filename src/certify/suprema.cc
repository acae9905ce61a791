#include "certify/suprema.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>

#include <Eigen/SVD>
#include <ceres/jet.h>
#include <nlopt.hpp>

#include "certify/enclosure.h"
#include "certify/flow.h"
#include "cluster/cluster.h"
#include "common/bytes.h"
#include "common/errors.h"
#include "common/random.h"
#include "sim/trace.h"

namespace quadtune::certify {

namespace {

using Jet = ceres::Jet<double, 1>;
using V3J = Eigen::Matrix<Jet, 3, 1>;

Jet J(double value, double derivative) {
  Jet j(value);
  j.v[0] = derivative;
  return j;
}

}  // namespace

PointRates EvaluatePointRates(const control::DobDscGains& gains, const model::Airframe& airframe,
                              const sim::ClosedLoop& loop, double t, const LoopState& x) {
  // The certifier's state is the 23 numbers of the ideal plant and DOB-DSC (Verify() runs on
  // actuation: ideal), never a loop with rotor-speed states.
  QUADTUNE_DEMAND(loop.size() == x.size());
  LoopState x_dot(x.size());
  loop.Derivative(t, x, sim::NoiseSample{}, &x_dot, nullptr);
  V3J p, p_dot, q, q_dot;
  for (int i = 0; i < 3; ++i) {
    p[i] = J(x[i], x_dot[i]);
    p_dot[i] = J(x[3 + i], x_dot[3 + i]);
    q[i] = J(x[6 + i], x_dot[6 + i]);
    q_dot[i] = J(x[9 + i], x_dot[9 + i]);
  }
  Eigen::Matrix<Jet, 11, 1> z;
  for (int i = 0; i < 11; ++i) z[i] = J(x[12 + i], x_dot[12 + i]);
  const scenario::ReferenceSample r = loop.scenario().reference.Sample(t);
  scenario::ReferenceSampleT<Jet> rj;
  for (int i = 0; i < 3; ++i) {
    rj.p[i] = J(r.p[i], r.v[i]);
    rj.v[i] = J(r.v[i], r.a[i]);
    rj.a[i] = J(r.a[i], r.j[i]);
    rj.j[i] = J(r.j[i], 0.0);  // p_r'''' is not needed: the law reads p_r, p_r', p_r'' only.
  }
  rj.psi = J(r.psi, r.psi_dot);
  rj.psi_dot = J(r.psi_dot, r.psi_ddot);
  rj.psi_ddot = J(r.psi_ddot, r.psi_dddot);
  rj.psi_dddot = J(r.psi_dddot, 0.0);
  const control::DobDscTerms<Jet> o =
      control::ComputeDobDscTerms<Jet>(gains, airframe, p, p_dot, q, q_dot, rj, z);
  PointRates pr;
  for (int i = 0; i < 2; ++i) pr.alpha1_dot[i] = o.alpha1[i].v[0];
  for (int i = 0; i < 3; ++i) pr.alpha2_dot[i] = o.alpha2[i].v[0];
  const double zeta = o.zeta.a, thetabar = o.thetabar.a;
  pr.zeta = zeta;
  pr.psi = zeta * zeta * (1.0 + thetabar * thetabar);
  pr.y = std::max(o.Y[0].a, o.Y[1].a);
  const Eigen::Vector3d d = loop.scenario().d.Value(t), tau_d = loop.scenario().tau_d.Value(t);
  double vt = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double dt = d[i] - o.d_hat[i].a, tt = tau_d[i] - o.tau_hat[i].a;
    vt += o.e_1[i].a * o.e_1[i].a + dt * dt + o.e_2[i].a * o.e_2[i].a + o.e_3[i].a * o.e_3[i].a +
          tt * tt + o.w2[i].a * o.w2[i].a;
  }
  vt += o.w1[0].a * o.w1[0].a + o.w1[1].a * o.w1[1].a;
  pr.V_T = vt / 2.0;
  return pr;
}

void Supremum::Offer(double v, const std::string& sc, double time, const std::string& how,
                     const ErrorCoordinates& c, const LoopState& x) {
  if (!(v > value) && !(state.empty() && std::isfinite(v))) return;
  value = v;
  scenario = sc;
  t = time;
  found_by = how;
  at = c;
  state.assign(x.data(), x.data() + x.size());
}

namespace {

/// Passes the controller through and remembers the internal state z of the last evaluation
/// that filled signals, i.e. the one of the current sample (Simulate calls the controller with
/// signals just before handing the sample to the observer). One run, one thread.
class RecordingController final : public control::Controller {
 public:
  explicit RecordingController(const control::Controller& inner) : inner_(inner) {}
  [[nodiscard]] std::string_view name() const override { return inner_.name(); }
  [[nodiscard]] int state_size() const override { return inner_.state_size(); }
  [[nodiscard]] control::ControllerState InitialState(
      double t, const model::RigidState& y, const scenario::ReferenceSample& r) const override {
    return inner_.InitialState(t, y, r);
  }
  using control::Controller::Evaluate;
  void Evaluate(double t, const model::RigidState& y, const model::AngleTrig& trig,
                const scenario::ReferenceSample& r, const control::ControllerState& z,
                control::ControlOutput* u, control::ControllerState* z_dot,
                control::ControlSignals* signals) const override {
    inner_.Evaluate(t, y, trig, r, z, u, z_dot, signals);
    if (signals != nullptr) last_z_ = z;
  }
  [[nodiscard]] const control::ControllerState& last_z() const { return last_z_; }

 private:
  const control::Controller& inner_;
  mutable control::ControllerState last_z_;
};

class CertifyObserver final : public sim::SampleObserver {
 public:
  CertifyObserver(const control::DobDscGains& gains, const model::Airframe& airframe,
                  const sim::ClosedLoop& loop, const RecordingController& rec, RunRecord* out)
      : gains_(gains), airframe_(airframe), loop_(loop), rec_(rec), out_(out) {}

  void OnSample(std::int64_t /*k*/, const sim::Sample& s) override {
    LoopState x(sim::kPlantStates + 11);
    sim::SetPlantPart(s.x, &x);
    x.tail(11) = rec_.last_z();
    const PointRates pr = EvaluatePointRates(gains_, airframe_, loop_, s.t, x);
    const ErrorCoordinates c = ErrorsOf(gains_, airframe_, x, s.r, s.d, s.tau_d);
    const std::string& name = out_->scenario;
    Suprema& S = out_->suprema;
    S.beta_1.Offer(pr.alpha1_dot.norm(), name, s.t, "run", c, x);
    S.beta_2.Offer(pr.alpha2_dot.norm(), name, s.t, "run", c, x);
    S.psi_max.Offer(pr.psi, name, s.t, "run", c, x);
    S.y_max.Offer(pr.y, name, s.t, "run", c, x);
    out_->t.push_back(s.t);
    out_->V_T.push_back(pr.V_T);
    out_->e_p.push_back(c.e_p.norm());
    if (out_->samples == 0 || pr.V_T > out_->max_V_T) {
      out_->max_V_T = pr.V_T;
      out_->t_max_V_T = s.t;
    }
    ++out_->samples;
  }

 private:
  const control::DobDscGains& gains_;
  const model::Airframe& airframe_;
  const sim::ClosedLoop& loop_;
  const RecordingController& rec_;
  RunRecord* out_;
};

class StateVisitor final : public sim::SampleObserver {
 public:
  StateVisitor(const RecordingController& rec,
               const std::function<void(const sim::Sample&, const LoopState&)>& visit)
      : rec_(rec), visit_(visit) {}
  void OnSample(std::int64_t /*k*/, const sim::Sample& s) override {
    LoopState x(sim::kPlantStates + rec_.state_size());
    sim::SetPlantPart(s.x, &x);
    x.tail(rec_.state_size()) = rec_.last_z();
    visit_(s, x);
  }

 private:
  const RecordingController& rec_;
  const std::function<void(const sim::Sample&, const LoopState&)>& visit_;
};

void SetEvidence(Suprema* s, const char* evidence, std::int64_t samples) {
  for (Supremum* p : {&s->beta_1, &s->beta_2, &s->psi_max, &s->y_max}) {
    p->evidence = evidence;
    p->samples = samples;
  }
}

}  // namespace

double InitialVT(const control::DobDscGains& gains, const model::Airframe& airframe,
                 const scenario::Scenario& scenario) {
  const control::DobDscController controller(gains, airframe);
  const sim::ClosedLoop loop(airframe, controller, scenario);
  const LoopState x = loop.InitialState();
  const control::DobDscTerms<double> o = TermsAt(gains, airframe, x, scenario.reference.Sample(0.0));
  return LyapunovVT(o, scenario.d.Value(0.0), scenario.tau_d.Value(0.0));
}

namespace {

// A run's record as bytes (common/bytes.h), every field, for runs split over the ranks of an
// MPI job. The sizes pin the layout the field lists were written for: a new field fails the
// build here until it is packed.
static_assert(sizeof(ErrorCoordinates) == 192 && sizeof(Supremum) == 368 && sizeof(RunRecord) == 1696,
              "ErrorCoordinates, Supremum or RunRecord changed: pack the new field below");

void Put(ByteWriter* w, const Supremum& s) {
  w->Put(s.value);
  w->Put(s.evidence);
  w->Put(s.samples);
  w->Put(s.scenario);
  w->Put(s.t);
  w->Put(s.found_by);
  for (const Eigen::Vector3d* v : {&s.at.e1, &s.at.e2, &s.at.e3, &s.at.w2, &s.at.d_tilde, &s.at.tau_tilde, &s.at.e_p}) w->Put(*v);
  w->Put(s.at.w1);
  w->Put(s.state);
  w->Put(s.route_samples);
  w->Put(s.route_directions);
  w->Put(s.converged);
}

void Get(ByteReader* r, Supremum* s) {
  r->Get(&s->value);
  r->Get(&s->evidence);
  r->Get(&s->samples);
  r->Get(&s->scenario);
  r->Get(&s->t);
  r->Get(&s->found_by);
  for (Eigen::Vector3d* v : {&s->at.e1, &s->at.e2, &s->at.e3, &s->at.w2, &s->at.d_tilde, &s->at.tau_tilde, &s->at.e_p}) r->Get(v);
  r->Get(&s->at.w1);
  r->Get(&s->state);
  r->Get(&s->route_samples);
  r->Get(&s->route_directions);
  r->Get(&s->converged);
}

}  // namespace

std::string PackRunRecord(const RunRecord& rr) {
  ByteWriter w;
  w.Put(rr.scenario);
  w.Put(rr.status);
  w.Put(rr.message);
  w.Put(rr.V_T0);
  w.Put(rr.max_V_T);
  w.Put(rr.t_max_V_T);
  w.Put(rr.steady_error_max);
  w.Put(rr.rmse_steady);
  w.Put(rr.samples);
  w.Put(rr.noisy);
  w.Put(rr.t);
  w.Put(rr.V_T);
  w.Put(rr.e_p);
  for (const Supremum* s : {&rr.suprema.beta_1, &rr.suprema.beta_2, &rr.suprema.psi_max, &rr.suprema.y_max}) Put(&w, *s);
  return w.bytes();
}

RunRecord UnpackRunRecord(const std::string& bytes) {
  RunRecord rr;
  ByteReader r(bytes);
  r.Get(&rr.scenario);
  r.Get(&rr.status);
  r.Get(&rr.message);
  r.Get(&rr.V_T0);
  r.Get(&rr.max_V_T);
  r.Get(&rr.t_max_V_T);
  r.Get(&rr.steady_error_max);
  r.Get(&rr.rmse_steady);
  r.Get(&rr.samples);
  r.Get(&rr.noisy);
  r.Get(&rr.t);
  r.Get(&rr.V_T);
  r.Get(&rr.e_p);
  for (Supremum* s : {&rr.suprema.beta_1, &rr.suprema.beta_2, &rr.suprema.psi_max, &rr.suprema.y_max}) Get(&r, s);
  r.ExpectEnd();
  return rr;
}

std::vector<RunRecord> RunScenarios(const control::DobDscGains& gains,
                                    const model::Airframe& airframe,
                                    const std::vector<scenario::Scenario>& scenarios,
                                    const sim::SimulationOptions& simulation,
                                    const cost::MetricsOptions& metrics, int threads) {
  const control::DobDscController controller(gains, airframe);
  const int n = static_cast<int>(scenarios.size());
  // Runs are independent: in an MPI job where every rank verifies alike they are split over
  // the ranks and their records gathered bit for bit (cluster::MapBlocks).
  const std::vector<std::string> packed = cluster::MapBlocks(n, "runs", [&](long long b, long long e) {
  std::vector<RunRecord> runs(static_cast<std::size_t>(e - b));
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(static, 1)
  for (long long i = b; i < e; ++i) {
    const scenario::Scenario& s = scenarios[static_cast<std::size_t>(i)];
    RunRecord& rr = runs[static_cast<std::size_t>(i - b)];
    rr.scenario = s.name;
    rr.noisy = s.noise.enabled();
    rr.V_T0 = InitialVT(gains, airframe, s);
    const RecordingController rec(controller);
    const sim::ClosedLoop loop(airframe, rec, s);
    const sim::ClosedLoop plain(airframe, controller, s);  // for noise-free x' in the observer
    cost::MetricsAccumulator acc(loop.plant_airframe(), metrics);
    CertifyObserver obs(gains, airframe, plain, rec, &rr);
    sim::ObserverList both({&acc, &obs});
    const sim::SimulationResult res = sim::Simulate(loop, simulation, &both);
    const cost::Metrics m = acc.Finish(res);
    rr.status = std::string(sim::ToString(res.status));
    rr.message = res.message;
    rr.steady_error_max = m.err_max_steady;
    rr.rmse_steady = m.rmse_steady;
    SetEvidence(&rr.suprema, "trajectory", rr.samples);
  }
  std::vector<std::string> out;
  for (const RunRecord& rr : runs) out.push_back(PackRunRecord(rr));
  return out;
  });
  std::vector<RunRecord> runs;
  runs.reserve(packed.size());
  for (const std::string& p : packed) runs.push_back(UnpackRunRecord(p));
  return runs;
}

sim::SimulationResult VisitRunStates(
    const control::DobDscGains& gains, const model::Airframe& airframe,
    const scenario::Scenario& scenario, const sim::SimulationOptions& simulation,
    const std::function<void(const sim::Sample&, const LoopState&)>& visit) {
  const control::DobDscController controller(gains, airframe);
  const RecordingController rec(controller);
  const sim::ClosedLoop loop(airframe, rec, scenario);
  StateVisitor obs(rec, visit);
  return sim::Simulate(loop, simulation, &obs);
}

Suprema TrajectorySuprema(const std::vector<RunRecord>& runs) {
  Suprema s;
  std::int64_t total = 0;
  for (const RunRecord& r : runs) {
    total += r.samples;
    auto take = [](Supremum* into, const Supremum& from) {
      if (from.state.empty()) return;
      if (into->state.empty() || from.value > into->value) *into = from;
    };
    take(&s.beta_1, r.suprema.beta_1);
    take(&s.beta_2, r.suprema.beta_2);
    take(&s.psi_max, r.suprema.psi_max);
    take(&s.y_max, r.suprema.y_max);
  }
  SetEvidence(&s, "trajectory", total);
  return s;
}

namespace {

constexpr int kQuantities = 4;  // beta_1, beta_2, psi_max, y_max
constexpr int kDims = kErrorDims + 4;  // coordinates, e_p (3), t

/// One candidate point of Q1 x Q2 in optimisation coordinates.
struct SetPoint {
  int scenario = 0;
  Eigen::Matrix<double, kDims, 1> v = Eigen::Matrix<double, kDims, 1>::Zero();
};

/// Evaluates the four quantities at a set point; false when the point is not a valid state.
class SetEvaluator {
 public:
  SetEvaluator(const control::DobDscGains& gains, const model::Airframe& airframe,
               const std::vector<scenario::Scenario>& scenarios, double r)
      : gains_(gains), airframe_(airframe), scenarios_(scenarios), r_(r),
        controller_(gains, airframe) {
    for (const auto& s : scenarios) {
      loops_.push_back(std::make_unique<sim::ClosedLoop>(airframe, controller_, s));
    }
  }

  /// Coordinates clipped to the ball of radius r.
  [[nodiscard]] ErrorCoordinates Coordinates(const SetPoint& p) const {
    ErrorVector c = p.v.head<kErrorDims>();
    const double n = c.norm();
    if (n > r_) c *= r_ / n;
    return ErrorCoordinates::Unpack(c, p.v.segment<3>(kErrorDims));
  }

  bool Evaluate(const SetPoint& p, double out[kQuantities], ErrorCoordinates* coords,
                LoopState* x) const {
    const scenario::Scenario& s = scenarios_[static_cast<std::size_t>(p.scenario)];
    const double t = p.v[kDims - 1];
    *coords = Coordinates(p);
    if (!StateFromErrors(gains_, airframe_, *coords, s.reference.Sample(t), s.d.Value(t),
                         s.tau_d.Value(t), x)) {
      return false;
    }
    const PointRates pr =
        EvaluatePointRates(gains_, airframe_, *loops_[static_cast<std::size_t>(p.scenario)], t, *x);
    out[0] = pr.alpha1_dot.norm();
    out[1] = pr.alpha2_dot.norm();
    out[2] = pr.psi;
    out[3] = pr.y;
    for (int i = 0; i < kQuantities; ++i) {
      if (!std::isfinite(out[i])) return false;
    }
    return true;
  }

 private:
  const control::DobDscGains& gains_;
  const model::Airframe& airframe_;
  const std::vector<scenario::Scenario>& scenarios_;
  double r_;
  control::DobDscController controller_;
  std::vector<std::unique_ptr<sim::ClosedLoop>> loops_;
};

struct LocalTask {
  int quantity = 0;
  SetPoint start;
  bool direction = false;  ///< Started along the top singular direction (else a worst sample).
};

/// The unit direction of the error coordinates in which quantity qi grows fastest at a point:
/// the top right singular vector of the Jacobian of alpha_1' (qi = 0) or alpha_2' (qi = 1), the
/// gradient of psi (2) or of the larger sec^2 (3); by forward mode (Dual<double, 20>) through
/// RatesAtT. Zero when the point is not valid.
ErrorVector SteepestDirection(const control::DobDscGains& gains, const model::Airframe& airframe,
                              const scenario::Scenario& s, const ErrorCoordinates& c, double t,
                              int qi) {
  using D = Dual<double, kErrorDims>;
  RegionPointT<D> pt;
  const ErrorVector packed = c.Packed();
  for (int i = 0; i < kErrorDims; ++i) pt.c[static_cast<std::size_t>(i)] = D::Variable(packed[i], i);
  const scenario::ReferenceSample r = s.reference.Sample(t);
  const Eigen::Vector3d d = s.d.Value(t), tau_d = s.tau_d.Value(t);
  for (int i = 0; i < 3; ++i) {
    pt.e_p[i] = D(c.e_p[i]);
    pt.r.p[i] = D(0.0);
    pt.r.v[i] = D(r.v[i]);
    pt.r.a[i] = D(r.a[i]);
    pt.r.j[i] = D(r.j[i]);
    pt.d[i] = D(d[i]);
    pt.tau_d[i] = D(tau_d[i]);
  }
  pt.r.psi = D(r.psi);
  pt.r.psi_dot = D(r.psi_dot);
  pt.r.psi_ddot = D(r.psi_ddot);
  pt.r.psi_dddot = D(r.psi_dddot);
  const RatesT<D> f = RatesAtT<D>(gains, airframe, pt);
  if (f.eps1.a == 0.0) return ErrorVector::Zero();
  std::vector<const D*> rows;
  if (qi == 0) rows = {&f.alpha1_dot[0], &f.alpha1_dot[1]};
  if (qi == 1) rows = {&f.alpha2_dot[0], &f.alpha2_dot[1], &f.alpha2_dot[2]};
  if (qi == 2) rows = {&f.psi};
  if (qi == 3) rows = {f.y_phi.a >= f.y_theta.a ? &f.y_phi : &f.y_theta};
  Eigen::MatrixXd J(static_cast<int>(rows.size()), kErrorDims);
  for (int i = 0; i < J.rows(); ++i) {
    for (int k = 0; k < kErrorDims; ++k) J(i, k) = rows[static_cast<std::size_t>(i)]->v[static_cast<std::size_t>(k)];
  }
  if (!J.allFinite() || J.norm() == 0.0) return ErrorVector::Zero();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  return svd.matrixV().col(0);
}

struct LocalResult {
  double value = -1.0;
  SetPoint best;
  std::int64_t evaluations = 0;
};

struct ObjectiveData {
  const SetEvaluator* eval;
  int quantity;
  int scenario;
  double best;
  SetPoint best_point;
  std::int64_t evaluations;
};

double Objective(unsigned n, const double* v, double* /*grad*/, void* data) {
  auto* d = static_cast<ObjectiveData*>(data);
  SetPoint p;
  p.scenario = d->scenario;
  for (unsigned i = 0; i < n; ++i) p.v[static_cast<int>(i)] = v[i];
  double q[kQuantities];
  ErrorCoordinates c;
  LoopState x;
  ++d->evaluations;
  if (!d->eval->Evaluate(p, q, &c, &x)) return 0.0;
  if (q[d->quantity] > d->best) {
    d->best = q[d->quantity];
    d->best_point = p;
  }
  return q[d->quantity];
}

}  // namespace

Suprema SetSampledSuprema(const control::DobDscGains& gains, const model::Airframe& airframe,
                          const std::vector<scenario::Scenario>& scenarios,
                          const ClassBounds& bounds, double mu_2, const CertifyOptions& options,
                          int threads, const CertifiedRegion* region) {
  const double r = std::sqrt(2.0 * mu_2);
  Eigen::Vector3d R;
  for (int i = 0; i < 3; ++i) R[i] = std::max(bounds.e_p0_abs[i], r / gains.Gamma_p[i]);
  const SetEvaluator eval(gains, airframe, scenarios, r);
  const int n = options.samples;
  const int ns = static_cast<int>(scenarios.size());
  std::vector<SetPoint> points(static_cast<std::size_t>(n));
  std::vector<std::array<double, kQuantities>> values(static_cast<std::size_t>(n));
  std::vector<char> valid(static_cast<std::size_t>(n), 0);
  const int nthreads = std::max(1, threads);
  // The three loops below are maps over independent items (sample i draws from
  // SplitSeed(seed, i)); in an MPI job where every rank verifies alike (cluster::Splittable)
  // their items are split over the ranks and the values gathered bit for bit
  // (cluster::MapValues), so the fixed-order reductions after them are the same on every rank.
  // A sample's values: valid, the four quantities, the point (scenario, v).
  constexpr int kSampleItem = 1 + kQuantities + 1 + kDims;
  const std::vector<double> sampled = cluster::MapValues(n, kSampleItem, "samples", [&](long long b, long long e, double* out) {
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (long long i = b; i < e; ++i) {
      const std::uint64_t base = SplitSeed(options.seed, static_cast<std::uint64_t>(i));
      SetPoint p;
      p.scenario = static_cast<int>(i % ns);
      ErrorVector g;
      for (int k = 0; k < kErrorDims; ++k) g[k] = StandardNormalAt(base, static_cast<std::uint64_t>(k));
      const double u = UniformOpen(Mix64(base ^ 0xA5A5A5A5A5A5A5A5ull));
      const double radius = r * std::pow(u, 1.0 / kErrorDims);
      p.v.head<kErrorDims>() = g.normalized() * radius;
      for (int k = 0; k < 3; ++k) {
        const double uk = UniformOpen(Mix64(SplitSeed(base, 100 + static_cast<std::uint64_t>(k))));
        p.v[kErrorDims + k] = R[k] * (2.0 * uk - 1.0);
      }
      p.v[kDims - 1] = bounds.t_ref * UniformOpen(Mix64(SplitSeed(base, 200)));
      ErrorCoordinates c;
      LoopState x;
      double q[kQuantities] = {0.0, 0.0, 0.0, 0.0};
      double* o = out + (i - b) * kSampleItem;
      o[0] = eval.Evaluate(p, q, &c, &x) ? 1.0 : 0.0;
      for (int k = 0; k < kQuantities; ++k) o[1 + k] = o[0] != 0.0 ? q[k] : 0.0;
      o[1 + kQuantities] = p.scenario;
      for (int k = 0; k < kDims; ++k) o[2 + kQuantities + k] = p.v[k];
    }
  });
  for (int i = 0; i < n; ++i) {
    const double* o = sampled.data() + static_cast<std::size_t>(i) * kSampleItem;
    valid[static_cast<std::size_t>(i)] = o[0] != 0.0 ? 1 : 0;
    for (int k = 0; k < kQuantities; ++k) values[static_cast<std::size_t>(i)][k] = o[1 + k];
    SetPoint& p = points[static_cast<std::size_t>(i)];
    p.scenario = static_cast<int>(o[1 + kQuantities]);
    for (int k = 0; k < kDims; ++k) p.v[k] = o[2 + kQuantities + k];
  }
  // Region points: odd samples again, with exogenous values drawn from the region's ranges.
  std::vector<std::array<double, kExoDims>> region_exo;
  std::vector<std::array<double, kQuantities>> region_values;
  std::vector<char> region_valid;
  if (region != nullptr) {
    const int nr = n / 2;
    region_exo.resize(static_cast<std::size_t>(nr));
    region_values.resize(static_cast<std::size_t>(nr));
    region_valid.assign(static_cast<std::size_t>(nr), 0);
    // A region point's values: valid, the four quantities, its exogenous values.
    constexpr int kRegionItem = 1 + kQuantities + kExoDims;
    const std::vector<double> got = cluster::MapValues(nr, kRegionItem, "region", [&](long long b, long long e, double* out) {
#pragma omp parallel for num_threads(nthreads) schedule(static)
      for (long long k = b; k < e; ++k) {
        const long long i = 2 * k + 1;
        const std::uint64_t base = SplitSeed(options.seed, static_cast<std::uint64_t>(i));
        std::array<double, kExoDims> exo{};
        for (int x = 0; x < kExoDims; ++x) {
          const ValueRange& vr = region->exo[static_cast<std::size_t>(x)];
          const double u = UniformOpen(Mix64(SplitSeed(base, 300 + static_cast<std::uint64_t>(x))));
          exo[static_cast<std::size_t>(x)] = vr.lo + (vr.hi - vr.lo) * u;
        }
        const SetPoint& p = points[static_cast<std::size_t>(i)];
        const ErrorCoordinates c = eval.Coordinates(p);
        const ErrorVector packed = c.Packed();
        double q[kQuantities] = {0.0, 0.0, 0.0, 0.0};
        double* o = out + (k - b) * kRegionItem;
        o[0] = RegionPointQuantities(gains, airframe, packed.data(), c.e_p, exo.data(), q) ? 1.0 : 0.0;
        for (int m = 0; m < kQuantities; ++m) o[1 + m] = o[0] != 0.0 ? q[m] : 0.0;
        for (int x = 0; x < kExoDims; ++x) o[1 + kQuantities + x] = exo[static_cast<std::size_t>(x)];
      }
    });
    for (int k = 0; k < nr; ++k) {
      const double* o = got.data() + static_cast<std::size_t>(k) * kRegionItem;
      region_valid[static_cast<std::size_t>(k)] = o[0] != 0.0 ? 1 : 0;
      for (int m = 0; m < kQuantities; ++m) region_values[static_cast<std::size_t>(k)][m] = o[1 + m];
      for (int x = 0; x < kExoDims; ++x) region_exo[static_cast<std::size_t>(k)][static_cast<std::size_t>(x)] = o[1 + kQuantities + x];
    }
  }
  // Local maximisation from the worst samples of each quantity (ties: lower index first).
  std::vector<LocalTask> tasks;
  for (int qi = 0; qi < kQuantities; ++qi) {
    std::vector<int> order;
    for (int i = 0; i < n; ++i) {
      if (valid[static_cast<std::size_t>(i)]) order.push_back(i);
    }
    const int m = std::min<int>(options.local_starts, static_cast<int>(order.size()));
    std::partial_sort(order.begin(), order.begin() + m, order.end(), [&](int a, int b) {
      const double va = values[static_cast<std::size_t>(a)][qi];
      const double vb = values[static_cast<std::size_t>(b)][qi];
      return va > vb || (va == vb && a < b);
    });
    for (int k = 0; k < m; ++k) tasks.push_back({qi, points[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])]});
    // Two more starts on the boundary of the ball, along +- the steepest direction at the
    // worst sample: for a loop that is nearly linear on the set they start at the maximum.
    if (m > 0 && options.local_starts > 0) {
      const SetPoint& w = points[static_cast<std::size_t>(order[0])];
      const scenario::Scenario& s = scenarios[static_cast<std::size_t>(w.scenario)];
      const ErrorVector dir = SteepestDirection(gains, airframe, s, eval.Coordinates(w), w.v[kDims - 1], qi);
      if (dir.norm() > 0.0) {
        for (double sign : {1.0, -1.0}) {
          SetPoint p = w;
          p.v.head<kErrorDims>() = sign * r * dir;
          tasks.push_back({qi, p, true});
        }
      }
    }
  }
  std::vector<LocalResult> local(tasks.size());
  const int nt = static_cast<int>(tasks.size());
  // A local maximisation's result: its best value, evaluations, and best point (scenario, v).
  constexpr int kLocalItem = 2 + 1 + kDims;
  const std::vector<double> maxima = cluster::MapValues(nt, kLocalItem, "local", [&](long long b, long long e, double* out) {
#pragma omp parallel for num_threads(nthreads) schedule(static, 1)
  for (long long ti = b; ti < e; ++ti) {
    const LocalTask& task = tasks[static_cast<std::size_t>(ti)];
    nlopt::opt opt(nlopt::LN_BOBYQA, kDims);
    std::vector<double> lb(kDims), ub(kDims), step(kDims), v(kDims);
    for (int k = 0; k < kErrorDims; ++k) {
      lb[k] = -r;
      ub[k] = r;
      step[k] = 0.1 * r;
    }
    for (int k = 0; k < 3; ++k) {
      lb[kErrorDims + k] = -R[k];
      ub[kErrorDims + k] = R[k];
      step[kErrorDims + k] = 0.1 * R[k];
    }
    lb[kDims - 1] = 0.0;
    ub[kDims - 1] = bounds.t_ref;
    step[kDims - 1] = 0.05 * bounds.t_ref;
    for (int k = 0; k < kDims; ++k) {
      v[k] = std::clamp(task.start.v[k], lb[k], ub[k]);
      // BOBYQA needs room for its initial step inside the bounds.
      step[k] = std::max(1e-12, std::min(step[k], 0.5 * (ub[k] - lb[k])));
    }
    ObjectiveData data{&eval, task.quantity, task.start.scenario, -1.0, task.start, 0};
    opt.set_lower_bounds(lb);
    opt.set_upper_bounds(ub);
    opt.set_initial_step(step);
    opt.set_max_objective(Objective, &data);
    opt.set_maxeval(options.local_evaluations);
    opt.set_xtol_rel(1e-10);
    double f = 0.0;
    try {
      opt.optimize(v, f);
    } catch (const std::exception&) {
      // Roundoff or a forced stop: keep the best point seen (recorded by the objective).
    }
    double* o = out + (ti - b) * kLocalItem;
    o[0] = data.best;
    o[1] = static_cast<double>(data.evaluations);  // exact: far below 2^53
    o[2] = data.best_point.scenario;
    for (int k = 0; k < kDims; ++k) o[3 + k] = data.best_point.v[k];
  }
  });
  for (int ti = 0; ti < nt; ++ti) {
    const double* o = maxima.data() + static_cast<std::size_t>(ti) * kLocalItem;
    LocalResult& l = local[static_cast<std::size_t>(ti)];
    l.value = o[0];
    l.evaluations = static_cast<std::int64_t>(o[1]);
    l.best.scenario = static_cast<int>(o[2]);
    for (int k = 0; k < kDims; ++k) l.best.v[k] = o[3 + k];
  }
  // Fixed-order reductions: samples in index order, then local results in task order.
  Suprema s;
  Supremum* sup[kQuantities] = {&s.beta_1, &s.beta_2, &s.psi_max, &s.y_max};
  std::int64_t evaluations = n;
  for (int i = 0; i < n; ++i) {
    if (!valid[static_cast<std::size_t>(i)]) continue;
    const SetPoint& p = points[static_cast<std::size_t>(i)];
    bool need = false;
    for (int qi = 0; qi < kQuantities; ++qi) {
      need = need || sup[qi]->state.empty() || values[static_cast<std::size_t>(i)][qi] > sup[qi]->value;
    }
    if (!need) continue;
    ErrorCoordinates c;
    LoopState x;
    double q[kQuantities];
    eval.Evaluate(p, q, &c, &x);
    const std::string& name = scenarios[static_cast<std::size_t>(p.scenario)].name;
    for (int qi = 0; qi < kQuantities; ++qi) {
      sup[qi]->Offer(q[qi], name, p.v[kDims - 1], "random_sample", c, x);
    }
  }
  for (std::size_t k = 0; k < region_valid.size(); ++k) {
    if (!region_valid[k]) continue;
    ++evaluations;
    bool need = false;
    for (int qi = 0; qi < kQuantities; ++qi) {
      need = need || sup[qi]->state.empty() || region_values[k][qi] > sup[qi]->value;
    }
    if (!need) continue;
    const SetPoint& p = points[2 * k + 1];
    const ErrorCoordinates c = eval.Coordinates(p);
    RegionPointT<double> pt;
    const ErrorVector packed = c.Packed();
    for (int i = 0; i < kErrorDims; ++i) pt.c[static_cast<std::size_t>(i)] = packed[i];
    pt.e_p = c.e_p;
    const auto& e = region_exo[k];
    for (int i = 0; i < 3; ++i) {
      pt.r.v[i] = e[static_cast<std::size_t>(i)];
      pt.r.a[i] = e[static_cast<std::size_t>(3 + i)];
      pt.r.j[i] = e[static_cast<std::size_t>(6 + i)];
      pt.d[i] = e[static_cast<std::size_t>(13 + i)];
      pt.tau_d[i] = e[static_cast<std::size_t>(16 + i)];
    }
    pt.r.psi = e[9];
    pt.r.psi_dot = e[10];
    pt.r.psi_ddot = e[11];
    pt.r.psi_dddot = e[12];
    const LoopStateT<double> xs = ErrorDynamicsAt<double>(gains, airframe, pt).x;
    LoopState x(kLoopStates);
    for (int i = 0; i < kLoopStates; ++i) x[i] = xs[i];
    for (int qi = 0; qi < kQuantities; ++qi) {
      sup[qi]->Offer(region_values[k][qi], "(region)", std::nan(""), "random_region_point", c, x);
    }
  }
  for (std::size_t ti = 0; ti < tasks.size(); ++ti) {
    evaluations += local[ti].evaluations;
    const int qi = tasks[ti].quantity;
    if (!(local[ti].value > sup[qi]->value)) continue;
    ErrorCoordinates c;
    LoopState x;
    double q[kQuantities];
    if (!eval.Evaluate(local[ti].best, q, &c, &x)) continue;
    sup[qi]->Offer(q[qi], scenarios[static_cast<std::size_t>(local[ti].best.scenario)].name,
                   local[ti].best.v[kDims - 1], "local_max", c, x);
  }
  // Convergence: the best local maximum from the worst samples against the best from the
  // steepest directions. Two routes that agree within kSampledAgreement say the estimate has
  // settled; a disagreement says the search is still finding higher values.
  for (int qi = 0; qi < kQuantities; ++qi) {
    double from_samples = -1.0, from_directions = -1.0;
    for (std::size_t ti = 0; ti < tasks.size(); ++ti) {
      if (tasks[ti].quantity != qi) continue;
      double& into = tasks[ti].direction ? from_directions : from_samples;
      into = std::max(into, local[ti].value);
    }
    Supremum& sp = *sup[qi];
    sp.route_samples = from_samples;
    sp.route_directions = from_directions;
    const double hi = std::max(from_samples, from_directions);
    const double lo = std::min(from_samples, from_directions);
    sp.converged = lo > 0.0 && (hi - lo) <= kSampledAgreement * hi;
  }
  SetEvidence(&s, "set-sampled", evaluations);
  return s;
}

}  // namespace quadtune::certify
