// The MPI world (Open MPI, MPICH): joined only when a launcher started more than one rank.
// Errors of MPI itself abort the job (MPI's default handler): a lost rank cannot be recovered.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <thread>

#include "distributed.h"

namespace shade::app {

namespace {
bool g_joined = false;
int g_rank = 0, g_size = 1;
constexpr std::size_t kPiece = std::size_t{1} << 30; // bytes per MPI message, below INT_MAX

// The world size a launcher announced, or 1: Open MPI's mpirun, MPICH's and Intel MPI's hydra,
// or Slurm's srun (a task of a job step; an sbatch script's own shell has no SLURM_PROCID).
int launcher_size() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
        if (const char* v = std::getenv(name); v && *v) return std::max(1, std::atoi(v));
    if (std::getenv("SLURM_PROCID"))
        if (const char* v = std::getenv("SLURM_STEP_NUM_TASKS"); v && *v) return std::max(1, std::atoi(v));
    return 1;
}
} // namespace

void cluster_init(int& argc, char**& argv) {
    if (launcher_size() <= 1) return; // a plain run, or one rank: the single-process code as is
    MPI_Init(&argc, &argv);
    g_joined = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g_size);
}

void cluster_finalize() {
    if (g_joined) MPI_Finalize();
    g_joined = false;
}

int cluster_rank() { return g_rank; }
int cluster_size() { return g_size; }
bool cluster_supported() { return true; }

int cluster_agree(int code, std::string& message, int& from) {
    from = 0;
    if (!g_joined) return code;
    // First a barrier that sleeps while it waits: MPI's blocking calls poll and would take a core
    // from the ranks still working (on one machine, or oversubscribed).
    MPI_Request barrier;
    MPI_Ibarrier(MPI_COMM_WORLD, &barrier);
    for (int done = 0;;) {
        MPI_Test(&barrier, &done, MPI_STATUS_IGNORE);
        if (done) break;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    int worst = 0;
    MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (worst == 0) return 0;
    // The lowest rank with the worst code tells rank 0 what happened.
    int mine = code == worst ? g_rank : INT_MAX, first = 0;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    from = first;
    if (first != 0) {
        if (g_rank == first) cluster_send_bytes(0, std::vector<char>(message.begin(), message.end()));
        if (g_rank == 0) {
            const std::vector<char> m = cluster_recv_bytes(first);
            message.assign(m.begin(), m.end());
        }
    }
    return worst;
}

bool cluster_broadcast(bool value) {
    if (!g_joined) return value;
    int v = value ? 1 : 0;
    MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return v != 0;
}

std::uint64_t cluster_broadcast(std::uint64_t value) {
    if (!g_joined) return value;
    MPI_Bcast(&value, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    return value;
}

void cluster_send(int to, const void* data, std::size_t bytes) {
    const char* p = static_cast<const char*>(data);
    std::size_t done = 0;
    do { // one message even for no bytes, so the receiver's loop matches
        const int n = static_cast<int>(std::min(kPiece, bytes - done));
        MPI_Send(p + done, n, MPI_BYTE, to, 0, MPI_COMM_WORLD);
        done += static_cast<std::size_t>(n);
    } while (done < bytes);
}

void cluster_recv(int from, void* data, std::size_t bytes) {
    char* p = static_cast<char*>(data);
    std::size_t done = 0;
    do {
        const int n = static_cast<int>(std::min(kPiece, bytes - done));
        MPI_Recv(p + done, n, MPI_BYTE, from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        done += static_cast<std::size_t>(n);
    } while (done < bytes);
}

void cluster_send_bytes(int to, const std::vector<char>& bytes) {
    const std::uint64_t n = bytes.size();
    cluster_send(to, &n, sizeof n);
    cluster_send(to, bytes.data(), bytes.size());
}

std::vector<char> cluster_recv_bytes(int from) {
    std::uint64_t n = 0;
    cluster_recv(from, &n, sizeof n);
    std::vector<char> bytes(n);
    cluster_recv(from, bytes.data(), bytes.size());
    return bytes;
}

} // namespace shade::app
