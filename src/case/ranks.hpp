#pragma once
// The processes a case run is spread over (docs/user-guide.md, "On a cluster"): one, or the
// ranks of MPI_COMM_WORLD when claydem is built with MPI and started by mpirun. Rank 0 hands
// out the variants of a sweep one at a time, to whichever rank asks first (a dispatcher thread,
// so rank 0 runs variants too); every rank writes its variants' folders, and rank 0 the
// sweep's combined outputs once all have finished.
#include <functional>
#include <string>

namespace claydem::cases {

class Ranks {
 public:
  // Starts MPI when built with it and started by mpirun (OMPI_COMM_WORLD_SIZE or PMIX_RANK
  // set); otherwise, and without MPI, one rank.
  static void init(int& argc, char**& argv);
  static void finalize();
  static int rank();
  static int size();
  static bool distributed() { return size() > 1; }
  // "rank K of N" (from 1), or "" with one rank.
  static std::string describe();

  // The ranks' share of the machine's cores: all of them divided among the ranks on this node.
  static int threads_per_rank(int cores);

  // Collective: the largest v over the ranks (v itself with one rank).
  static int max_over_ranks(int v);
  // Collective: waits for every rank.
  static void barrier();
  // Collective: rank 0's text (a message that the others did not compute), given to every rank.
  static std::string from_rank0(const std::string& text);

  // Work through the indices 0 .. n - 1, each handed to exactly one rank, as ranks become free;
  // `work(k)` runs on this rank. Collective. Returns early if another rank is lost.
  static void share(long n, const std::function<void(long)>& work);

  // Each rank's heartbeat: a file in dir (dir/rank-K) that a thread of the rank touches every
  // second. A rank that dies stops touching it; the others see it at their next look
  // (lost_peer, at most once a second: at every check of a stage) and stop with a checkpoint.
  static void start_heartbeat(const std::string& dir);
  static void stop_heartbeat();
  // "" while every other rank's heartbeat is fresh (and always with one rank); else what was
  // lost, for the log. Once lost, always lost.
  static std::string lost_peer();
  // After a lost rank: ends the job (MPI_Abort) with this status; this rank's results are saved.
  [[noreturn]] static void abandon(int status);
};

}  // namespace claydem::cases
