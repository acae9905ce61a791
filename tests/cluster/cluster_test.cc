// cluster.h in a process that no launcher started (a job of one): the split helpers do what a
// single process would, and nothing is ever splittable. The behaviour across ranks is tested
// under mpirun in tests/integration/mpi_cli_test.cc.
#include "cluster/cluster.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace quadtune::cluster {
namespace {

TEST(Cluster, BlocksCoverTheItemsInOrderAndDifferByAtMostOne) {
  for (long long n : {0LL, 1LL, 5LL, 7LL, 100LL}) {
    for (int size : {1, 2, 3, 8}) {
      EXPECT_EQ(BlockBegin(n, 0, size), 0);
      EXPECT_EQ(BlockBegin(n, size, size), n);
      for (int r = 0; r < size; ++r) {
        const long long len = BlockBegin(n, r + 1, size) - BlockBegin(n, r, size);
        EXPECT_TRUE(len == n / size || len == n / size + 1) << n << " " << size << " " << r;
        // The first n % size blocks are the longer ones.
        EXPECT_EQ(len, n / size + (r < n % size ? 1 : 0));
      }
    }
  }
}

TEST(Cluster, AJobOfOneIsNeverSplittableWhateverTheScopes) {
  ASSERT_EQ(Size(), 1);
  EXPECT_FALSE(Splittable());
  const ReplicatedScope replicated;
  EXPECT_FALSE(Splittable());  // one rank: nothing to split over
}

TEST(Cluster, MapBlocksWithOneRankRunsEveryItemAsOneBlock) {
  std::vector<std::pair<long long, long long>> calls;
  const std::vector<std::string> out = MapBlocks(5, "items", [&](long long b, long long e) {
    calls.emplace_back(b, e);
    std::vector<std::string> v;
    for (long long i = b; i < e; ++i) v.push_back(std::to_string(i * i));
    return v;
  });
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_EQ(calls[0], (std::pair<long long, long long>(0, 5)));
  EXPECT_EQ(out, (std::vector<std::string>{"0", "1", "4", "9", "16"}));
  EXPECT_TRUE(MapBlocks(0, "items", [](long long, long long) { return std::vector<std::string>(); }).empty());
}

TEST(Cluster, MapValuesWithOneRankRunsEveryItemAsOneBlock) {
  int calls = 0;
  const std::vector<double> out = MapValues(4, 2, "items", [&](long long b, long long e, double* o) {
    ++calls;
    EXPECT_EQ(b, 0);
    EXPECT_EQ(e, 4);
    for (long long i = b; i < e; ++i) {
      o[2 * (i - b)] = static_cast<double>(i);
      o[2 * (i - b) + 1] = -static_cast<double>(i) / 4.0;
    }
  });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(out, (std::vector<double>{0.0, -0.0, 1.0, -0.25, 2.0, -0.5, 3.0, -0.75}));
  EXPECT_THROW((void)MapValues(2, 1, "items", [](long long, long long, double*) { throw std::runtime_error("planted"); }),
               std::runtime_error);
}

TEST(Cluster, MapBlocksWithOneRankPassesFailuresOn) {
  EXPECT_THROW((void)MapBlocks(3, "items", [](long long, long long) -> std::vector<std::string> {
                 throw std::runtime_error("planted");
               }),
               std::runtime_error);
  // A block that returns the wrong number of results is a programming error.
  EXPECT_THROW((void)MapBlocks(3, "items", [](long long, long long) { return std::vector<std::string>(2); }),
               std::logic_error);
}

}  // namespace
}  // namespace quadtune::cluster
