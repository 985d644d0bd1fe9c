// The one place shade writes files (docs/cli.md#output-files): every output (renders, AOVs,
// contact sheets, diff heat maps, plots) is encoded in memory and handed here. Each file is
// written to a temporary file created exclusively (O_CREAT | O_EXCL | O_NOFOLLOW) under an
// unpredictable name in the destination folder, then renamed over the destination, which must be
// absent or a regular file (or a symbolic link, which rename replaces without following). A set of
// files is all or nothing: every temporary file is complete before the first rename. Temporary
// files in flight are listed where a signal handler can remove them (remove_partial_outputs).
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include "shade/io.h"

namespace shade {

namespace {

// Temporary files being written, for remove_partial_outputs: each slot holds a heap copy of a
// path (or null). Lock-free atomics of pointers, so a signal handler may read them.
std::array<std::atomic<char*>, 256> g_partial{};
static_assert(std::atomic<char*>::is_always_lock_free);

// Owns one temporary file: listed while it exists, removed unless released by a rename.
class TempFile {
  public:
    TempFile() = default;
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;
    ~TempFile() { discard(); }

    // Creates a new file next to `dest` with a random name; throws IoError when it cannot.
    void create(const std::filesystem::path& dest) {
        const std::filesystem::path dir = dest.has_parent_path() ? dest.parent_path() : std::filesystem::path(".");
        for (int attempt = 0; attempt < 16; ++attempt) {
            unsigned char random[8];
            if (getrandom(random, sizeof random, 0) != static_cast<ssize_t>(sizeof random))
                throw IoError(dest.string() + ": cannot write: no random numbers for a temporary name");
            char hex[17];
            for (int i = 0; i < 8; ++i) std::snprintf(hex + 2 * i, 3, "%02x", random[i]);
            m_path = (dir / ("." + dest.filename().string() + "." + hex + ".tmp")).string();
            list();
            m_fd = ::open(m_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
            if (m_fd >= 0) return;
            const int err = errno;
            unlist();
            if (err != EEXIST)
                throw IoError(dest.string() + ": cannot write: cannot create a file in '" + dir.string() +
                              "': " + std::strerror(err));
        }
        throw IoError(dest.string() + ": cannot write: no free temporary name in '" + dir.string() + "'");
    }

    void write(const std::filesystem::path& dest, std::string_view bytes) {
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::write(m_fd, bytes.data() + done, std::min<std::size_t>(bytes.size() - done, 1 << 30));
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) throw IoError(dest.string() + ": write failed: " + std::strerror(n < 0 ? errno : ENOSPC));
            done += static_cast<std::size_t>(n);
        }
        const int fd = m_fd;
        m_fd = -1;
        if (::close(fd) != 0) throw IoError(dest.string() + ": write failed: " + std::strerror(errno));
    }

    // Renames the temporary file over `dest`; afterwards there is nothing to remove.
    void commit(const std::filesystem::path& dest) {
        if (std::rename(m_path.c_str(), dest.c_str()) != 0)
            throw IoError(dest.string() + ": cannot replace the file: " + std::strerror(errno));
        unlist();
    }

    void discard() {
        if (m_fd >= 0) ::close(m_fd), m_fd = -1;
        if (m_slot >= 0) {
            ::unlink(m_path.c_str());
            unlist();
        }
    }

  private:
    void list() {
        char* copy = new char[m_path.size() + 1];
        std::memcpy(copy, m_path.c_str(), m_path.size() + 1);
        for (std::size_t i = 0; i < g_partial.size(); ++i) {
            char* expected = nullptr;
            if (g_partial[i].compare_exchange_strong(expected, copy)) {
                m_slot = static_cast<int>(i);
                return;
            }
        }
        delete[] copy;
        throw IoError(m_path + ": too many files written at once");
    }
    void unlist() {
        if (m_slot < 0) return;
        delete[] g_partial[m_slot].exchange(nullptr);
        m_slot = -1;
    }

    std::string m_path;
    int m_fd = -1;
    int m_slot = -1;
};

} // namespace

void check_output_path(const std::filesystem::path& path) {
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    struct stat st {};
    if (::stat(dir.c_str(), &st) != 0)
        throw IoError(path.string() + ": cannot write: folder '" + dir.string() + "' does not exist");
    if (!S_ISDIR(st.st_mode)) throw IoError(path.string() + ": cannot write: '" + dir.string() + "' is not a folder");
    if (::access(dir.c_str(), W_OK) != 0)
        throw IoError(path.string() + ": cannot write: folder '" + dir.string() + "' is not writable");
    if (path.filename().empty() || path.filename() == "." || path.filename() == "..")
        throw IoError(path.string() + ": cannot write: the path names a folder, not a file");
    if (::lstat(path.c_str(), &st) != 0) return; // a new file
    if (S_ISDIR(st.st_mode)) throw IoError(path.string() + ": cannot write: it is a folder, not a file");
    if (!S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode))
        throw IoError(path.string() +
                      ": cannot write: it is a device, FIFO or socket; shade replaces only regular files");
}

void write_files_atomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files) {
    std::vector<TempFile> temps(files.size());
    for (std::size_t i = 0; i < files.size(); ++i) {
        check_output_path(files[i].first);
        temps[i].create(files[i].first);
        temps[i].write(files[i].first, files[i].second);
    }
    // Checked again just before replacing: the destination may have changed while encoding.
    for (const auto& f : files) check_output_path(f.first);
    for (std::size_t i = 0; i < files.size(); ++i) temps[i].commit(files[i].first);
}

void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
    TempFile temp;
    check_output_path(path);
    temp.create(path);
    temp.write(path, bytes);
    check_output_path(path);
    temp.commit(path);
}

void remove_partial_outputs() noexcept {
    for (auto& slot : g_partial)
        if (const char* p = slot.load()) ::unlink(p); // async-signal-safe
}

} // namespace shade
