// The processes of one job (docs/distributed.md): under mpirun or srun with more than one rank,
// the MPI world; otherwise one process. Built from distributed_mpi.cpp with SHADE_MPI, else from
// distributed_single.cpp (one rank, nothing to send), so the CLI has no #if. Everything here is
// a thin wrapper over MPI; what is split and how is decided in app/cmd_render.cpp,
// app/cmd_grid.cpp and app/render_film.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace shade::app {

/// Joins the job when the process was started by an MPI launcher with more than one rank (Open
/// MPI's OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMIX/Slurm); a plain run stays one process and never
/// touches MPI. Call once, before any other function here.
void cluster_init(int& argc, char**& argv);
/// Leaves the job (MPI_Finalize); safe to call when cluster_init did not join one.
void cluster_finalize();
int cluster_rank();
int cluster_size();
inline bool cluster_distributed() { return cluster_size() > 1; }
/// Whether this build can join a job at all (it was built with MPI).
bool cluster_supported();

/// Collective (waiting without spinning a core): the largest `code` of all ranks. When it is not zero, rank 0's
/// `message` becomes the message of the lowest rank with that code, and `from` that rank.
int cluster_agree(int code, std::string& message, int& from);
/// Collective: rank 0's value on every rank.
bool cluster_broadcast(bool value);
std::uint64_t cluster_broadcast(std::uint64_t value);
/// Point to point, any size (sent in pieces below MPI's int count limit).
void cluster_send(int to, const void* data, std::size_t bytes);
void cluster_recv(int from, void* data, std::size_t bytes);
/// A byte string whose size the receiver does not know.
void cluster_send_bytes(int to, const std::vector<char>& bytes);
std::vector<char> cluster_recv_bytes(int from);

} // namespace shade::app
