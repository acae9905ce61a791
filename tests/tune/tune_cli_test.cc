// quadtune tune end to end on problems/smoke.yaml: outputs and their keys, the same tune.json
// for 1 and 2 threads, and a run killed part-way (SIGKILL) then resumed ending like an
// uninterrupted one.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "problem/problem.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Bin() {
  const char* b = std::getenv("QUADTUNE_BIN");
  return b ? b : "quadtune";
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("quadtune_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

int Quadtune(const std::string& args) {
  const int rc = std::system((Bin() + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

json Load(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

/// tune.json without the fields that measure time or the machine.
json Untimed(json j) {
  j.erase("wall_seconds");
  j.erase("threads");
  return j;
}

TEST(TuneCliTest, WritesEveryOutputWithItsStableKeys) {
  const fs::path out = TempDir("tune_outputs");
  ASSERT_EQ(Quadtune("tune problems/smoke.yaml --quiet --threads 2 --out " + out.string()), 0);
  for (const char* f : {"tune.json", "gains.yaml", "metrics.json", "problem.yaml", "journal.jsonl"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const json j = Load(out / "tune.json");
  for (const char* k : {"stages", "best_gains", "best_cost", "goals", "feasible", "certified",
                        "evaluations", "threads", "wall_seconds", "seed"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  ASSERT_EQ(j["stages"].size(), 3u);
  for (const auto& s : j["stages"]) {
    for (const char* k : {"algorithm", "evaluations", "termination", "best_cost"}) {
      EXPECT_TRUE(s.contains(k)) << k;
    }
  }
  // The tuned gains never do worse than the start on the problem's objective.
  EXPECT_LE(j["best_cost"].get<double>(), j["initial_cost"].get<double>());
  // gains.yaml loads, and simulate accepts it.
  const auto gains = quadtune::problem::LoadGainsFile((out / "gains.yaml").string());
  EXPECT_EQ(gains.dob_dsc.K1[0], j["best_gains"]["K1"][0].get<double>());
  EXPECT_EQ(Quadtune("simulate problems/smoke.yaml --gains " + (out / "gains.yaml").string() +
                " --out " + (out / "sim").string()),
            0);
  fs::remove_all(out);
}

TEST(TuneCliTest, SameResultForOneAndTwoThreads) {
  const fs::path a = TempDir("tune_t1"), b = TempDir("tune_t2");
  ASSERT_EQ(Quadtune("tune problems/smoke.yaml --quiet --threads 1 --out " + a.string()), 0);
  ASSERT_EQ(Quadtune("tune problems/smoke.yaml --quiet --threads 2 --out " + b.string()), 0);
  EXPECT_EQ(Untimed(Load(a / "tune.json")), Untimed(Load(b / "tune.json")));
  EXPECT_EQ(Load(a / "metrics.json"), Load(b / "metrics.json"));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(TuneCliTest, KilledRunResumesToTheUninterruptedResult) {
  const fs::path ref = TempDir("tune_ref"), cut = TempDir("tune_cut");
  ASSERT_EQ(Quadtune("tune problems/smoke.yaml --quiet --out " + ref.string()), 0);
  const json reference = Untimed(Load(ref / "tune.json"));
  const int total = reference["evaluations"].get<int>();
  // Start a run and SIGKILL it once its journal holds some evaluations.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string bin = Bin(), out = cut.string();
    ::execl(bin.c_str(), bin.c_str(), "tune", "problems/smoke.yaml", "--quiet", "--out",
            out.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int lines = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(cut / "journal.jsonl");
    std::string l;
    lines = 0;
    while (std::getline(in, l)) ++lines;
    if (lines > total / 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  EXPECT_FALSE(fs::exists(cut / "tune.json"));  // nothing half-written
  ASSERT_EQ(Quadtune("tune problems/smoke.yaml --quiet --resume --out " + cut.string()), 0);
  const json resumed = Load(cut / "tune.json");
  EXPECT_GT(resumed["replayed_from_journal"].get<int>(), 0);
  json r = Untimed(resumed);
  r.erase("replayed_from_journal");
  json e = reference;
  e.erase("replayed_from_journal");
  EXPECT_EQ(r, e);
  // Journal: each (start, index) exactly once among complete lines.
  std::ifstream in(cut / "journal.jsonl");
  std::string l;
  std::set<std::pair<int, int>> seen;
  int records = 0;
  while (std::getline(in, l)) {
    json j;
    try {
      j = json::parse(l);
    } catch (...) {
      continue;  // the torn line of the killed run
    }
    if (!j.contains("start")) continue;
    ++records;
    EXPECT_TRUE(seen.insert({j["start"].get<int>(), j["index"].get<int>()}).second)
        << "evaluation repeated: " << l.substr(0, 60);
  }
  EXPECT_EQ(records, total);
  fs::remove_all(ref);
  fs::remove_all(cut);
}

TEST(TuneCliTest, BadFlagsAndMissingSectionAreInputErrors) {
  const fs::path out = TempDir("tune_bad");
  EXPECT_EQ(Quadtune("tune problems/smoke.yaml --budget 2 --out " + out.string()), 2);
  EXPECT_EQ(Quadtune("tune problems/smoke.yaml --threads -1 --out " + out.string()), 2);
  EXPECT_EQ(Quadtune("tune problems/ha_park_2022.yaml --out " + out.string()), 2);  // no tuning:
  EXPECT_EQ(Quadtune("tune problems/smoke.yaml --resume --out " + out.string()), 2);  // no journal
  EXPECT_FALSE(fs::exists(out / "tune.json"));
  fs::remove_all(out);
}

}  // namespace
