#include "case/ranks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#ifdef CLAYDEM_HAVE_MPI
#include <mpi.h>
#endif

namespace claydem::cases {

namespace {
namespace fs = std::filesystem;
int g_rank = 0, g_size = 1;
bool g_mpi = false;

// The heartbeat (see Ranks::start_heartbeat).
constexpr double kHeartbeatStaleS = 5.0;  // a rank silent this long (5 beats) has died
std::string g_beat_dir;
std::atomic<bool> g_beating{false};
std::thread g_beat;
std::mutex g_lost_mutex;
std::string g_lost;
std::chrono::steady_clock::time_point g_last_look{};

#ifdef CLAYDEM_HAVE_MPI
constexpr int kRequestTag = 7101, kReplyTag = 7102;

// Waits for a request by testing and sleeping: Open MPI's blocking calls spin, and a rank
// spinning while it waits would take a core from the ranks still at work.
// False (the request abandoned) when another rank is lost meanwhile.
bool wait_for(MPI_Request& request, MPI_Status* status = MPI_STATUS_IGNORE) {
  for (int done = 0;;) {
    MPI_Test(&request, &done, status);
    if (done) return true;
    if (!Ranks::lost_peer().empty()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}
#endif
}  // namespace

void Ranks::init(int& argc, char**& argv) {
#ifdef CLAYDEM_HAVE_MPI
  if (!std::getenv("OMPI_COMM_WORLD_SIZE") && !std::getenv("PMIX_RANK") &&
      !std::getenv("PMI_RANK")) {
    return;  // not started by mpirun: one rank, without MPI
  }
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_MULTIPLE, &provided);
  if (provided < MPI_THREAD_MULTIPLE) {
    fmt::print(stderr,
               "claydem: error: this MPI library gives no MPI_THREAD_MULTIPLE, which rank 0's "
               "dispatcher needs\n");
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  g_mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
  (void)argc;
  (void)argv;
#endif
}

void Ranks::finalize() {
#ifdef CLAYDEM_HAVE_MPI
  if (g_mpi) {
    if (!lost_peer().empty()) MPI_Abort(MPI_COMM_WORLD, 130);  // a finalize would wait for it
    MPI_Finalize();
  }
  g_mpi = false;
#endif
}

int Ranks::rank() { return g_rank; }
int Ranks::size() { return g_size; }

std::string Ranks::describe() {
  return g_size > 1 ? fmt::format("rank {} of {}", g_rank + 1, g_size) : std::string();
}

int Ranks::threads_per_rank(int cores) {
  int local = g_size;
  if (const char* s = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE")) local = std::max(1, std::atoi(s));
  return std::max(1, cores / local);
}

int Ranks::max_over_ranks(int v) {
#ifdef CLAYDEM_HAVE_MPI
  if (g_mpi) {
    int out = v;
    MPI_Request r;
    MPI_Iallreduce(&v, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD, &r);
    wait_for(r);
    return out;
  }
#endif
  return v;
}

void Ranks::barrier() {
#ifdef CLAYDEM_HAVE_MPI
  if (g_mpi) {
    MPI_Request r;
    MPI_Ibarrier(MPI_COMM_WORLD, &r);
    wait_for(r);
  }
#endif
}

std::string Ranks::from_rank0(const std::string& text) {
#ifdef CLAYDEM_HAVE_MPI
  if (g_mpi) {
    long n = static_cast<long>(text.size());
    MPI_Request r;
    MPI_Ibcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD, &r);
    wait_for(r);
    std::string out = g_rank == 0 ? text : std::string(static_cast<size_t>(n), '\0');
    if (n > 0) {
      MPI_Ibcast(out.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD, &r);
      wait_for(r);
    }
    return out;
  }
#endif
  return text;
}

void Ranks::share(long n, const std::function<void(long)>& work) {
#ifdef CLAYDEM_HAVE_MPI
  if (g_mpi && g_size > 1) {
    if (g_rank == 0) {
      // The dispatcher answers each request with the next index, or -1 once all are out; it
      // stops when every other rank has had its -1. Rank 0's own work draws on the same count.
      std::atomic<long> next{0};
      std::thread dispatcher([&] {
        for (int open = g_size - 1; open > 0;) {
          long dummy = 0;
          MPI_Request r;
          MPI_Status st;
          MPI_Irecv(&dummy, 1, MPI_LONG, MPI_ANY_SOURCE, kRequestTag, MPI_COMM_WORLD, &r);
          if (!wait_for(r, &st)) {
            next = n;  // a rank is lost: no more work here either
            return;
          }
          long k = next++;
          if (k >= n) {
            k = -1;
            --open;
          }
          MPI_Send(&k, 1, MPI_LONG, st.MPI_SOURCE, kReplyTag, MPI_COMM_WORLD);
        }
      });
      for (long k; (k = next++) < n;) work(k);
      dispatcher.join();
    } else {
      for (;;) {
        long k = 0, request = 0;
        MPI_Send(&request, 1, MPI_LONG, 0, kRequestTag, MPI_COMM_WORLD);
        MPI_Request r;
        MPI_Irecv(&k, 1, MPI_LONG, 0, kReplyTag, MPI_COMM_WORLD, &r);
        if (!wait_for(r) || k < 0) break;
        work(k);
      }
    }
    return;
  }
#endif
  for (long k = 0; k < n; ++k) work(k);
}

void Ranks::start_heartbeat(const std::string& dir) {
  if (g_size < 2) return;
  g_beat_dir = dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  g_beating = true;
  g_beat = std::thread([] {
    const std::string me = fmt::format("{}/rank-{}", g_beat_dir, g_rank);
    while (g_beating) {
      std::ofstream(me, std::ios::trunc) << "alive\n";
      for (int k = 0; k < 20 && g_beating; ++k) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  });
}

void Ranks::stop_heartbeat() {
  if (!g_beat.joinable()) return;
  g_beating = false;
  g_beat.join();
  std::error_code ec;
  fs::remove(fmt::format("{}/rank-{}", g_beat_dir, g_rank), ec);
}

std::string Ranks::lost_peer() {
  if (g_size < 2 || g_beat_dir.empty()) return "";
  std::lock_guard lock(g_lost_mutex);
  const auto now = std::chrono::steady_clock::now();
  if (!g_lost.empty() || now - g_last_look < std::chrono::seconds(1)) return g_lost;
  g_last_look = now;
  const auto wall = fs::file_time_type::clock::now();
  for (int r = 0; r < g_size && g_lost.empty(); ++r) {
    if (r == g_rank) continue;
    std::error_code ec;
    const std::string path = fmt::format("{}/rank-{}", g_beat_dir, r);
    const auto t = fs::last_write_time(path, ec);
    if (ec) {  // not begun yet, or finished (it removes its file): lost only if it had begun
      continue;
    }
    const double age = std::chrono::duration<double>(wall - t).count();
    if (age > kHeartbeatStaleS) {
      g_lost = fmt::format("rank {} of {} has stopped (its heartbeat {} is {:.0f} s old)", r + 1,
                           g_size, path, age);
    }
  }
  return g_lost;
}

void Ranks::abandon(int status) {
#ifdef CLAYDEM_HAVE_MPI
  if (g_mpi) MPI_Abort(MPI_COMM_WORLD, status);
#endif
  std::_Exit(status);
}

}  // namespace claydem::cases
