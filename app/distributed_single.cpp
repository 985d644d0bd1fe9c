// One process (a build without MPI): rank 0 of 1; there is never anyone to send to.
#include <stdexcept>

#include "distributed.h"

namespace shade::app {

void cluster_init(int&, char**&) {}
void cluster_finalize() {}
int cluster_rank() { return 0; }
int cluster_size() { return 1; }
bool cluster_supported() { return false; }
int cluster_agree(int code, std::string&, int& from) {
    from = 0;
    return code;
}
bool cluster_broadcast(bool value) { return value; }
std::uint64_t cluster_broadcast(std::uint64_t value) { return value; }
void cluster_send(int, const void*, std::size_t) { throw std::logic_error("cluster_send: one process"); }
void cluster_recv(int, void*, std::size_t) { throw std::logic_error("cluster_recv: one process"); }
void cluster_send_bytes(int, const std::vector<char>&) { throw std::logic_error("cluster_send: one process"); }
std::vector<char> cluster_recv_bytes(int) { throw std::logic_error("cluster_recv: one process"); }

} // namespace shade::app
