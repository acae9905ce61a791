#include "tune/tuner.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <map>
#include <mutex>
#include <string>
#include <stdexcept>

#include <ceres/ceres.h>
#include <nlopt.hpp>

#include "cluster/cluster.h"
#include "common/bytes.h"
#include "common/random.h"
#include "tune/cmaes.h"
#include "tune/parallel.h"

namespace quadtune::tune {

namespace {

constexpr const char* kCmaes = "cmaes";      // IPOP-CMA-ES (cmaes.h), not an NLopt algorithm
constexpr const char* kMinimax = "minimax";  // COBYLA on the epigraph of a max of terms

struct AlgorithmInfo {
  const char* name;
  nlopt::algorithm id;
  bool global;
  bool constraints;  ///< Takes inequality constraints natively.
};

const std::vector<AlgorithmInfo>& Algorithms() {
  static const std::vector<AlgorithmInfo> list = {
      {"GN_DIRECT", nlopt::GN_DIRECT, true, false},
      {"GN_DIRECT_L", nlopt::GN_DIRECT_L, true, false},
      {"GN_ORIG_DIRECT_L", nlopt::GN_ORIG_DIRECT_L, true, true},
      {"GN_CRS2_LM", nlopt::GN_CRS2_LM, true, false},
      {"GN_ISRES", nlopt::GN_ISRES, true, true},
      {"GN_ESCH", nlopt::GN_ESCH, true, false},
      {"GN_MLSL_LDS", nlopt::G_MLSL_LDS, true, false},
      {"LN_BOBYQA", nlopt::LN_BOBYQA, false, false},
      {"LN_COBYLA", nlopt::LN_COBYLA, false, true},
      {"LN_SBPLX", nlopt::LN_SBPLX, false, false},
      {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD, false, false},
  };
  return list;
}

const AlgorithmInfo* FindAlgorithm(const std::string& name) {
  for (const auto& a : Algorithms())
    if (name == a.name) return &a;
  return nullptr;
}

double Violation(const Evaluation& e) {
  double v = 0.0;
  for (double c : e.constraints) v += std::max(0.0, c);
  return v;
}

std::string ResultName(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "SUCCESS";
    case nlopt::STOPVAL_REACHED: return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "MAXTIME_REACHED";
    default: return "FAILURE";
  }
}

/// Shared by all starts: progress counters and the interrupt flag.
struct Shared {
  const ObjectiveFn& objective;
  const SearchSpace& space;
  EvaluationLog* log;
  const std::atomic<bool>* stop;
  const ProgressFn& progress;
  int budget = 0;
  std::mutex mutex;  // guards done, best, progress calls
  int done = 0;
  int replayed = 0;  // of done, from the journal
  double best = std::numeric_limits<double>::infinity();
  /// In an MPI job: the stop every rank agrees on. A SIGINT reaches the ranks at different
  /// moments; each rank reads only this flag, which is set by a collective OR of the local
  /// flags after each committed evaluation (the same point on every rank), so all ranks stop
  /// at the same evaluation and none waits for a batch the others never start.
  bool job_stop = false;
  /// Whether the ranks agree on the stop after each evaluation: while they all run the same
  /// search (starts in series). False while each rank runs its own starts, which then stop on
  /// their own flag, the ranks agreeing once their starts are done (Tune).
  bool agreed = true;
};

/// Whether the search stops: the local flag in one process, the agreed one in a job.
bool StopRequested(const Shared& s) {
  if (cluster::Size() > 1 && s.agreed) return s.job_stop;
  return s.job_stop || (s.stop != nullptr && s.stop->load());
}

/// An Evaluation as bytes, every double bit for bit (NaN and infinities included), for the
/// gather of a batch over the ranks of an MPI job; UnpackEvaluation reverses it.
std::string PackEvaluation(const Evaluation& e) {
  ByteWriter w;
  w.Put(e.cost);
  w.Put(static_cast<char>(e.feasible ? 1 : 0));
  w.Put(e.constraints);
  w.Put(e.residuals);
  w.Put(e.pareto);
  w.Put(e.terms);
  w.Put(e.detail);
  return w.bytes();
}

Evaluation UnpackEvaluation(const std::string& in) {
  Evaluation e;
  ByteReader r(in);
  r.Get(&e.cost);
  char feasible = 0;
  r.Get(&feasible);
  e.feasible = feasible != 0;
  r.Get(&e.constraints);
  r.Get(&e.residuals);
  r.Get(&e.pareto);
  r.Get(&e.terms);
  r.Get(&e.detail);
  r.ExpectEnd();
  return e;
}

void PackRecord(const EvaluationRecord& r, ByteWriter* w) {
  w->Put(r.start);
  w->Put(r.index);
  w->Put(r.stage);
  w->Put(std::vector<double>(r.u.data(), r.u.data() + r.u.size()));
  w->Put(PackEvaluation(r.evaluation));
}

EvaluationRecord UnpackRecord(ByteReader* r) {
  EvaluationRecord rec;
  r->Get(&rec.start);
  r->Get(&rec.index);
  r->Get(&rec.stage);
  std::vector<double> u;
  r->Get(&u);
  rec.u = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  std::string e;
  r->Get(&e);
  rec.evaluation = UnpackEvaluation(e);
  return rec;
}

/// One start of an MPI job whose starts are split over the ranks, as bytes: its result and its
/// history, each record with whether rank 0 has yet to journal it (a follower's records that
/// were not replayed) and, if so, the residuals the journal keeps (the history drops them).
/// `unjournaled` holds those records in history order.
std::string PackStart(const StartResult& s, const std::vector<EvaluationRecord>& history,
                      const std::vector<EvaluationRecord>& unjournaled) {
  ByteWriter w;
  w.Put(s.seed);
  w.Put(static_cast<std::uint64_t>(s.stages.size()));
  for (const StageResult& st : s.stages) {
    w.Put(st.algorithm);
    w.Put(st.evaluations);
    w.Put(st.termination);
    w.Put(st.best_cost);
  }
  w.Put(std::vector<double>(s.best_u.data(), s.best_u.data() + s.best_u.size()));
  w.Put(s.best_cost);
  w.Put(static_cast<char>(s.feasible ? 1 : 0));
  w.Put(s.evaluations);
  w.Put(s.replayed);
  w.Put(static_cast<std::uint64_t>(history.size()));
  std::size_t next = 0;
  for (const EvaluationRecord& r : history) {
    PackRecord(r, &w);
    const bool journal = next < unjournaled.size() && unjournaled[next].index == r.index;
    w.Put(static_cast<char>(journal ? 1 : 0));
    if (journal) w.Put(unjournaled[next++].evaluation.residuals);
  }
  if (next != unjournaled.size()) throw std::logic_error("tune: a held record is not in its start's history");
  return w.bytes();
}

void UnpackStart(const std::string& bytes, StartResult* s, std::vector<EvaluationRecord>* history,
                 std::vector<EvaluationRecord>* unjournaled) {
  ByteReader r(bytes);
  r.Get(&s->seed);
  std::uint64_t n = 0;
  r.Get(&n);
  s->stages.assign(static_cast<std::size_t>(std::min<std::uint64_t>(n, bytes.size())), StageResult{});
  for (StageResult& st : s->stages) {
    r.Get(&st.algorithm);
    r.Get(&st.evaluations);
    r.Get(&st.termination);
    r.Get(&st.best_cost);
  }
  std::vector<double> u;
  r.Get(&u);
  s->best_u = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  r.Get(&s->best_cost);
  char feasible = 0;
  r.Get(&feasible);
  s->feasible = feasible != 0;
  r.Get(&s->evaluations);
  r.Get(&s->replayed);
  std::uint64_t records = 0;
  r.Get(&records);
  history->clear();
  unjournaled->clear();
  for (std::uint64_t k = 0; k < records; ++k) {
    history->push_back(UnpackRecord(&r));
    char journal = 0;
    r.Get(&journal);
    if (journal != 0) {
      EvaluationRecord rec = history->back();
      r.Get(&rec.evaluation.residuals);
      unjournaled->push_back(std::move(rec));
    }
  }
  r.ExpectEnd();
}

/// A follower's journal while the starts are split over the ranks: Replay answers from the
/// journal every rank has read; Record keeps the record, per start, for rank 0 to write after
/// the gather (in start order, as a single process running the starts in series writes them).
class HeldRecords final : public EvaluationLog {
 public:
  HeldRecords(EvaluationLog* journal, int starts)
      : journal_(journal), held_(static_cast<std::size_t>(starts)) {}
  std::optional<Evaluation> Replay(int start, int index, const Eigen::VectorXd& u) override {
    return journal_ != nullptr ? journal_->Replay(start, index, u) : std::nullopt;
  }
  void Record(const EvaluationRecord& record) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    held_.at(static_cast<std::size_t>(record.start)).push_back(record);
  }
  const std::vector<EvaluationRecord>& Of(int start) const { return held_.at(static_cast<std::size_t>(start)); }

 private:
  EvaluationLog* journal_;
  std::mutex mutex_;
  std::vector<std::vector<EvaluationRecord>> held_;
};

/// One start's sequential state. Every evaluation goes through Evaluate().
class StartContext {
 public:
  /// `threads` > 1 only when this start owns the threads (one start, or starts run in series):
  /// then the objective may use them, and a batch runs its points on them.
  StartContext(Shared* shared, int start, int threads, StartResult* result)
      : s_(shared), start_(start), parallel_ok_(threads > 1), threads_(threads), result_(result) {}

  bool Stopped() const { return error_ != nullptr || StopRequested(*s_); }

  /// The journal's InputError, if a record was made at another point. NLopt swallows an
  /// exception thrown in its callbacks (the stage would just end "FAILURE"), so the error is
  /// kept here, the start stops, and Tune rethrows it: a foreign journal is never silently
  /// taken for a failed stage.
  std::exception_ptr error() const { return error_; }

  std::optional<Evaluation> Replay(int index, const Eigen::VectorXd& u) {
    if (s_->log == nullptr) return std::nullopt;
    try {
      return s_->log->Replay(start_, index, u);
    } catch (const InputError&) {
      if (error_ == nullptr) error_ = std::current_exception();
      throw;
    }
  }

  const Evaluation& Evaluate(const Eigen::VectorXd& u) {
    // The last few points are cached: NLopt asks for constraints separately at the same point.
    for (const auto& [cu, ce] : cache_)
      if (cu == u) return ce;
    std::optional<Evaluation> replay = Replay(index_, u);
    const bool replayed = replay.has_value();
    Evaluation e = replayed ? std::move(*replay) : s_->objective(s_->space.ToPhysical(u), parallel_ok_);
    return Commit(u, std::move(e), replayed);
  }

  /// Evaluates the points of one batch as if one by one (journal indices in order), the
  /// points not in the journal on this start's threads; results in the order given.
  std::vector<Evaluation> EvaluateBatch(const std::vector<Eigen::VectorXd>& us) {
    const int m = static_cast<int>(us.size());
    std::vector<std::optional<Evaluation>> got(us.size());
    for (int k = 0; k < m; ++k) got[static_cast<std::size_t>(k)] = Replay(index_ + k, us[static_cast<std::size_t>(k)]);
    std::vector<int> todo;
    for (int k = 0; k < m; ++k)
      if (!got[static_cast<std::size_t>(k)]) todo.push_back(k);
    std::vector<Evaluation> fresh(todo.size());
    // In an MPI job the points are split over the ranks (contiguous blocks) and the results
    // gathered bit for bit (cluster::MapBlocks): every rank then commits the same evaluations
    // in the same order, as one process would. This splits only where every rank runs this
    // start alike (starts in series, on the main thread: cluster::Splittable); inside its
    // block a rank's objectives split nothing further.
    const int n_todo = static_cast<int>(todo.size());
    // With several points in flight each objective runs its scenarios serially.
    auto run = [&](int begin, int end) {
      const int t = std::min<int>(threads_, end - begin);
      ParallelFor(end - begin, t, [&](int j) {
        const auto k = static_cast<std::size_t>(todo[static_cast<std::size_t>(begin + j)]);
        fresh[static_cast<std::size_t>(begin + j)] =
            s_->objective(s_->space.ToPhysical(us[k]), parallel_ok_ && t <= 1);
      });
    };
    if (!cluster::Splittable()) {
      run(0, n_todo);
    } else {
      const std::vector<std::string> all = cluster::MapBlocks(n_todo, "points", [&](long long b, long long e) {
        run(static_cast<int>(b), static_cast<int>(e));
        std::vector<std::string> mine;
        for (long long j = b; j < e; ++j) mine.push_back(PackEvaluation(fresh[static_cast<std::size_t>(j)]));
        return mine;
      });
      for (int j = 0; j < n_todo; ++j) {
        fresh[static_cast<std::size_t>(j)] = UnpackEvaluation(all[static_cast<std::size_t>(j)]);
      }
    }
    std::vector<Evaluation> out;
    out.reserve(us.size());
    std::size_t next = 0;
    for (int k = 0; k < m; ++k) {
      const bool replayed = got[static_cast<std::size_t>(k)].has_value();
      Evaluation e = replayed ? std::move(*got[static_cast<std::size_t>(k)]) : std::move(fresh[next++]);
      out.push_back(Commit(us[static_cast<std::size_t>(k)], std::move(e), replayed));
    }
    return out;
  }

  /// Bookkeeping of one evaluation, in journal order: record, best, history, progress.
  const Evaluation& Commit(const Eigen::VectorXd& u, Evaluation e, bool replayed) {
    const bool replay = replayed;
    // Residuals are kept (in the journal too) only where the Ceres stage needs them.
    EvaluationRecord rec{start_, index_, stage_, u, e};
    if (!keep_residuals_) rec.evaluation.residuals.clear();
    if (!replay && s_->log != nullptr) {
      try {
        s_->log->Record(rec);
      } catch (const InputError& failed) {  // a failed journal write: kept, the start stops (as Replay)
        // In an MPI job only rank 0 writes: stopping it alone would leave the others waiting
        // for its next batch, so the job ends with the reason (what was recorded is kept).
        // (While the starts are split, this may be a worker thread: the error is kept, the start
        // ends, and MapBlocks ends the job from the main thread.)
        if (cluster::Size() > 1 && s_->agreed) cluster::AbortJob(failed.what(), 2);
        if (error_ == nullptr) error_ = std::current_exception();
        throw;
      }
    }
    rec.evaluation.residuals.clear();  // the history never holds them (memory)
    if (replay) ++result_->replayed;
    ++index_;
    ++result_->evaluations;
    ++stage_result_->evaluations;
    if (first_ || Better(e, best_)) {
      best_ = e;
      best_u_ = u;
      first_ = false;
    }
    stage_result_->best_cost = std::min(stage_result_->best_cost, e.feasible ? e.cost : stage_result_->best_cost);
    history_.push_back(std::move(rec));
    {
      std::lock_guard<std::mutex> lock(s_->mutex);
      ++s_->done;
      if (replay) ++s_->replayed;
      if (e.feasible) s_->best = std::min(s_->best, e.cost);
      if (s_->progress) s_->progress({s_->done, s_->budget, s_->replayed, s_->best, stage_result_->algorithm});
    }
    cache_.insert(cache_.begin(), {u, std::move(e)});
    if (cache_.size() > 4) cache_.pop_back();
    if (cluster::Size() > 1 && s_->agreed && !s_->job_stop) {
      s_->job_stop = !cluster::AllAgree(!(s_->stop != nullptr && s_->stop->load()));
    }
    return cache_.front().second;
  }

  /// Takes `e` at `u` as this start's best so far without evaluating or recording it.
  void Adopt(const Eigen::VectorXd& u, const Evaluation& e) {
    if (first_ || Better(e, best_)) {
      best_ = e;
      best_u_ = u;
      first_ = false;
    }
  }

  /// Puts the best point so far into the cache, so that a solver starting there does not
  /// simulate it again.
  void PrimeWithBest() {
    if (first_) return;
    for (const auto& [cu, ce] : cache_)
      if (cu == best_u_) return;
    cache_.insert(cache_.begin(), {best_u_, best_});
    if (cache_.size() > 4) cache_.pop_back();
  }

  void BeginStage(int stage, StageResult* r) {
    stage_ = stage;
    stage_result_ = r;
    keep_residuals_ = r->algorithm == "ceres";
    cache_.clear();
  }
  int start() const { return start_; }
  int stage_evaluations() const { return stage_result_->evaluations; }
  const Evaluation& best() const { return best_; }
  const Eigen::VectorXd& best_u() const { return best_u_; }
  bool has_best() const { return !first_; }
  std::vector<EvaluationRecord>& history() { return history_; }
  const SearchSpace& space() const { return s_->space; }

 private:
  Shared* s_;
  int start_;
  bool parallel_ok_;
  int threads_;
  StartResult* result_;
  StageResult* stage_result_ = nullptr;
  int index_ = 0;
  int stage_ = -1;
  std::exception_ptr error_;
  bool first_ = true;
  bool keep_residuals_ = false;
  Evaluation best_;
  Eigen::VectorXd best_u_;
  std::vector<std::pair<Eigen::VectorXd, Evaluation>> cache_;
  std::vector<EvaluationRecord> history_;
};

struct NloptData {
  StartContext* ctx;
  nlopt::opt* outer;
};

double NloptObjective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  auto* d = static_cast<NloptData*>(data);
  if (d->ctx->Stopped()) d->outer->force_stop();
  const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<int>(x.size()));
  return d->ctx->Evaluate(u).cost;
}

void NloptConstraints(unsigned m, double* result, unsigned n, const double* x, double* /*grad*/,
                      void* data) {
  auto* d = static_cast<NloptData*>(data);
  const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(x, static_cast<int>(n));
  const Evaluation& e = d->ctx->Evaluate(u);
  for (unsigned i = 0; i < m; ++i) result[i] = i < e.constraints.size() ? e.constraints[i] : 0.0;
}

template <class Once>
void RunWithRestarts(StartContext* ctx, int budget, double xtol, bool restart, const Once& once,
                     StageResult* r);

void RunNloptStage(StartContext* ctx, const AlgorithmInfo& alg, int budget, double xtol,
                   std::uint64_t seed, int n_constraints, StageResult* r) {
  const unsigned n = static_cast<unsigned>(ctx->space().size());
  nlopt::srand(seed);  // NLopt's generator is thread-local: seeds this start only
  const bool wrap = n_constraints > 0 && !alg.constraints;
  nlopt::opt inner(alg.id, n);
  nlopt::opt outer = wrap ? nlopt::opt(nlopt::AUGLAG, n) : inner;
  nlopt::opt local(nlopt::LN_BOBYQA, n);
  local.set_xtol_rel(xtol);
  if (alg.id == nlopt::G_MLSL_LDS) {
    local.set_maxeval(std::max(10, budget / 10));
    (wrap ? inner : outer).set_local_optimizer(local);
  }
  if (wrap) {
    inner.set_xtol_rel(xtol);
    inner.set_maxeval(std::max(10, budget / 4));
    inner.set_lower_bounds(0.0);
    inner.set_upper_bounds(1.0);
    outer.set_local_optimizer(inner);
  }
  outer.set_lower_bounds(0.0);
  outer.set_upper_bounds(1.0);
  outer.set_xtol_rel(xtol);
  outer.set_maxeval(budget);
  NloptData data{ctx, &outer};
  outer.set_min_objective(NloptObjective, &data);
  if (n_constraints > 0) {
    outer.add_inequality_mconstraint(NloptConstraints, &data,
                                     std::vector<double>(static_cast<std::size_t>(n_constraints), 0.0));
  }
  const auto once = [&](std::vector<double> x, const std::vector<double>* dx, int maxeval) {
    outer.set_maxeval(maxeval);
    if (dx != nullptr) {
      (wrap ? inner : outer).set_initial_step(*dx);
      if (wrap) outer.set_local_optimizer(inner);
    }
    double f = 0.0;
    return ResultName(outer.optimize(x, f));
  };
  RunWithRestarts(ctx, budget, xtol, !alg.global, once, r);
}

/// Runs a local solver `once(x0, initial step or null, maxeval)` from the best point so far.
/// One that converges before its budget is spent restarts from the best point so far with a
/// smaller initial step (0.2, 0.1, ... in u, back to 0.2 below 10 xtol): the whole budget is
/// used, and each restart probes a different scale around the incumbent. The first run keeps
/// NLopt's own initial step. `restart` false (global algorithms): one run.
template <class Once>
void RunWithRestarts(StartContext* ctx, int budget, double xtol, bool restart, const Once& once,
                     StageResult* r) {
  const int n = ctx->space().size();
  const int used_before = ctx->stage_evaluations();
  int restarts = 0;
  double step = 0.2;
  for (;;) {
    std::vector<double> x(static_cast<std::size_t>(n), 0.5);
    if (ctx->has_best()) {
      for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = ctx->best_u()[i];
    }
    const int left = budget - (ctx->stage_evaluations() - used_before);
    ctx->PrimeWithBest();  // the solver's first point is the best so far: not simulated again
    std::vector<double> dx;
    if (restarts > 0) {
      // Keep the first step inside the box: NLopt refuses a start whose step leaves it.
      for (int i = 0; i < n; ++i) {
        const double xi = x[static_cast<std::size_t>(i)];
        dx.push_back(std::max(1e-12, std::min(step, std::max(xi, 1.0 - xi))));
      }
    }
    try {
      // NLopt counts the primed first point against maxeval; it costs no simulation.
      r->termination = once(x, restarts > 0 ? &dx : nullptr, std::max(1, left) + (ctx->has_best() ? 1 : 0));
    } catch (const nlopt::forced_stop&) {
      r->termination = "FORCED_STOP";
    } catch (const nlopt::roundoff_limited&) {
      r->termination = "ROUNDOFF_LIMITED";
    } catch (const std::exception& e) {
      r->termination = std::string("FAILURE: ") + e.what();
    }
    const int remaining = budget - (ctx->stage_evaluations() - used_before);
    const bool spent_nothing = remaining == left;  // all answered from the cache: no progress
    // MAXEVAL with evaluations left: NLopt counted points the cache answered (a solver that
    // revisits a point); the rest of the budget is still to be spent.
    const bool converged = r->termination == "XTOL_REACHED" || r->termination == "FTOL_REACHED" ||
                           r->termination == "SUCCESS" || r->termination == "ROUNDOFF_LIMITED" ||
                           r->termination == "MAXEVAL_REACHED";
    if (!restart || !converged || spent_nothing || ctx->Stopped() || remaining < 1) break;
    ++restarts;
    step = restarts == 1 ? 0.2 : (step * 0.5 < 10.0 * xtol ? 0.2 : step * 0.5);
  }
  if (restarts > 0) r->termination += " after " + std::to_string(restarts) + " restarts";
}

struct EpigraphData {
  StartContext* ctx;
  nlopt::opt* opt;
  int n_terms;
};

/// The epigraph objective: t, the last variable. No evaluation is needed for it.
double EpigraphObjective(const std::vector<double>& z, std::vector<double>& /*grad*/, void* data) {
  auto* d = static_cast<EpigraphData*>(data);
  if (d->ctx->Stopped()) d->opt->force_stop();
  return z.back();
}

/// term_i(u) - t <= 0, then the hard constraints g_j(u) <= 0.
void EpigraphConstraints(unsigned m, double* result, unsigned nz, const double* z, double* /*grad*/,
                         void* data) {
  auto* d = static_cast<EpigraphData*>(data);
  const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(z, static_cast<int>(nz) - 1);
  const Evaluation& e = d->ctx->Evaluate(u);
  const double t = z[nz - 1];
  for (unsigned i = 0; i < m; ++i) {
    const int k = static_cast<int>(i);
    double v = 0.0;
    if (k < d->n_terms) {
      v = (k < static_cast<int>(e.terms.size()) ? e.terms[static_cast<std::size_t>(k)] : e.cost) - t;
    } else {
      const auto j = static_cast<std::size_t>(k - d->n_terms);
      v = j < e.constraints.size() ? e.constraints[j] : 0.0;
    }
    result[i] = std::isfinite(v) ? v : 1e30;
  }
}

/// The minimax stage: when the cost is a max of smooth terms (Evaluation::terms), COBYLA on
/// the epigraph form  min_{u,t} t  s.t.  term_i(u) <= t,  g_j(u) <= 0,  u in [0, 1]^n.  Each
/// term is smooth where the max is not, so COBYLA's linear models of the terms are accurate
/// across the kinks where the goals trade off, which is where a minimax optimum lies. With
/// no terms (aggregate: sum) it is COBYLA on the cost itself. Restarted like the other local
/// stages.
void RunMinimaxStage(StartContext* ctx, int budget, double xtol, int n_constraints, StageResult* r) {
  const int n = ctx->space().size();
  const int n_terms = ctx->has_best() ? static_cast<int>(ctx->best().terms.size()) : 0;
  if (n_terms == 0) {
    RunNloptStage(ctx, *FindAlgorithm("LN_COBYLA"), budget, xtol, 0, n_constraints, r);
    return;
  }
  const unsigned nz = static_cast<unsigned>(n + 1);
  nlopt::opt opt(nlopt::LN_COBYLA, nz);
  EpigraphData data{ctx, &opt, n_terms};
  std::vector<double> lo(nz, 0.0), hi(nz, 1.0);
  lo[nz - 1] = -1e30;  // t is free; the constraints bound it below by the terms
  hi[nz - 1] = 1e30;
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_xtol_rel(xtol);
  opt.set_min_objective(EpigraphObjective, &data);
  opt.add_inequality_mconstraint(EpigraphConstraints, &data,
                                 std::vector<double>(static_cast<std::size_t>(n_terms + n_constraints), 0.0));
  const auto once = [&](std::vector<double> x, const std::vector<double>* dx, int maxeval) {
    // t starts at the cost of the start point (the epigraph's boundary) and steps by a tenth
    // of it: the terms are O(1) (goals normalised by their targets).
    const double t0 = std::isfinite(ctx->best().cost) ? ctx->best().cost : 1.0;
    x.push_back(t0);
    std::vector<double> step = dx != nullptr ? *dx : std::vector<double>(static_cast<std::size_t>(n), 0.0);
    if (dx == nullptr) {
      for (int i = 0; i < n; ++i) {
        const double xi = x[static_cast<std::size_t>(i)];
        step[static_cast<std::size_t>(i)] = std::max(1e-12, std::min(0.1, std::max(xi, 1.0 - xi)));
      }
    }
    step.push_back(std::max(1e-3, 0.1 * std::abs(t0)));
    opt.set_initial_step(step);
    opt.set_maxeval(maxeval);
    double f = 0.0;
    return ResultName(opt.optimize(x, f));
  };
  RunWithRestarts(ctx, budget, xtol, true, once, r);
}

/// IPOP-CMA-ES from the best point so far; one generation is one batch (parallel when this
/// start owns the threads).
void RunCmaesStage(StartContext* ctx, int budget, double xtol, std::uint64_t seed, StageResult* r) {
  const int n = ctx->space().size();
  const Eigen::VectorXd u0 = ctx->has_best() ? ctx->best_u() : Eigen::VectorXd::Constant(n, 0.5);
  CmaesOptions options;
  options.seed = seed;
  options.tol_x = std::min(1e-3, xtol);
  const CmaesResult res = RunCmaes(
      u0, budget, options, [&](const std::vector<Eigen::VectorXd>& us) { return ctx->EvaluateBatch(us); },
      [&] { return ctx->Stopped(); });
  r->termination = res.termination;
  if (res.restarts > 0) r->termination += " after " + std::to_string(res.restarts) + " restarts";
}

/// Ceres residual: one objective evaluation per call; false when the run failed or the
/// budget is spent (Ceres' failure contract; no exception crosses it).
struct CeresResiduals {
  StartContext* ctx;
  int m;
  int* budget_left;
  bool operator()(double const* const* params, double* residuals) const {
    if (*budget_left <= 0 || ctx->Stopped()) return false;
    --*budget_left;
    const int n = ctx->space().size();
    Eigen::VectorXd u(n);
    for (int i = 0; i < n; ++i) u[i] = std::clamp(params[0][i], 0.0, 1.0);
    const Evaluation& e = ctx->Evaluate(u);
    if (static_cast<int>(e.residuals.size()) != m || !std::isfinite(e.cost)) return false;
    for (int i = 0; i < m; ++i) residuals[i] = e.residuals[static_cast<std::size_t>(i)];
    return true;
  }
};

void RunCeresStage(StartContext* ctx, int budget, StageResult* r) {
  if (!ctx->has_best()) {
    r->termination = "NO_START_POINT";
    return;
  }
  // Re-evaluate the start point in this stage: it brings the residuals (earlier stages drop
  // them) and makes the stage replayable from the journal alone.
  const Eigen::VectorXd u0 = ctx->best_u();
  const int m = static_cast<int>(ctx->Evaluate(u0).residuals.size());
  if (m == 0) {
    r->termination = "NO_RESIDUALS";
    return;
  }
  const int n = ctx->space().size();
  int budget_left = budget;
  std::vector<double> u(u0.data(), u0.data() + n);
  ceres::NumericDiffOptions diff;
  diff.relative_step_size = 1e-4;  // u is O(1): steps of ~1e-4 keep central differences O(1e-8)
  auto* cost = new ceres::DynamicNumericDiffCostFunction<CeresResiduals, ceres::CENTRAL>(
      new CeresResiduals{ctx, m, &budget_left}, ceres::TAKE_OWNERSHIP, diff);
  cost->AddParameterBlock(n);
  cost->SetNumResiduals(m);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, u.data());
  for (int i = 0; i < n; ++i) {
    problem.SetParameterLowerBound(u.data(), i, 0.0);
    problem.SetParameterUpperBound(u.data(), i, 1.0);
  }
  // Stop before the budget runs out mid-iteration: one iteration costs a residual and a
  // central-difference Jacobian, 2n + 1 evaluations.
  struct BudgetCallback : ceres::IterationCallback {
    const int* left;
    int per_iteration;
    const StartContext* ctx;
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
      return (*left < per_iteration || ctx->Stopped()) ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
                                                       : ceres::SOLVER_CONTINUE;
    }
  } callback;
  callback.left = &budget_left;
  callback.per_iteration = 2 * n + 1;
  callback.ctx = ctx;
  static std::once_flag quiet_glog;
  std::call_once(quiet_glog, [] { FLAGS_minloglevel = 3; });  // Ceres logs through glog
  ceres::Solver::Options options;
  options.callbacks.push_back(&callback);
  options.max_num_iterations = std::max(1, budget / (2 * n + 1));
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  // A residual that returns false (the budget spent, a stop, a failed run) ends Ceres with
  // FAILURE even when the point it holds is fine; say which of these it was.
  if (summary.termination_type == ceres::FAILURE && (budget_left <= 0 || ctx->Stopped())) {
    r->termination = ctx->Stopped() ? "FORCED_STOP" : "MAXEVAL_REACHED";
  } else if (summary.termination_type == ceres::FAILURE) {
    r->termination = "CERES_FAILURE (a closed-loop run failed inside Ceres' step; the best point is kept)";
  } else {
    r->termination = std::string("CERES_") + ceres::TerminationTypeToString(summary.termination_type);
  }
  // Keep the refined point only if it improves the objective and stays feasible: evaluate it
  // (the best-so-far bookkeeping in Evaluate() does the keeping).
  Eigen::VectorXd uf(n);
  for (int i = 0; i < n; ++i) uf[i] = std::clamp(u[static_cast<std::size_t>(i)], 0.0, 1.0);
  if (!ctx->Stopped()) ctx->Evaluate(uf);
}

}  // namespace

bool Better(const Evaluation& a, const Evaluation& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.feasible) return a.cost < b.cost;
  const double va = Violation(a), vb = Violation(b);
  if (va != vb) return va < vb;
  return a.cost < b.cost;
}

std::vector<StageOptions> DefaultStages(int evaluations, int parameters) {
  QUADTUNE_DEMAND(evaluations >= kMinDefaultEvaluations && parameters > 0);
  // The initial point is the first of the evaluations; the stages share the rest. The local
  // stage gets about five simplex builds, 5 (n + 1), but never more than a fifth: measured on
  // quad_450 (5 seeds, reports/bench/peers.md), a local share of 20% helps at 200 evaluations
  // and costs at 500, where CMA-ES alone did better with the same evaluations.
  const int local = std::min(evaluations / 5, 5 * (parameters + 1));
  return {{kCmaes, evaluations - 1 - local}, {kMinimax, local}};
}

std::vector<std::string> SupportedAlgorithms() {
  std::vector<std::string> names;
  names.emplace_back(kCmaes);
  names.emplace_back(kMinimax);
  for (const auto& a : Algorithms()) names.emplace_back(a.name);
  names.emplace_back("ceres");
  return names;
}

std::vector<ValidationError> TunerOptions::Validate(const std::string& prefix) const {
  std::vector<ValidationError> errors;
  if (stages.empty()) errors.push_back({.key_path = prefix + "stages", .message = "expected at least one stage"});
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const std::string p = prefix + "stages[" + std::to_string(i) + "]";
    if (stages[i].algorithm != "ceres" && stages[i].algorithm != kCmaes && stages[i].algorithm != kMinimax &&
        FindAlgorithm(stages[i].algorithm) == nullptr) {
      std::string valid;
      for (const auto& n : SupportedAlgorithms()) valid += (valid.empty() ? "" : ", ") + n;
      errors.push_back({.key_path = p + ".algorithm",
                        .message = "unknown algorithm '" + stages[i].algorithm +
                                   "'; valid choices are: " + valid});
    }
    if (stages[i].evaluations <= 0) {
      errors.push_back({.key_path = p + ".evaluations", .message = "expected a budget > 0"});
    }
  }
  if (starts <= 0) errors.push_back({.key_path = prefix + "starts", .message = "expected starts > 0"});
  if (threads < 0) errors.push_back({.key_path = prefix + "threads", .message = "expected threads >= 0"});
  if (!(xtol_rel > 0.0)) errors.push_back({.key_path = prefix + "xtol_rel", .message = "expected > 0"});
  return errors;
}

TuneSummary Tune(const ObjectiveFn& objective, const SearchSpace& space, const Eigen::VectorXd& x0,
                 const TunerOptions& options, EvaluationLog* log, const std::atomic<bool>* stop,
                 const ProgressFn& progress) {
  QUADTUNE_DEMAND(options.Validate("").empty());
  QUADTUNE_DEMAND(x0.size() == space.size());
  Shared shared{objective, space, log, stop, progress};
  const int starts = options.starts;
  std::vector<int> per_start(options.stages.size());
  for (std::size_t s = 0; s < options.stages.size(); ++s) {
    per_start[s] = (options.stages[s].evaluations + starts - 1) / starts;
    shared.budget += per_start[s] * starts;
  }
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  TuneSummary summary;
  summary.threads = threads;
  summary.starts.resize(static_cast<std::size_t>(starts));
  std::vector<std::vector<EvaluationRecord>> histories(static_cast<std::size_t>(starts));
  // Every rank of an MPI job runs this search alike: an evaluation of one point (the initial
  // point, a local solver's step) may split its scenarios over the ranks
  // (tune/problem_objective.cc), and a batch its points (EvaluateBatch).
  const cluster::ReplicatedScope replicated;
  // The initial point, evaluated once (start -1), seeds every start's local stages.
  StartResult initial_result;
  StageResult initial_stage{.algorithm = "initial"};
  // One thread asked for: the objective runs its scenarios on it alone (no team to spin).
  StartContext initial(&shared, -1, threads, &initial_result);
  initial.BeginStage(-1, &initial_stage);
  const Eigen::VectorXd u0 = space.ToUnit(x0);
  initial.Evaluate(u0);
  const Evaluation initial_eval = initial.best();
  const int n_constraints = static_cast<int>(initial_eval.constraints.size());
  // Start i with `start_threads` threads for its objective and batches.
  auto run_start = [&](int i, int start_threads) {
    StartResult& result = summary.starts[static_cast<std::size_t>(i)];
    result.seed = SplitSeed(options.seed, static_cast<std::uint64_t>(i));
    StartContext ctx(&shared, i, start_threads, &result);
    result.stages.resize(options.stages.size());
    for (std::size_t s = 0; s < options.stages.size(); ++s) {
      StageResult& r = result.stages[s];
      r.algorithm = options.stages[s].algorithm;
      ctx.BeginStage(static_cast<int>(s), &r);
      // Every start begins at the initial point, evaluated once before the starts (the
      // objective is deterministic, so it is not simulated again per start).
      if (!ctx.has_best()) ctx.Adopt(u0, initial_eval);
      if (ctx.Stopped()) {
        r.termination = "FORCED_STOP";
        continue;
      }
      if (r.algorithm == "ceres") {
        RunCeresStage(&ctx, per_start[s], &r);
      } else if (r.algorithm == kMinimax) {
        RunMinimaxStage(&ctx, per_start[s], options.xtol_rel, n_constraints, &r);
      } else if (r.algorithm == kCmaes) {
        RunCmaesStage(&ctx, per_start[s], options.xtol_rel, SplitSeed(result.seed, s), &r);
      } else {
        RunNloptStage(&ctx, *FindAlgorithm(r.algorithm), per_start[s], options.xtol_rel,
                      SplitSeed(result.seed, s), n_constraints, &r);
      }
    }
    result.best_u = ctx.best_u();
    result.best_cost = ctx.best().cost;
    result.feasible = ctx.best().feasible;
    histories[static_cast<std::size_t>(i)] = std::move(ctx.history());
    if (ctx.error() != nullptr) std::rethrow_exception(ctx.error());
  };
  // In an MPI job with at least as many starts as ranks, each rank runs its own block of starts
  // (cluster::MapBlocks), on its threads as a single process would, and the starts' results
  // and histories are gathered bit for bit; a follower's records wait for rank 0, which
  // journals them after the gather in start order. Fewer starts than ranks: the starts run in
  // series on every rank alike, each evaluation split over the ranks instead.
  const bool split_starts = cluster::Splittable() && starts >= cluster::Size();
  if (!split_starts) {
    // Parallel over starts when there are several; otherwise the objective may use the
    // threads. Dynamic: starts take unequal time (an adaptive step count per gain set, early
    // stops), so a thread that is done takes the next start. Results do not depend on which
    // thread runs which. ParallelFor carries an exception out of the parallel region (a
    // journal of another run throws InputError from Replay) to the caller.
    const bool parallel_starts = starts > 1 && threads > 1 && cluster::Size() == 1;
    ParallelFor(starts, parallel_starts ? threads : 1,
                [&](int i) { run_start(i, parallel_starts ? 1 : threads); });
  } else {
    shared.agreed = false;
    HeldRecords held(log, starts);
    if (!cluster::IsWriter() && log != nullptr) shared.log = &held;
    const std::vector<std::string> all = cluster::MapBlocks(starts, "starts", [&](long long b, long long e) {
      const int n = static_cast<int>(e - b);
      const bool parallel = n > 1 && threads > 1;
      ParallelFor(n, parallel ? threads : 1,
                  [&](int k) { run_start(static_cast<int>(b) + k, parallel ? 1 : threads); });
      std::vector<std::string> out;
      for (auto i = static_cast<int>(b); i < static_cast<int>(e); ++i) {
        out.push_back(PackStart(summary.starts[static_cast<std::size_t>(i)],
                                histories[static_cast<std::size_t>(i)], held.Of(i)));
      }
      return out;
    });
    shared.log = log;
    for (int i = 0; i < starts; ++i) {
      std::vector<EvaluationRecord> unjournaled;
      UnpackStart(all[static_cast<std::size_t>(i)], &summary.starts[static_cast<std::size_t>(i)],
                  &histories[static_cast<std::size_t>(i)], &unjournaled);
      if (!cluster::IsWriter() || log == nullptr) continue;
      for (const EvaluationRecord& rec : unjournaled) {
        try {
          log->Record(rec);
        } catch (const InputError& failed) {  // the followers wait at the next collective
          cluster::AbortJob(failed.what(), 2);
        }
      }
    }
    // The stop the job agrees on, now that every rank's starts are done.
    shared.job_stop = !cluster::AllAgree(!StopRequested(shared));
    shared.agreed = true;
  }
  // Serial reductions in start order.
  summary.history = std::move(initial.history());
  for (auto& h : histories) {
    for (auto& rec : h) summary.history.push_back(std::move(rec));
  }
  Evaluation best = initial_eval;
  summary.best_u = u0;
  summary.evaluations = 1;
  summary.replayed = initial_result.replayed;
  summary.stages.resize(options.stages.size());
  for (std::size_t s = 0; s < options.stages.size(); ++s) summary.stages[s].algorithm = options.stages[s].algorithm;
  for (const StartResult& r : summary.starts) {
    summary.evaluations += r.evaluations;
    summary.replayed += r.replayed;
    for (std::size_t s = 0; s < r.stages.size(); ++s) {
      StageResult& agg = summary.stages[s];
      agg.evaluations += r.stages[s].evaluations;
      if (r.stages[s].best_cost < agg.best_cost || agg.termination == "not_run") {
        agg.best_cost = std::min(agg.best_cost, r.stages[s].best_cost);
        agg.termination = r.stages[s].termination;
      }
    }
  }
  for (const auto& rec : summary.history) {
    if (Better(rec.evaluation, best)) {
      best = rec.evaluation;
      summary.best_u = rec.u;
    }
  }
  summary.best_cost = best.cost;
  summary.feasible = best.feasible;
  summary.best_x = space.ToPhysical(summary.best_u);
  summary.interrupted = StopRequested(shared);
  return summary;
}

}  // namespace quadtune::tune
