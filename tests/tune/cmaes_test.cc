// IPOP-CMA-ES (tune/cmaes.h) and the default search on functions with known optima, without any
// simulation: convergence, the feasibility rules, the budget used to the last evaluation,
// restarts, determinism, and the same bytes for any thread count and after a resume.
#include "tune/cmaes.h"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>

#include "tune/journal.h"

namespace quadtune::tune {
namespace {

Evaluation Feasible(double f) {
  Evaluation e;
  e.cost = f;
  e.feasible = true;
  return e;
}

BatchFn Batch(const std::function<Evaluation(const Eigen::VectorXd&)>& f,
              std::vector<Eigen::VectorXd>* seen = nullptr) {
  return [f, seen](const std::vector<Eigen::VectorXd>& us) {
    std::vector<Evaluation> out;
    for (const auto& u : us) {
      EXPECT_TRUE((u.array() >= 0.0).all() && (u.array() <= 1.0).all()) << u.transpose();
      if (seen != nullptr) seen->push_back(u);
      out.push_back(f(u));
    }
    return out;
  };
}

const std::function<bool()> kNeverStop = [] { return false; };

TEST(CmaesTest, ReflectsIntoTheUnitBox) {
  EXPECT_DOUBLE_EQ(ReflectIntoUnit(0.3), 0.3);
  EXPECT_DOUBLE_EQ(ReflectIntoUnit(-0.2), 0.2);
  EXPECT_DOUBLE_EQ(ReflectIntoUnit(1.3), 0.7);
  EXPECT_DOUBLE_EQ(ReflectIntoUnit(2.5), 0.5);
  EXPECT_DOUBLE_EQ(ReflectIntoUnit(-1.25), 0.75);
  EXPECT_DOUBLE_EQ(ReflectIntoUnit(std::nan("")), 0.5);
}

// A well-conditioned quadratic: CMA-ES converges linearly, so 3000 evaluations in 6 dimensions
// reach far below 1e-6 in u; 1e-5 leaves a margin of an order of magnitude.
constexpr double kSphereTol = 1e-5;

TEST(CmaesTest, FindsTheMinimumOfAnEllipsoidInTheBox) {
  const Eigen::VectorXd c = (Eigen::VectorXd(6) << 0.1, 0.9, 0.35, 0.5, 0.72, 0.03).finished();
  Eigen::VectorXd best;
  double fbest = INFINITY;
  const auto f = [&](const Eigen::VectorXd& u) {
    double v = 0.0;
    for (int i = 0; i < 6; ++i) v += std::pow(10.0, i / 2.0) * std::pow(u[i] - c[i], 2);
    if (v < fbest) fbest = v, best = u;
    return Feasible(v);
  };
  CmaesOptions o;
  o.seed = 3;
  o.tol_x = 1e-12;
  const CmaesResult r = RunCmaes(Eigen::VectorXd::Constant(6, 0.5), 3000, o, Batch(f), kNeverStop);
  EXPECT_EQ(r.evaluations, 3000);
  EXPECT_EQ(r.termination, "MAXEVAL_REACHED");
  EXPECT_LT((best - c).cwiseAbs().maxCoeff(), kSphereTol);
}

// min u0 + u1 s.t. |u - (0.5, 0.5)|^2 <= 0.09: the optimum is 0.5 - 0.3/sqrt(2) in both
// coordinates, on the constraint. Ranking by the feasibility rules must reach it; 2e-3 is
// about the step size left after 2000 evaluations on an active constraint.
TEST(CmaesTest, FeasibilityRankingReachesAConstrainedOptimum) {
  double fbest = INFINITY;
  Eigen::VectorXd best;
  const auto f = [&](const Eigen::VectorXd& u) {
    Evaluation e;
    e.cost = u[0] + u[1];
    e.constraints = {(u.array() - 0.5).square().sum() - 0.09};
    e.feasible = e.constraints[0] <= 0.0;
    if (e.feasible && e.cost < fbest) fbest = e.cost, best = u;
    return e;
  };
  CmaesOptions o;
  o.seed = 11;
  // Start infeasible, in a corner: the feasible disc must be found first.
  (void)RunCmaes(Eigen::Vector2d(0.98, 0.98), 2000, o, Batch(f), kNeverStop);
  ASSERT_TRUE(std::isfinite(fbest));
  const double opt = 0.5 - 0.3 / std::sqrt(2.0);
  EXPECT_NEAR(best[0], opt, 2e-3);
  EXPECT_NEAR(best[1], opt, 2e-3);
}

TEST(CmaesTest, UsesTheWholeBudgetAndRestartsWithLargerPopulations) {
  // Rastrigin in u: many local minima, so runs stagnate and IPOP restarts.
  const auto f = [](const Eigen::VectorXd& u) {
    double v = 10.0 * u.size();
    for (int i = 0; i < u.size(); ++i) {
      const double x = 10.0 * (u[i] - 0.37);
      v += x * x - 10.0 * std::cos(2.0 * std::numbers::pi * x);
    }
    return Feasible(v);
  };
  for (int budget : {1, 7, 137, 4000}) {
    std::vector<Eigen::VectorXd> seen;
    const CmaesResult r = RunCmaes(Eigen::VectorXd::Constant(3, 0.9), budget, CmaesOptions{}, Batch(f, &seen), kNeverStop);
    EXPECT_EQ(r.evaluations, budget);
    EXPECT_EQ(static_cast<int>(seen.size()), budget);
    if (budget == 4000) {
      EXPECT_GE(r.restarts, 2);
    }
  }
}

TEST(CmaesTest, IsAPureFunctionOfStartBudgetAndSeed) {
  const auto f = [](const Eigen::VectorXd& u) { return Feasible(std::sin(7.0 * u[0]) + u.squaredNorm()); };
  std::vector<Eigen::VectorXd> a, b, c;
  CmaesOptions o;
  o.seed = 5;
  (void)RunCmaes(Eigen::VectorXd::Constant(4, 0.2), 300, o, Batch(f, &a), kNeverStop);
  (void)RunCmaes(Eigen::VectorXd::Constant(4, 0.2), 300, o, Batch(f, &b), kNeverStop);
  o.seed = 6;
  (void)RunCmaes(Eigen::VectorXd::Constant(4, 0.2), 300, o, Batch(f, &c), kNeverStop);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << i;
  EXPECT_NE(a[0], c[0]);
}

TEST(CmaesTest, StopsAtTheNextGenerationWhenAsked) {
  int calls = 0;
  const auto f = [&](const Eigen::VectorXd& u) {
    ++calls;
    return Feasible(u.squaredNorm());
  };
  const CmaesResult r = RunCmaes(Eigen::VectorXd::Constant(3, 0.5), 1000, CmaesOptions{}, Batch(f),
                                 [&] { return calls >= 50; });
  EXPECT_EQ(r.termination, "FORCED_STOP");
  EXPECT_LT(r.evaluations, 50 + 10);  // at most one generation (lambda = 7 for n = 3) past it
  EXPECT_EQ(r.evaluations, calls);
}

SearchSpace Box(int n) {
  std::vector<Parameter> p;
  for (int i = 0; i < n; ++i) p.push_back({"x" + std::to_string(i), "K1", {0}, -3.0, 3.0, false});
  return SearchSpace(p);
}

TEST(DefaultSearchTest, SplitsTheBudgetWithoutCeres) {
  const auto s = DefaultStages(500, 8);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].algorithm, "cmaes");
  EXPECT_EQ(s[1].algorithm, "minimax");
  EXPECT_EQ(1 + s[0].evaluations + s[1].evaluations, 500);  // the initial point is the first
  EXPECT_EQ(s[1].evaluations, 45);                           // 5 (n + 1)
  EXPECT_EQ(DefaultStages(200, 8)[1].evaluations, 40);       // a fifth
  for (const auto& st : DefaultStages(kMinDefaultEvaluations, 1)) EXPECT_GT(st.evaluations, 0);
}

// The whole budget is used: CMA-ES to its last evaluation, the local stage by restarts after it
// converges (a sphere converges long before 400 evaluations).
TEST(DefaultSearchTest, UsesTheWholeBudgetAndFindsTheOptimum) {
  const Eigen::Vector3d c(1.0, -0.5, 2.0);
  const ObjectiveFn f = [&](const Eigen::VectorXd& x, bool) { return Feasible((x - c).squaredNorm()); };
  TunerOptions o;
  o.stages = DefaultStages(1000, 3);  // the local stage: 20 evaluations
  o.threads = 1;
  o.xtol_rel = 1e-6;
  const TuneSummary s = Tune(f, Box(3), Eigen::Vector3d::Zero(), o, nullptr, nullptr, nullptr);
  EXPECT_EQ(s.evaluations, 1000);
  EXPECT_EQ(s.stages[1].evaluations, o.stages[1].evaluations);
  EXPECT_LT((s.best_x - c).cwiseAbs().maxCoeff(), 1e-3);
}

// The minimax stage on max(term_1, term_2, term_3) with a hard constraint: the optimum sits
// on the kink where terms 1 and 2 are equal. Terms: (x - 1)^2 + y^2, (x + 1)^2 + y^2, and a
// term that is never the largest there; constraint y >= 0.25 is active, so the optimum is
// (0, 0.25) with cost 1.0625. COBYLA on the epigraph meets it to its xtol; 1e-4 in x is a
// hundred times that on the [-3, 3] box.
TEST(DefaultSearchTest, MinimaxStageSolvesTheEpigraphOfAMax) {
  int calls = 0;
  const ObjectiveFn f = [&](const Eigen::VectorXd& x, bool) {
    ++calls;
    Evaluation e;
    e.terms = {std::pow(x[0] - 1.0, 2) + x[1] * x[1], std::pow(x[0] + 1.0, 2) + x[1] * x[1],
               0.5 * x.squaredNorm()};
    e.cost = std::max({e.terms[0], e.terms[1], e.terms[2]});
    e.constraints = {0.25 - x[1]};
    e.feasible = e.constraints[0] <= 0.0;
    return e;
  };
  TunerOptions o;
  o.stages = {{"minimax", 400}};
  o.threads = 1;
  o.xtol_rel = 1e-7;
  const TuneSummary s = Tune(f, Box(2), Eigen::Vector2d(1.5, 2.0), o, nullptr, nullptr, nullptr);
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.best_x[0], 0.0, 1e-4);
  EXPECT_NEAR(s.best_x[1], 0.25, 1e-4);
  EXPECT_NEAR(s.best_cost, 1.0625, 1e-6);
  EXPECT_EQ(s.evaluations, 1 + 400) << s.stages[0].termination;  // restarted until the budget was spent
  EXPECT_EQ(calls, s.evaluations);
}

// A noisy multimodal function with a hard constraint, two starts: the bytes do not depend on
// the thread count (a CMA-ES generation is one parallel batch when a start owns the threads).
TEST(DefaultSearchTest, SameBytesForOneAndTwoThreadsAndAfterAResume) {
  const ObjectiveFn f = [](const Eigen::VectorXd& x, bool) {
    Evaluation e;
    e.cost = 0.0;
    for (int i = 0; i < x.size(); ++i) e.cost += x[i] * x[i] - 2.0 * std::cos(3.0 * x[i]);
    e.constraints = {0.5 - x[0]};  // x0 >= 0.5
    e.feasible = e.constraints[0] <= 0.0;
    return e;
  };
  const Eigen::Vector3d x0(2.5, 2.5, -2.5);
  for (int starts : {1, 2}) {
    TuneSummary s[2];
    for (int t = 1; t <= 2; ++t) {
      TunerOptions o;
      o.stages = DefaultStages(300, 3);
      o.starts = starts;
      o.threads = t;
      o.seed = 9;
      s[t - 1] = Tune(f, Box(3), x0, o, nullptr, nullptr, nullptr);
    }
    ASSERT_EQ(s[0].history.size(), s[1].history.size());
    for (std::size_t i = 0; i < s[0].history.size(); ++i) {
      EXPECT_EQ(s[0].history[i].u, s[1].history[i].u) << i;
      EXPECT_EQ(s[0].history[i].evaluation.cost, s[1].history[i].evaluation.cost) << i;
    }
    EXPECT_TRUE(s[0].feasible);
    EXPECT_GE(s[0].best_x[0], 0.5);
  }
  // Interrupted mid-CMA-ES, resumed from the journal: the uninterrupted run's result, nothing
  // simulated twice except the torn last line.
  const auto dir = std::filesystem::temp_directory_path() / ("quadtune_cmaes_resume_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "journal.jsonl").string();
  std::atomic<int> calls{0};
  std::atomic<bool> stop{false}, armed{false};
  const ObjectiveFn counted = [&](const Eigen::VectorXd& x, bool p) {
    if (++calls == 101 && armed) stop.store(true);
    return f(x, p);
  };
  TunerOptions o;
  o.stages = DefaultStages(300, 3);
  o.threads = 2;
  o.seed = 4;
  const TuneSummary reference = Tune(counted, Box(3), x0, o, nullptr, nullptr, nullptr);
  const int total = calls.load();
  calls = 0;
  armed = true;
  {
    JsonlJournal journal(path, false, "t");
    const TuneSummary first = Tune(counted, Box(3), x0, o, &journal, &stop, nullptr);
    EXPECT_TRUE(first.interrupted);
  }
  const int before = calls.load();
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 5);
  stop = false;
  armed = false;
  calls = 0;
  TuneSummary resumed;
  {
    JsonlJournal journal(path, true, "t");
    resumed = Tune(counted, Box(3), x0, o, &journal, &stop, nullptr);
  }
  EXPECT_EQ(resumed.best_u, reference.best_u);
  EXPECT_EQ(resumed.best_cost, reference.best_cost);
  EXPECT_EQ(resumed.evaluations, reference.evaluations);
  EXPECT_EQ(before + calls.load(), total + 1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace quadtune::tune
