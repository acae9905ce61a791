// The job a process belongs to: one process (a plain build, or any build not started by
// mpirun/srun), or rank r of an MPI job of n processes. MPI stays inside cluster.cc: nothing
// else includes it, and a build without QUADTUNE_MPI has no MPI at all (every rank is 0 of 1).
//
// The model (docs/cluster.md): every rank reads the same inputs and runs the same code, so it
// holds the same state; independent work items (the members of a class guarantee) are split in
// contiguous blocks, each item computed from (seed, index) alone, and the results are gathered
// in index order. Results are then the same bytes on every rank and for any number of ranks;
// rank 0 alone prints and writes files.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace quadtune::cluster {

/// Starts MPI when the build has it (MPI_Init_thread, MPI_THREAD_FUNNELED: OpenMP threads run
/// inside a rank, only the main thread communicates) and ends it on destruction. One per
/// process, made first in main(). In a build without MPI it does nothing.
class Session {
 public:
  Session(int* argc, char*** argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

/// Whether quadtune was built with MPI (QUADTUNE_MPI=ON).
[[nodiscard]] bool Built();
/// This process's rank in the job, in [0, Size()).
[[nodiscard]] int Rank();
/// Processes in the job (1 without MPI or outside mpirun).
[[nodiscard]] int Size();
/// Rank 0: the process that prints and writes.
[[nodiscard]] inline bool IsWriter() { return Rank() == 0; }

/// First item of `rank`'s block when `n` items are split over `size` ranks in contiguous
/// blocks whose lengths differ by at most one (the first n % size blocks are one longer).
/// Rank r owns [BlockBegin(n, r, size), BlockBegin(n, r + 1, size)).
[[nodiscard]] long long BlockBegin(long long n, int rank, int size);

/// Every rank passes the values of its own block of `n` items (`per_item` doubles per item, in
/// index order); every rank receives all n * per_item values in index order, bit for bit. With
/// one rank it returns `mine`. InputError if the total exceeds what one MPI message can count.
[[nodiscard]] std::vector<double> AllGatherBlocks(const std::vector<double>& mine, long long n,
                                                  int per_item);

/// Every rank passes the byte strings of its own items (any number, its block in index
/// order); every rank receives all ranks' strings, rank 0's first: index order when the items
/// were split by BlockBegin. With one rank it returns `mine`. InputError if the total exceeds
/// what one MPI message can count (2^31 - 1 bytes).
[[nodiscard]] std::vector<std::string> AllGatherStrings(const std::vector<std::string>& mine);

/// Marks code that every rank of the job runs alike, with the same data and in the same order
/// (tune's search, a stress search): inside it, independent work may be split over the ranks
/// (Splittable). Thread-local: only the thread that opened it (the main thread, which alone
/// communicates) sees it, so an OpenMP worker never starts a collective. Nests.
class ReplicatedScope {
 public:
  ReplicatedScope();
  ~ReplicatedScope();
  ReplicatedScope(const ReplicatedScope&) = delete;
  ReplicatedScope& operator=(const ReplicatedScope&) = delete;
};

/// Marks a rank's own share of split work (its block of a batch): inside it nothing is split
/// again, as the other ranks are busy with their own shares. Nests; thread-local.
class LocalScope {
 public:
  LocalScope();
  ~LocalScope();
  LocalScope(const LocalScope&) = delete;
  LocalScope& operator=(const LocalScope&) = delete;
};

/// Whether work here may be split over the ranks: a job of more than one rank, on the thread
/// that opened a ReplicatedScope, outside any LocalScope. Code that splits must then be reached
/// by every rank at the same point, which is what the scope promises; so a ReplicatedScope is
/// never opened inside a parallel region (whose master thread would split alone).
[[nodiscard]] bool Splittable();

/// Splits items [0, n) over the ranks in blocks (BlockBegin), `work` naming them (FaultPoint),
/// when Splittable(): this rank calls `run_block(begin, end)` on its own block inside a
/// LocalScope (it may use threads) and returns one byte string per item of the block, in
/// order; every rank receives all n strings in index order. Otherwise it is run_block(0, n).
/// In a job, an exception from run_block or a block of the wrong length ends the whole job
/// with its message (AbortJob, exit 2): the other ranks would wait for this rank's results
/// forever. Alone, the exception propagates (a wrong length is std::logic_error).
[[nodiscard]] std::vector<std::string> MapBlocks(
    long long n, const char* work,
    const std::function<std::vector<std::string>(long long begin, long long end)>& run_block);

/// MapBlocks for items of `per_item` doubles each: run_block(begin, end, out) writes item i's
/// values at out + (i - begin) * per_item; every rank receives all n * per_item values in
/// index order, bit for bit.
[[nodiscard]] std::vector<double> MapValues(
    long long n, int per_item, const char* work,
    const std::function<void(long long begin, long long end, double* out)>& run_block);

/// Waits until every rank has arrived (MPI_Barrier; nothing with one rank). Used to time a
/// gather apart from the wait for the slowest rank.
void Barrier();

/// The smallest rank that passes true, or -1 if none does (an MPI_Allreduce MIN; with one
/// rank, 0 or -1). The first collective of every distributed command: a rank that failed
/// before it (its input, or rank 0's output directory) says so here, and every rank learns
/// who failed instead of waiting for it.
[[nodiscard]] int FirstFailure(bool failed);

/// Collectives this process has taken part in (0: the job has not started its common work).
[[nodiscard]] long long Collectives();

/// For a command that is not distributed: rank 0 goes on as a job of one (Size() 1, every
/// collective a no-op), while the other ranks end.
void GoSolo();

/// Whether every rank passes true (a logical AND over the job; `mine` with one rank). Every
/// rank must call it at the same point: it is how rank 0 tells the others that a check only it
/// makes (its output directory) failed before the distributed work begins.
[[nodiscard]] bool AllAgree(bool mine);

/// Ends the whole job at once (MPI_Abort with `code`) after printing `message` on this rank's
/// stderr: the end of a failure inside distributed work, where the other ranks would wait for
/// this one forever. Without MPI, or with one rank, it exits the process with `code`.
[[noreturn]] void AbortJob(const std::string& message, int code);

/// The test hook of docs/cluster.md: when the environment sets QUADTUNE_FAULT_KILL_RANK to this
/// process's rank, the process kills itself (SIGKILL) here, as a crashed node would -- at any
/// fault point, or, when QUADTUNE_FAULT_AT is set, only where `work` (what the split work is:
/// "members", "points", "scenarios", "starts", "sensitivity", "runs", "samples", "region",
/// "local") equals it. Called where a
/// distributed loop has done its work and is about to communicate.
void FaultPoint(const char* work);

}  // namespace quadtune::cluster
