#include "cluster/cluster.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common/errors.h"

#ifdef QUADTUNE_HAVE_MPI
#include <mpi.h>
#endif

namespace quadtune::cluster {

namespace {
int g_rank = 0;
int g_size = 1;
long long g_collectives = 0;
thread_local int t_replicated = 0;  // ReplicatedScope depth on this thread
thread_local int t_local = 0;       // LocalScope depth on this thread
#ifdef QUADTUNE_HAVE_MPI
bool g_started = false;  // this Session called MPI_Init_thread (so it calls MPI_Finalize)
#endif
}  // namespace

#ifdef QUADTUNE_HAVE_MPI
namespace {
/// Whether a launcher started this process as part of a job: mpirun (Open MPI), srun with PMIx
/// or PMI-2, or MPICH's hydra each set one of these. A process started otherwise stays a plain
/// process: MPI's singleton start costs about 0.35 s and is of no use to a job of one.
bool LaunchedAsPartOfAJob() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(v) != nullptr) return true;
  }
  return false;
}
}  // namespace
#endif

Session::Session(int* argc, char*** argv) {
#ifdef QUADTUNE_HAVE_MPI
  if (!LaunchedAsPartOfAJob()) return;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    int provided = 0;
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    g_started = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g_size);
    // OpenMP threads run inside a rank while its main thread alone communicates: an MPI that
    // cannot promise that is not used.
    if (provided < MPI_THREAD_FUNNELED) {
      AbortJob("this MPI library does not provide MPI_THREAD_FUNNELED", 2);
    }
    return;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
#ifdef QUADTUNE_HAVE_MPI
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (g_started && !finalised) MPI_Finalize();
#endif
}

bool Built() {
#ifdef QUADTUNE_HAVE_MPI
  return true;
#else
  return false;
#endif
}

int Rank() { return g_rank; }
int Size() { return g_size; }

long long BlockBegin(long long n, int rank, int size) {
  const long long q = n / size, r = n % size;
  return static_cast<long long>(rank) * q + std::min<long long>(rank, r);
}

std::vector<std::string> AllGatherStrings(const std::vector<std::string>& mine) {
  ++g_collectives;
  if (g_size == 1) return mine;
#ifdef QUADTUNE_HAVE_MPI
  // One blob per rank: for each string its length (8 bytes, host order: every rank of a job
  // runs the same binary on the same kind of machine) and its bytes.
  std::string blob;
  for (const std::string& s : mine) {
    const std::uint64_t n = s.size();
    blob.append(reinterpret_cast<const char*>(&n), sizeof n);
    blob += s;
  }
  // The sizes first, 64 bits wide, so that every rank makes the same check of the total (a
  // rank that refused alone would leave the others waiting).
  const long long size64 = static_cast<long long>(blob.size());
  std::vector<long long> sizes64(static_cast<std::size_t>(g_size));
  MPI_Allgather(&size64, 1, MPI_LONG_LONG, sizes64.data(), 1, MPI_LONG_LONG, MPI_COMM_WORLD);
  long long total = 0;
  std::vector<int> sizes(static_cast<std::size_t>(g_size)), displs(static_cast<std::size_t>(g_size));
  for (int r = 0; r < g_size; ++r) {
    if (total + sizes64[static_cast<std::size_t>(r)] > INT_MAX) {
      AbortJob("cluster: the results of one batch exceed one MPI message (2^31 - 1 bytes)", 2);
    }
    displs[static_cast<std::size_t>(r)] = static_cast<int>(total);
    sizes[static_cast<std::size_t>(r)] = static_cast<int>(sizes64[static_cast<std::size_t>(r)]);
    total += sizes64[static_cast<std::size_t>(r)];
  }
  const int size = static_cast<int>(size64);
  std::string all(static_cast<std::size_t>(total), '\0');
  MPI_Allgatherv(blob.data(), size, MPI_BYTE, all.data(), sizes.data(), displs.data(), MPI_BYTE,
                 MPI_COMM_WORLD);
  std::vector<std::string> out;
  for (std::size_t at = 0; at < all.size();) {
    std::uint64_t n = 0;
    std::memcpy(&n, all.data() + at, sizeof n);
    at += sizeof n;
    out.emplace_back(all, at, static_cast<std::size_t>(n));
    at += static_cast<std::size_t>(n);
  }
  return out;
#else
  return mine;
#endif
}

int FirstFailure(bool failed) {
  ++g_collectives;
  int mine = failed ? g_rank : INT_MAX, first = mine;
#ifdef QUADTUNE_HAVE_MPI
  if (g_size > 1) MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
#endif
  return first == INT_MAX ? -1 : first;
}

long long Collectives() { return g_collectives; }

void GoSolo() {
  g_size = 1;  // rank 0 only: the others end
}

void Barrier() {
  ++g_collectives;
#ifdef QUADTUNE_HAVE_MPI
  if (g_size > 1) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

bool AllAgree(bool mine) {
  ++g_collectives;
#ifdef QUADTUNE_HAVE_MPI
  if (g_size > 1) {
    int in = mine ? 1 : 0, out = 0;
    MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    return out != 0;
  }
#endif
  return mine;
}

void AbortJob(const std::string& message, int code) {
  std::fprintf(stderr, "quadtune (rank %d of %d): %s; the job is aborted\n", g_rank, g_size,
               message.c_str());
  std::fflush(stderr);
#ifdef QUADTUNE_HAVE_MPI
  if (g_size > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::_Exit(code);
}

void FaultPoint(const char* work) {
  const char* kill_rank = std::getenv("QUADTUNE_FAULT_KILL_RANK");
  if (kill_rank == nullptr || std::to_string(g_rank) != kill_rank) return;
  const char* at = std::getenv("QUADTUNE_FAULT_AT");
  if (at == nullptr || *at == '\0' || std::strcmp(at, work) == 0) ::kill(::getpid(), SIGKILL);
}

std::vector<double> AllGatherBlocks(const std::vector<double>& mine, long long n, int per_item) {
  ++g_collectives;
  if (g_size == 1) return mine;
#ifdef QUADTUNE_HAVE_MPI
  if (n * per_item > INT_MAX) {
    throw InputError("cluster: " + std::to_string(n) + " items of " + std::to_string(per_item) +
                     " values exceed one MPI message (2^31 - 1 values)");
  }
  std::vector<int> counts(static_cast<std::size_t>(g_size)), displs(static_cast<std::size_t>(g_size));
  for (int r = 0; r < g_size; ++r) {
    const long long b = BlockBegin(n, r, g_size), e = BlockBegin(n, r + 1, g_size);
    counts[static_cast<std::size_t>(r)] = static_cast<int>((e - b) * per_item);
    displs[static_cast<std::size_t>(r)] = static_cast<int>(b * per_item);
  }
  if (static_cast<long long>(mine.size()) != counts[static_cast<std::size_t>(g_rank)]) {
    throw std::logic_error("cluster: a rank passed " + std::to_string(mine.size()) +
                           " values for a block of " +
                           std::to_string(counts[static_cast<std::size_t>(g_rank)]));
  }
  std::vector<double> all(static_cast<std::size_t>(n * per_item));
  MPI_Allgatherv(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(), counts.data(),
                 displs.data(), MPI_DOUBLE, MPI_COMM_WORLD);
  return all;
#else
  (void)n;
  (void)per_item;
  return mine;
#endif
}

ReplicatedScope::ReplicatedScope() { ++t_replicated; }
ReplicatedScope::~ReplicatedScope() { --t_replicated; }
LocalScope::LocalScope() { ++t_local; }
LocalScope::~LocalScope() { --t_local; }

bool Splittable() { return g_size > 1 && t_replicated > 0 && t_local == 0; }

std::vector<std::string> MapBlocks(
    long long n, const char* work,
    const std::function<std::vector<std::string>(long long begin, long long end)>& run_block) {
  if (!Splittable()) {
    std::vector<std::string> all = run_block(0, n);
    if (static_cast<long long>(all.size()) != n) {
      throw std::logic_error("cluster: a block of " + std::to_string(n) + " items gave " +
                             std::to_string(all.size()) + " results");
    }
    return all;
  }
  const long long begin = BlockBegin(n, g_rank, g_size), end = BlockBegin(n, g_rank + 1, g_size);
  std::vector<std::string> mine;
  try {
    LocalScope local;
    mine = run_block(begin, end);
  } catch (const std::exception& e) {
    AbortJob(e.what(), 2);
  }
  if (static_cast<long long>(mine.size()) != end - begin) {
    AbortJob("cluster: a block of " + std::to_string(end - begin) + " items gave " +
                 std::to_string(mine.size()) + " results",
             2);
  }
  FaultPoint(work);
  std::vector<std::string> all = AllGatherStrings(mine);
  if (static_cast<long long>(all.size()) != n) {
    AbortJob("cluster: " + std::to_string(all.size()) + " results gathered for " + std::to_string(n) +
                 " items (the ranks have drifted apart)",
             2);
  }
  return all;
}

std::vector<double> MapValues(long long n, int per_item, const char* work,
                              const std::function<void(long long begin, long long end, double* out)>& run_block) {
  if (!Splittable()) {
    std::vector<double> all(static_cast<std::size_t>(n * per_item));
    run_block(0, n, all.data());
    return all;
  }
  const long long begin = BlockBegin(n, g_rank, g_size), end = BlockBegin(n, g_rank + 1, g_size);
  std::vector<double> mine(static_cast<std::size_t>((end - begin) * per_item));
  try {
    LocalScope local;
    run_block(begin, end, mine.data());
  } catch (const std::exception& e) {
    AbortJob(e.what(), 2);
  }
  FaultPoint(work);
  std::vector<double> all = AllGatherBlocks(mine, n, per_item);
  if (static_cast<long long>(all.size()) != n * per_item) {
    AbortJob("cluster: " + std::to_string(all.size()) + " values gathered for " + std::to_string(n) +
                 " items of " + std::to_string(per_item) + " (the ranks have drifted apart)",
             2);
  }
  return all;
}

}  // namespace quadtune::cluster
