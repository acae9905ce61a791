#include "app/guarantee.h"

#include "app/work.h"
#include "cluster/cluster.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "app/json_util.h"

#include "common/random.h"
#include "tune/parallel.h"

namespace quadtune::app {

namespace {

using nlohmann::ordered_json;

using internal::Num;

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// The noise stream of member i: its own seeds when the class varies them.
std::uint64_t NoiseStream(const assure::UncertaintyClass& u, std::uint64_t seed, long long i) {
  if (!u.vary_noise_seeds) return 0;
  // | 1: never 0, which means "the scenarios' own seeds".
  return SplitSeed(seed ^ 0x6E6F697365ull, static_cast<std::uint64_t>(i)) | 1u;
}

}  // namespace

problem::Problem GuaranteeMemberProblem(const problem::Problem& p, const GuaranteeMember& m) {
  return MemberProblem(p, m.x, m.noise_stream, "member_" + std::to_string(m.index));
}

GuaranteeResult PlanGuarantee(const GuaranteeInput& in) {
  const problem::Problem& p = in.problem;
  GuaranteeResult r;
  r.problem_name = p.name;
  r.controller = p.controller;
  r.requirements = RequirementsOf(p);
  r.parameters = p.uncertainty.parameters;
  r.options = p.uncertainty.guarantee;
  if (in.epsilon) r.options.epsilon = *in.epsilon;
  if (in.beta) r.options.beta = *in.beta;
  if (in.violations) r.options.violations = *in.violations;
  if (in.seed) r.options.seed = *in.seed;
  {
    assure::UncertaintyClass check = p.uncertainty;
    check.guarantee = r.options;
    std::vector<ValidationError> errors = assure::Validate(check);
    for (auto& e : errors) {
      // Name the command-line option when it overrode the file.
      if (e.key_path == "uncertainty.guarantee.epsilon" && in.epsilon) e.key_path = "--epsilon";
      if (e.key_path == "uncertainty.guarantee.beta" && in.beta) e.key_path = "--beta";
      if (e.key_path == "uncertainty.guarantee.violations" && in.violations) {
        e.key_path = "--violations";
      }
      if (e.file.empty() && e.key_path.rfind("uncertainty", 0) == 0) e.file = p.source_file;
    }
    ThrowIfAny(errors);
  }
  r.n = assure::ScenarioSampleSize(r.options.epsilon, r.options.beta, r.options.violations);
  if (r.n > kMaxGuaranteeMembers) {
    throw InputError("the guarantee needs N = " + std::to_string(r.n) + " members for epsilon = " +
                     Fmt("%g", r.options.epsilon) + ", beta = " + Fmt("%g", r.options.beta) +
                     "; at most " + std::to_string(kMaxGuaranteeMembers) +
                     " are run: choose a larger epsilon or beta");
  }
  RefuseAbsurdWork(EstimateWork(in.problem, static_cast<double>(r.n),
                                std::to_string(r.n) + " members"),
                   "quadtune guarantee");
  return r;
}

GuaranteeResult RunGuarantee(const GuaranteeInput& in) {
  const problem::Problem& p = in.problem;
  GuaranteeResult r = PlanGuarantee(in);
  r.threads = tune::ResolveThreads(in.threads);
  const auto t0 = std::chrono::steady_clock::now();
  r.members.resize(static_cast<std::size_t>(r.n));
  const auto& requirements = r.requirements;
  const auto& options = r.options;
  // Member i depends on (seed, i) only and writes members[i]: any thread count, same bytes.
  // In an MPI job each rank simulates its contiguous block of members and the outcomes are
  // gathered in index order (cluster.h), so any number of ranks gives the same bytes too; the
  // draws themselves are cheap and made on every rank.
  for (long long i = 0; i < r.n; ++i) {
    GuaranteeMember& m = r.members[static_cast<std::size_t>(i)];
    m.index = i;
    m.x = p.uncertainty.DrawMember(options.seed, static_cast<std::uint64_t>(i));
    m.noise_stream = NoiseStream(p.uncertainty, options.seed, static_cast<int>(i));
  }
  const int ranks = cluster::Size(), rank = cluster::Rank();
  const long long begin = cluster::BlockBegin(r.n, rank, ranks);
  const long long end = cluster::BlockBegin(r.n, rank + 1, ranks);
  auto run_block = [&] {
    tune::ParallelFor(static_cast<int>(end - begin), r.threads, [&](int k) {
      GuaranteeMember& m = r.members[static_cast<std::size_t>(begin + k)];
      const assure::MemberOutcome o = EvaluateMember(p, requirements, m.x, m.noise_stream, false);
      m.margins = o.margins;
      m.margin = o.margin;
      m.binding = o.worst_requirement;
    });
  };
  if (ranks == 1) {
    run_block();
  } else {
    // A failure inside one rank's block would leave the others waiting for its outcomes: it
    // ends the job, with its message (cluster::AbortJob).
    const auto b0 = std::chrono::steady_clock::now();
    try {
      run_block();
    } catch (const std::exception& e) {
      cluster::AbortJob(e.what(), 2);
    }
    cluster::FaultPoint("members");
    const auto b1 = std::chrono::steady_clock::now();
    r.block_seconds = std::chrono::duration<double>(b1 - b0).count();
    // Per member: its margins, then the binding requirement (an index, exact in a double).
    const int per = static_cast<int>(requirements.size()) + 1;
    std::vector<double> mine;
    mine.reserve(static_cast<std::size_t>((end - begin) * per));
    for (long long i = begin; i < end; ++i) {
      const GuaranteeMember& m = r.members[static_cast<std::size_t>(i)];
      mine.insert(mine.end(), m.margins.begin(), m.margins.end());
      mine.push_back(static_cast<double>(m.binding));
    }
    cluster::Barrier();  // the wait for the slowest block, timed apart from the message
    const auto b2 = std::chrono::steady_clock::now();
    r.wait_seconds = std::chrono::duration<double>(b2 - b1).count();
    const std::vector<double> all = cluster::AllGatherBlocks(mine, r.n, per);
    r.gather_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - b2).count();
    r.gather_bytes = static_cast<long long>(all.size() * sizeof(double));
    for (long long i = 0; i < r.n; ++i) {
      GuaranteeMember& m = r.members[static_cast<std::size_t>(i)];
      const auto* v = all.data() + i * per;
      m.margins.assign(v, v + per - 1);
      m.binding = static_cast<int>(v[per - 1]);
      m.margin = m.margins[static_cast<std::size_t>(m.binding)];
    }
  }
  for (const auto& m : r.members) {
    if (!(m.margin > 0.0)) r.violating.push_back(m.index);
    if (m.margin < r.members[static_cast<std::size_t>(r.worst)].margin) r.worst = m.index;
  }
  const long long v = static_cast<long long>(r.violating.size());
  r.holds = v <= r.options.violations;
  const std::string eps = Fmt("%g", r.options.epsilon), conf = Fmt("%.10g", 1.0 - r.options.beta);
  const double smallest = r.members[static_cast<std::size_t>(r.worst)].margin;
  if (r.holds) {
    r.statement = "with confidence " + conf + " (beta = " + Fmt("%g", r.options.beta) +
                  "), at most a share " + eps + " of the class violates a requirement: " +
                  std::to_string(r.n) + " i.i.d. members were run and " + std::to_string(v) +
                  " violated one (allowed: " + std::to_string(r.options.violations) +
                  "); smallest margin seen " + Fmt("%.4g", smallest);
  } else {
    r.statement = "NOT ESTABLISHED: " + std::to_string(v) + " of " + std::to_string(r.n) +
                  " i.i.d. members violated a requirement (allowed: " +
                  std::to_string(r.options.violations) + "); each is a counterexample that "
                  "quadtune simulate replays (violation_member_<i>.yaml in the run directory, the first 20)";
  }
  r.assumptions = {
      "the members are drawn i.i.d. from the declared distribution (uniform or clipped-normal per "
      "parameter, independent across parameters); the statement is about that distribution, not "
      "about a worst case",
      "nothing outside the declared class is covered (other airframes, trajectories, disturbance "
      "shapes, or parameters outside their ranges)",
      "the plant is the simulated model (rigid body (1)-(2), commanded thrust and torques applied "
      "as computed, no rotor dynamics), integrated with the problem's simulation options",
      std::string("measurement noise: ") +
          (p.uncertainty.vary_noise_seeds ? "each member draws its own noise seeds"
                                          : "every member uses the scenarios' own noise seeds")};
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string GuaranteeJson(const GuaranteeResult& r) {
  ordered_json j;
  j["schema_version"] = 1;
  j["kind"] = "guarantee";
  j["problem"] = r.problem_name;
  j["version"] = QUADTUNE_VERSION;
  j["controller"] = r.controller.type;
  j["gains"] = internal::GainsJson(r.controller);
  j["holds"] = r.holds;
  j["statement"] = r.statement;
  j["assumptions"] = r.assumptions;
  j["epsilon"] = r.options.epsilon;
  j["beta"] = r.options.beta;
  j["confidence"] = 1.0 - r.options.beta;
  j["violations_allowed"] = r.options.violations;
  j["seed"] = r.options.seed;
  j["n"] = r.n;
  j["n_rule"] = "smallest N with sum_{i<=k} C(N,i) eps^i (1-eps)^(N-i) <= beta";
  j["threads"] = r.threads;
  j["wall_seconds"] = r.wall_seconds;
  j["violating"] = r.violating;
  ordered_json reqs = ordered_json::array();
  for (const auto& q : r.requirements) reqs.push_back(q.name);
  j["requirements"] = reqs;
  ordered_json params = ordered_json::array();
  for (const auto& q : r.parameters) {
    ordered_json e = {{"name", q.name}, {"unit", q.unit}, {"min", q.min}, {"max", q.max},
                      {"distribution",
                       q.distribution == assure::Distribution::kNormal ? "normal" : "uniform"}};
    if (q.distribution == assure::Distribution::kNormal) {
      e["mean"] = q.mean;
      e["sd"] = q.sd;
    }
    params.push_back(e);
  }
  j["parameters"] = params;
  const auto& w = r.members[static_cast<std::size_t>(r.worst)];
  j["smallest_margin"] = {{"member", w.index}, {"margin", Num(w.margin)},
                          {"binding", r.requirements[static_cast<std::size_t>(w.binding)].name},
                          {"problem_file", "worst.yaml"}};
  // Per requirement: the smallest margin over the members (how close the class came) and how
  // many members violate it (a member may violate several).
  ordered_json per = ordered_json::array();
  for (std::size_t q = 0; q < r.requirements.size(); ++q) {
    double lo = std::numeric_limits<double>::infinity();
    long long violations = 0;
    for (const auto& m : r.members) {
      lo = std::min(lo, m.margins[q]);
      violations += !(m.margins[q] > 0.0);
    }
    per.push_back({{"requirement", r.requirements[q].name}, {"smallest_margin", Num(lo)},
                   {"violations", violations}});
  }
  j["per_requirement"] = per;
  ordered_json members = ordered_json::array();
  for (const auto& m : r.members) {
    members.push_back({{"index", m.index},
                       {"member", std::vector<double>(m.x.data(), m.x.data() + m.x.size())},
                       {"noise_stream", m.noise_stream},
                       {"margin", Num(m.margin)},
                       {"margins", m.margins}});
  }
  j["member_columns"] = {{"member", "parameters in the order of `parameters`"},
                         {"margins", "in the order of `requirements`"}};
  j["members"] = members;
  return j.dump(2) + "\n";
}

}  // namespace quadtune::app
