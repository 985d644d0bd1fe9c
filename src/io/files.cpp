// Small file helpers every loader shares: reading a whole file, checking that one exists, and
// the lowercased extension that picks a format. Every input file shade reads (scenes, models,
// buffers, material libraries, textures, images) is read here, and only when it is a regular
// file: a FIFO, device or directory given as an input would block or never end.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "shade/io.h"

namespace shade {

std::string lower_extension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

namespace {
[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& what) {
    throw InputError(Diagnostic{path.string(), 0, 0, what});
}
const char* kind_of(mode_t mode) {
    if (S_ISDIR(mode)) return "is a directory, expected a file";
    if (S_ISFIFO(mode)) return "is a FIFO, expected a regular file";
    if (S_ISCHR(mode) || S_ISBLK(mode)) return "is a device, expected a regular file";
    if (S_ISSOCK(mode)) return "is a socket, expected a regular file";
    return "is not a regular file";
}
} // namespace

void require_file(const std::filesystem::path& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) refuse(path, "cannot open file (does it exist and is it readable?)");
    if (!S_ISREG(st.st_mode)) refuse(path, kind_of(st.st_mode));
}

namespace {

// Opens an input for reading, only when it is a regular file within the size an input may have.
// O_NONBLOCK: opening a FIFO without a writer returns at once instead of waiting; the type is
// then checked on the open descriptor itself (no race with a swapped file). Returns the
// descriptor (closed by the caller) and the size.
std::pair<int, std::size_t> open_input(const std::filesystem::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) {
        struct stat st {};
        if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) refuse(path, kind_of(st.st_mode));
        refuse(path, "cannot open file (does it exist and is it readable?)");
    }
    struct stat st {};
    const char* problem = nullptr;
    std::string too_big;
    if (::fstat(fd, &st) != 0) problem = "cannot open file (does it exist and is it readable?)";
    else if (!S_ISREG(st.st_mode)) problem = kind_of(st.st_mode);
    else if (static_cast<unsigned long long>(st.st_size) > kMaxInputFileBytes)
        too_big = "the file has " + std::to_string(st.st_size) + " bytes, more than the " +
                  std::to_string(kMaxInputFileBytes >> 30) + " GiB an input may have";
    if (problem || !too_big.empty()) {
        ::close(fd);
        refuse(path, problem ? std::string(problem) : too_big);
    }
    return {fd, static_cast<std::size_t>(st.st_size)};
}

struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
};

} // namespace

std::string read_file_bytes(const std::filesystem::path& path) {
    const Closer closer{open_input(path).first};
    std::string bytes;
    struct stat st {};
    if (::fstat(closer.fd, &st) == 0) bytes.reserve(static_cast<std::size_t>(st.st_size));
    char buf[1 << 16];
    for (;;) {
        const ssize_t n = ::read(closer.fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) refuse(path, std::string("read error: ") + std::strerror(errno));
        if (n == 0) break;
        bytes.append(buf, static_cast<std::size_t>(n));
        if (bytes.size() > kMaxInputFileBytes) refuse(path, "the file grew while it was read");
    }
    return bytes;
}

MappedFile::MappedFile(const std::filesystem::path& path) {
    const auto [fd, size] = open_input(path);
    const Closer closer{fd};
    // MAP_POPULATE faults the whole file in at once (page-cache pages; far cheaper than one
    // fault per page while parsing). A file that cannot be mapped is read instead.
    void* m = size > 0 ? ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0) : MAP_FAILED;
    if (m != MAP_FAILED) {
        map_ = m;
        size_ = size;
    } else if (size > 0) {
        fallback_ = read_file_bytes(path);
    }
}

MappedFile::~MappedFile() {
    if (map_) ::munmap(map_, size_);
}

std::string_view MappedFile::view() const {
    return map_ ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(fallback_);
}

std::string read_text_file(const std::filesystem::path& path) { return read_file_bytes(path); }

} // namespace shade
