// Small file helpers every loader shares: reading a whole file, checking that one exists, and
// the lowercased extension that picks a format.
#include <algorithm>
#include <cctype>
#include <cerrno>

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

void require_file(const std::filesystem::path& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw InputError(Diagnostic{path.string(), 0, 0, "is a directory, expected a file"});
    if (!std::filesystem::is_regular_file(path, ec))
        throw InputError(Diagnostic{path.string(), 0, 0, "cannot open file (does it exist and is it readable?)"});
}

namespace {

// Opens a regular file for reading (O_NONBLOCK, so that a FIFO cannot block the open; the type
// is checked on the descriptor, not the name). Returns the descriptor and the size.
std::pair<int, std::size_t> open_regular(const std::filesystem::path& path) {
    require_file(path);
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0)
        throw InputError(Diagnostic{path.string(), 0, 0, "cannot open file (does it exist and is it readable?)"});
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        throw InputError(Diagnostic{path.string(), 0, 0, "not a regular file"});
    }
    return {fd, static_cast<std::size_t>(st.st_size)};
}

// Reads exactly `size` bytes into `out`.
void read_all(int fd, char* out, std::size_t size, const std::filesystem::path& path) {
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n = ::read(fd, out + done, size - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            ::close(fd);
            throw InputError(Diagnostic{path.string(), 0, 0, n == 0 ? "file shrank while being read" : "read error"});
        }
        done += static_cast<std::size_t>(n);
    }
}

} // namespace

std::string read_text_file(const std::filesystem::path& path) {
    const auto [fd, size] = open_regular(path);
    std::string text(size, '\0');
    read_all(fd, text.data(), size, path);
    ::close(fd);
    return text;
}

MappedFile::MappedFile(const std::filesystem::path& path) {
    const auto [fd, size] = open_regular(path);
    size_ = size;
    if (size > 0) {
        // MAP_POPULATE faults the whole file in at once (page-cache pages; far cheaper than one
        // fault per page while parsing).
        void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        if (m != MAP_FAILED) {
            map_ = m;
        } else {
            fallback_.resize(size);
            read_all(fd, fallback_.data(), size, path);
        }
    }
    ::close(fd);
}

MappedFile::~MappedFile() {
    if (map_) ::munmap(map_, size_);
}

std::string_view MappedFile::view() const {
    return map_ ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(fallback_);
}

} // namespace shade
