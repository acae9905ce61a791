// Tune()'s machinery on functions with known optima, without any simulation.
#include "tune/tuner.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <optional>
#include <sstream>

#include <sys/resource.h>
#include <sys/stat.h>

#include <gtest/gtest.h>

#include "tune/journal.h"

namespace quadtune::tune {
namespace {

SearchSpace Box(int n, double lo, double hi) {
  std::vector<Parameter> p;
  for (int i = 0; i < n; ++i) p.push_back({"x" + std::to_string(i), "K1", {0}, lo, hi, false});
  return SearchSpace(p);
}

Evaluation Value(double f) {
  Evaluation e;
  e.cost = f;
  e.feasible = true;
  return e;
}

TunerOptions Stages(std::vector<StageOptions> stages, int starts = 1, int threads = 1) {
  TunerOptions o;
  o.stages = std::move(stages);
  o.starts = starts;
  o.threads = threads;
  o.seed = 7;
  o.xtol_rel = 1e-10;
  return o;
}

// Local optimisers on smooth functions reach 1e-4 in u easily within these budgets; the
// tolerance on x is that, scaled by the box width.
constexpr double kOptimumTol = 1e-3;

TEST(TunerTest, FindsTheMinimumOfAShiftedSphere) {
  const Eigen::Vector3d c(1.5, -2.0, 0.25);
  const ObjectiveFn sphere = [&](const Eigen::VectorXd& x, bool) {
    return Value((x - c).squaredNorm());
  };
  const TuneSummary s = Tune(sphere, Box(3, -5, 5), Eigen::Vector3d::Zero(),
                             Stages({{"GN_DIRECT_L", 300}, {"LN_BOBYQA", 300}}), nullptr,
                             nullptr, nullptr);
  EXPECT_LT((s.best_x - c).cwiseAbs().maxCoeff(), kOptimumTol);
  EXPECT_TRUE(s.feasible);
  EXPECT_EQ(s.stages.size(), 2u);
  EXPECT_LE(s.evaluations, 1 + 300 + 300 + 2);  // initial point + budgets (+1 per stage start)
}

TEST(TunerTest, FindsTheMinimumOfRosenbrock) {
  const ObjectiveFn rosenbrock = [](const Eigen::VectorXd& x, bool) {
    return Value(100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2));
  };
  const TuneSummary s = Tune(rosenbrock, Box(2, -2, 2), Eigen::Vector2d(-1.2, 1.0),
                             Stages({{"GN_CRS2_LM", 400}, {"LN_SBPLX", 2000}}), nullptr,
                             nullptr, nullptr);
  EXPECT_LT((s.best_x - Eigen::Vector2d(1, 1)).cwiseAbs().maxCoeff(), 1e-2);
}

TEST(TunerTest, RespectsAHardConstraint) {
  // min x + y  s.t.  x^2 + y^2 <= 1: the optimum is (-1/sqrt2, -1/sqrt2).
  const ObjectiveFn f = [](const Eigen::VectorXd& x, bool) {
    Evaluation e;
    e.cost = x[0] + x[1];
    e.constraints = {x.squaredNorm() - 1.0};
    e.feasible = e.constraints[0] <= 0.0;
    return e;
  };
  for (const char* alg : {"LN_COBYLA", "LN_BOBYQA"}) {  // native constraint, and AUGLAG-wrapped
    const TuneSummary s = Tune(f, Box(2, -2, 2), Eigen::Vector2d(0, 0),
                               Stages({{alg, 3000}}), nullptr, nullptr, nullptr);
    EXPECT_TRUE(s.feasible) << alg;
    EXPECT_NEAR(s.best_x[0], -std::sqrt(0.5), 1e-2) << alg;
    EXPECT_NEAR(s.best_x[1], -std::sqrt(0.5), 1e-2) << alg;
  }
}

TEST(TunerTest, CeresStageSolvesALeastSquaresProblem) {
  // r(x) = [x0 - 1, 10 (x1 - x0^2)]: zero at (1, 1).
  const ObjectiveFn f = [](const Eigen::VectorXd& x, bool) {
    Evaluation e;
    e.residuals = {x[0] - 1.0, 10.0 * (x[1] - x[0] * x[0])};
    e.cost = 0.5 * (e.residuals[0] * e.residuals[0] + e.residuals[1] * e.residuals[1]);
    e.feasible = true;
    return e;
  };
  const TuneSummary s = Tune(f, Box(2, -2, 2), Eigen::Vector2d(-0.5, 0.5),
                             Stages({{"ceres", 400}}), nullptr, nullptr, nullptr);
  EXPECT_LT((s.best_x - Eigen::Vector2d(1, 1)).cwiseAbs().maxCoeff(), kOptimumTol);
  EXPECT_EQ(s.stages[0].termination.rfind("CERES_", 0), 0u);
}

TEST(TunerTest, ACeresStageThatSpendsItsBudgetSaysSoNotFailure) {
  // Rosenbrock's residuals: 3 evaluations cannot finish the first residual and Jacobian (5).
  const ObjectiveFn f = [](const Eigen::VectorXd& x, bool) {
    Evaluation e;
    e.residuals = {x[0] - 1.0, 10.0 * (x[1] - x[0] * x[0])};
    e.cost = 0.5 * (e.residuals[0] * e.residuals[0] + e.residuals[1] * e.residuals[1]);
    e.feasible = true;
    return e;
  };
  const TuneSummary s = Tune(f, Box(2, -2, 2), Eigen::Vector2d(-1.5, 1.5), Stages({{"ceres", 3}}), nullptr,
                             nullptr, nullptr);
  EXPECT_EQ(s.stages[0].termination, "MAXEVAL_REACHED");
  EXPECT_LE(s.evaluations, 4);  // the initial point and the stage's 3
}

/// Remembers every record and replays them: a second run over it computes nothing.
class MemoryLog : public EvaluationLog {
 public:
  std::optional<Evaluation> Replay(int start, int index, const Eigen::VectorXd&) override {
    for (const EvaluationRecord& r : records_) {
      if (r.start == start && r.index == index) return r.evaluation;
    }
    return std::nullopt;
  }
  void Record(const EvaluationRecord& record) override { records_.push_back(record); }

 private:
  std::vector<EvaluationRecord> records_;
};

TEST(TunerTest, ProgressCountsReplayedEvaluationsApart) {
  // The console's rate and ETA count computed evaluations only; a resumed run reports how many
  // came from the journal (issue: "9398.3/s ETA 0 s" during --resume).
  const ObjectiveFn f = [](const Eigen::VectorXd& x, bool) {
    Evaluation e;
    e.cost = x.squaredNorm();
    e.feasible = true;
    return e;
  };
  MemoryLog log;
  Progress last;
  const ProgressFn progress = [&](const Progress& p) { last = p; };
  (void)Tune(f, Box(2, -1, 1), Eigen::Vector2d(0.5, 0.5), Stages({{"LN_COBYLA", 30}}), &log, nullptr, progress);
  EXPECT_EQ(last.replayed, 0);
  const int first = last.evaluations;
  (void)Tune(f, Box(2, -1, 1), Eigen::Vector2d(0.5, 0.5), Stages({{"LN_COBYLA", 30}}), &log, nullptr, progress);
  EXPECT_EQ(last.evaluations, first);
  EXPECT_EQ(last.replayed, first);
}

// A stochastic global stage from several starts: the summary must not depend on threads.
TEST(TunerTest, SameResultForOneAndTwoThreads) {
  const ObjectiveFn rastrigin = [](const Eigen::VectorXd& x, bool) {
    double f = 10.0 * x.size();
    for (int i = 0; i < x.size(); ++i) f += x[i] * x[i] - 10.0 * std::cos(2 * M_PI * x[i]);
    return Value(f);
  };
  TuneSummary s[2];
  for (int t = 1; t <= 2; ++t) {
    s[t - 1] = Tune(rastrigin, Box(3, -4, 4), Eigen::Vector3d(3, 3, 3),
                    Stages({{"GN_CRS2_LM", 400}, {"LN_BOBYQA", 200}}, 4, t), nullptr, nullptr,
                    nullptr);
  }
  EXPECT_EQ(s[0].best_u, s[1].best_u);
  EXPECT_EQ(s[0].best_cost, s[1].best_cost);
  ASSERT_EQ(s[0].history.size(), s[1].history.size());
  for (std::size_t i = 0; i < s[0].history.size(); ++i) {
    EXPECT_EQ(s[0].history[i].u, s[1].history[i].u) << i;
    EXPECT_EQ(s[0].history[i].start, s[1].history[i].start) << i;
  }
  for (std::size_t i = 0; i < s[0].starts.size(); ++i) {
    EXPECT_EQ(s[0].starts[i].seed, s[1].starts[i].seed);
    EXPECT_EQ(s[0].starts[i].best_cost, s[1].starts[i].best_cost);
  }
  // Different starts really explore differently.
  EXPECT_NE(s[0].starts[0].best_u, s[0].starts[1].best_u);
}

TEST(TunerTest, InterruptedAndResumedRunEqualsAnUninterruptedOne) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadtune_resume_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "journal.jsonl").string();
  std::atomic<int> calls{0};
  std::atomic<bool> stop{false};
  std::atomic<bool> armed{false};  // only the first journaled run is interrupted
  const int interrupt_after = 137;
  const ObjectiveFn f = [&](const Eigen::VectorXd& x, bool) {
    if (++calls == interrupt_after && armed) stop.store(true);
    return Value(std::pow(x[0] - 0.3, 2) + std::pow(x[1] + 0.7, 4) + 0.1 * std::sin(5 * x[0]));
  };
  const TunerOptions o = Stages({{"GN_CRS2_LM", 300}, {"LN_NELDERMEAD", 200}}, 2, 2);
  const Eigen::VectorXd x0 = Eigen::Vector2d(1, 1);
  const TuneSummary reference = Tune(f, Box(2, -2, 2), x0, o, nullptr, nullptr, nullptr);
  const int total = calls.load();
  calls = 0;
  armed = true;
  TuneSummary first;
  {
    JsonlJournal journal(path, false, "test");
    first = Tune(f, Box(2, -2, 2), x0, o, &journal, &stop, nullptr);
  }
  EXPECT_TRUE(first.interrupted);
  const int done_before = calls.load();
  EXPECT_LT(done_before, total);
  // Tear the journal's last line, as a killed process would.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 7);
  stop = false;
  armed = false;
  calls = 0;
  TuneSummary resumed;
  {
    JsonlJournal journal(path, true, "test");
    EXPECT_EQ(journal.torn_lines(), 1);
    resumed = Tune(f, Box(2, -2, 2), x0, o, &journal, &stop, nullptr);
  }
  EXPECT_FALSE(resumed.interrupted);
  EXPECT_EQ(resumed.best_u, reference.best_u);
  EXPECT_EQ(resumed.best_cost, reference.best_cost);
  EXPECT_EQ(resumed.evaluations, reference.evaluations);
  // Nothing repeated: fresh evaluations of both parts add up to the uninterrupted run's, plus
  // the one whose journal line was torn.
  EXPECT_EQ(done_before + calls.load(), total + 1);
  EXPECT_EQ(resumed.replayed, done_before - 1);
  // A journal of another run is refused.
  EXPECT_THROW(JsonlJournal(path, true, "other"), InputError);
  std::filesystem::remove_all(dir);
}

// A journal whose records were made at other points (here: another seed under the same
// fingerprint) is an InputError out of Tune, also when the starts run in parallel: the error
// used to be thrown inside the parallel region, which terminates the process.
TEST(TunerTest, AForeignJournalIsAnInputErrorFromParallelStarts) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadtune_foreign_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "journal.jsonl").string();
  const ObjectiveFn f = [](const Eigen::VectorXd& x, bool) { return Value(x.squaredNorm()); };
  TunerOptions o = Stages({{"GN_CRS2_LM", 40}}, 2, 2);
  {
    JsonlJournal journal(path, false, "same");
    (void)Tune(f, Box(2, -2, 2), Eigen::Vector2d(1, 1), o, &journal, nullptr, nullptr);
  }
  o.seed = 8;
  JsonlJournal journal(path, true, "same");
  EXPECT_THROW((void)Tune(f, Box(2, -2, 2), Eigen::Vector2d(1, 1), o, &journal, nullptr, nullptr),
               InputError);
  std::filesystem::remove_all(dir);
}

// A full disk: the journal's first write fails at once (before any evaluation), with the
// reason; a write that fails mid-run stops the run with an InputError out of Tune, also from
// parallel starts and from inside an NLopt callback, never a crash or a silently lost record.
TEST(TunerTest, AFailedJournalWriteStopsTheRunWithItsReason) {
  // The journal is a regular file (a device at its name is refused), so a full disk is made
  // with a file-size limit of zero bytes: the header write fails as it would with no room.
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadtune_full_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  rlimit none = old;
  none.rlim_cur = 0;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &none), 0);
  try {
    JsonlJournal journal((dir / "journal.jsonl").string(), false, "x");
    ADD_FAILURE() << "the header write did not fail";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("writing the journal failed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(EFBIG)), std::string::npos) << e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  std::filesystem::remove_all(dir);
  struct FailingLog final : EvaluationLog {
    std::atomic<int> records{0};
    std::optional<Evaluation> Replay(int, int, const Eigen::VectorXd&) override { return std::nullopt; }
    void Record(const EvaluationRecord&) override {
      if (++records > 5) throw InputError("journal.jsonl: writing the journal failed (planted)");
    }
  };
  const ObjectiveFn f = [](const Eigen::VectorXd& x, bool) { return Value(x.squaredNorm()); };
  for (const char* algorithm : {"LN_COBYLA", "cmaes"}) {
    FailingLog log;
    TunerOptions o = Stages({{algorithm, 40}}, 2, 2);
    EXPECT_THROW((void)Tune(f, Box(2, -2, 2), Eigen::Vector2d(1, 1), o, &log, nullptr, nullptr),
                 InputError)
        << algorithm;
  }
}

// A symbolic link planted at the journal's name is refused, never written through.
TEST(TunerTest, AJournalNameThatIsALinkIsRefused) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadtune_journal_link_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "precious.txt") << "keep me\n"; }
  std::filesystem::create_symlink(dir / "precious.txt", dir / "journal.jsonl");
  EXPECT_THROW(JsonlJournal((dir / "journal.jsonl").string(), false, "x"), InputError);
  std::ifstream in(dir / "precious.txt");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "keep me\n");
  std::filesystem::remove_all(dir);
}

// A damaged or foreign journal is refused with its line and key, never an exception of the
// JSON library: a value of the wrong type, a line that is not an object, a number out of range.
TEST(TunerTest, ADamagedJournalIsAnInputErrorNamingItsLine) {
  const std::string head = "{\"fingerprint\":\"f\"}\n";
  const std::string rest = "\"index\":0,\"stage\":0,\"u\":[0.5],\"cost\":1,\"constraints\":[],"
                           "\"feasible\":true,\"residuals\":[],\"pareto\":[],\"detail\":{}}\n";
  auto message = [](const std::string& text) {
    std::istringstream in(text);
    try {
      (void)ParseJournal(in, "j.jsonl", "f");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  std::istringstream ok(head + "{\"start\":0," + rest + "{\"start\":0,\"ind");  // torn last line
  const JournalContents c = ParseJournal(ok, "j.jsonl", "f");
  EXPECT_EQ(c.records.size(), 1u);
  EXPECT_EQ(c.torn, 1);
  EXPECT_NE(message(head + "{\"start\":\"x\"," + rest).find("j.jsonl:2: start"), std::string::npos);
  EXPECT_NE(message(head + "{\"start\":1e30," + rest).find("j.jsonl:2: start"), std::string::npos);
  EXPECT_NE(message(head + "5\n").find("j.jsonl:2: not a journal record"), std::string::npos);
  EXPECT_NE(message(head + "{\"start\":0}\n").find("j.jsonl:2: not a journal record"), std::string::npos);
  EXPECT_NE(message("{\"fingerprint\":7}\n").find("another run"), std::string::npos);
  EXPECT_NE(message("{\"start\":0," + rest).find("no header"), std::string::npos);
}

// Issue 16: the reader accepts a line that is not JSON only where a killed process leaves one
// (the last line, or just before the marker of the resume that followed), and refuses what a
// run never writes: such a line elsewhere, records before the header, a second header, a
// second record of one evaluation.
TEST(TunerTest, TheJournalReaderAcceptsOnlyWhatARunAndItsKillsCanLeave) {
  const std::string head = "{\"fingerprint\":\"f\",\"format\":2}\n";
  auto record = [](int index) {
    return "{\"start\":0,\"index\":" + std::to_string(index) +
           ",\"stage\":0,\"u\":[0.5],\"cost\":1,\"constraints\":[],\"feasible\":true,"
           "\"residuals\":[],\"pareto\":[],\"detail\":{}}\n";
  };
  auto read = [](const std::string& text) {
    std::istringstream in(text);
    return ParseJournal(in, "j.jsonl", "f");
  };
  auto message = [&](const std::string& text) {
    try {
      (void)read(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  const std::string torn = "{\"start\":0,\"ind\n";
  // A kill, a resume (its marker), another kill: both cut lines are where kills leave them.
  const JournalContents c =
      read(head + record(0) + torn + "{\"resumed\":1}\n" + record(1) + "{\"start\":0,\"in");
  EXPECT_EQ(c.records.size(), 2u);
  EXPECT_EQ(c.torn, 2);
  EXPECT_EQ(read(head + record(0) + "{\"resumed\":1}\n" + record(1)).records.size(), 2u);
  // A line that is not JSON in the middle, with no resume after it: damage, not a kill.
  EXPECT_NE(message(head + record(0) + torn + record(1)).find("j.jsonl:3: not a journal record"),
            std::string::npos);
  EXPECT_NE(message(head + "\n" + record(0)).find("j.jsonl:2:"), std::string::npos);
  EXPECT_NE(message(record(0) + head).find("no header"), std::string::npos);
  EXPECT_NE(message(head + record(0) + head).find("j.jsonl:3: a second header"),
            std::string::npos);
  EXPECT_NE(message(head + record(0) + record(0)).find("j.jsonl:3: a second record"),
            std::string::npos);
  EXPECT_NE(message("garbage\n" + head).find("j.jsonl:1:"), std::string::npos);
  EXPECT_NE(message(head + "{\"resumed\":-1}\n").find("j.jsonl:2: resumed"), std::string::npos);
  // A resume whose own marker was cut (a full disk): both cut lines end at a marker or the end.
  EXPECT_EQ(read(head + record(0) + torn + "{\"resu\n{\"resumed\":1}\n" + record(1)).torn, 2);
  // A journal of the format before markers (no "format" in its header) skips cut lines
  // anywhere, as its writer expected; a format this build does not know is refused.
  const std::string v1 = "{\"fingerprint\":\"f\"}\n";
  EXPECT_EQ(read(v1 + record(0) + torn + record(1)).records.size(), 2u);
  EXPECT_NE(message("{\"fingerprint\":\"f\",\"format\":9}\n").find("j.jsonl:1: format"),
            std::string::npos);
}

// Two kills and two resumes end with the uninterrupted run's result, and the journal the
// writer leaves is one the strict reader accepts (each resume writes its marker).
TEST(TunerTest, TwoKillsAndTwoResumesGiveTheUninterruptedResult) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadtune_twokills_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "journal.jsonl").string();
  std::atomic<int> calls{0};
  std::atomic<bool> stop{false};
  std::atomic<int> stop_after{-1};
  const ObjectiveFn f = [&](const Eigen::VectorXd& x, bool) {
    if (++calls == stop_after.load()) stop = true;
    return Value(std::pow(x[0] - 0.3, 2) + std::pow(x[1] + 0.7, 4) + 0.1 * std::sin(5 * x[0]));
  };
  const TunerOptions o = Stages({{"GN_CRS2_LM", 200}, {"LN_NELDERMEAD", 100}}, 1, 1);
  const Eigen::VectorXd x0 = Eigen::Vector2d(1, 1);
  const TuneSummary reference = Tune(f, Box(2, -2, 2), x0, o, nullptr, nullptr, nullptr);
  auto tear = [&] {
    std::filesystem::resize_file(path, std::filesystem::file_size(path) - 5);
  };
  for (int leg = 0; leg < 2; ++leg) {
    calls = 0;
    stop = false;
    stop_after = 60;
    {
      JsonlJournal journal(path, leg > 0, "test");
      EXPECT_TRUE(Tune(f, Box(2, -2, 2), x0, o, &journal, &stop, nullptr).interrupted);
    }
    tear();  // each leg ends as a kill leaves it: its last line cut
  }
  calls = 0;
  stop = false;
  stop_after = -1;
  JsonlJournal journal(path, true, "test");
  EXPECT_EQ(journal.torn_lines(), 2);  // the first cut line, now mid-file, and the last
  const TuneSummary resumed = Tune(f, Box(2, -2, 2), x0, o, &journal, &stop, nullptr);
  EXPECT_EQ(resumed.best_u, reference.best_u);
  EXPECT_EQ(resumed.evaluations, reference.evaluations);
  // The file the writer left, two kills and three legs in, is one the strict reader takes.
  std::ifstream in(path);
  const JournalContents c = ParseJournal(in, path, "test");
  EXPECT_EQ(static_cast<int>(c.records.size()), reference.evaluations);
  EXPECT_EQ(c.torn, 2);
  std::filesystem::remove_all(dir);
}

// A run killed before its header line was complete recorded nothing: --resume starts it
// afresh instead of refusing it (robust tuning creates a round's journal as the round begins).
TEST(TunerTest, ResumingAJournalWithoutACompleteHeaderStartsAfresh) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadtune_noheader_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "journal.jsonl").string();
  for (const std::string& text : {std::string(), std::string("{\"fingerprint\":\"te")}) {
    std::ofstream(path, std::ios::trunc) << text;
    JsonlJournal journal(path, true, "test");
    EXPECT_EQ(journal.torn_lines(), 0);
    std::ifstream in(path);
    EXPECT_TRUE(ParseJournal(in, path, "test").header) << "'" << text << "'";
  }
  // A file that is not a journal's beginning is still refused.
  std::ofstream(path, std::ios::trunc) << "{\"fingerprint\":\"other";
  EXPECT_THROW(JsonlJournal(path, true, "test"), InputError);
  std::filesystem::remove_all(dir);
}

// Issue 16: a hard link at the journal's name (which O_NOFOLLOW does not see) would make the
// run empty and write another file; a FIFO would block the open. Both are refused, and the
// link's target is untouched.
TEST(TunerTest, AHardLinkOrAFifoAtTheJournalsNameIsRefused) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadtune_journal_link_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto victim = dir / "victim.txt";
  std::ofstream(victim) << "precious\n";
  std::filesystem::create_hard_link(victim, dir / "journal.jsonl");
  EXPECT_THROW(JsonlJournal((dir / "journal.jsonl").string(), false, "test"), InputError);
  std::ifstream in(victim);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "precious");
  ASSERT_EQ(::mkfifo((dir / "fifo.jsonl").c_str(), 0600), 0);
  EXPECT_THROW(JsonlJournal((dir / "fifo.jsonl").string(), false, "test"), InputError);
  // Nor does --resume block reading one (found in review: it hung in the reader).
  EXPECT_THROW(JsonlJournal((dir / "fifo.jsonl").string(), true, "test"), InputError);
  EXPECT_THROW(JsonlJournal((dir / "journal.jsonl").string(), true, "test"), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace quadtune::tune
