// A hint for the large buffers a model load fills (internal to the library): back them with 2 MB
// pages where the kernel offers them (transparent huge pages in "madvise" mode). Touching fresh
// memory 4 KB at a time costs a page fault per page, and on a virtual machine a fault costs tens
// of microseconds: the 150 MB a million-triangle OBJ load writes took about 0.4 s in faults
// alone, 2 MB pages take a few milliseconds (docs/models.md#obj).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <sys/mman.h>

namespace shade::detail {

/// Advises huge pages for the whole 2 MB-aligned pages inside [p, p + bytes) (none in a buffer
/// under 2 MB, and never memory outside the buffer), then prefaults the buffer's whole pages in
/// one call instead of one fault per page; call it before the memory is first touched. Only
/// hints: nothing changes where the kernel declines (or predates MADV_POPULATE_WRITE, 5.14).
inline void advise_huge_pages(const void* p, std::size_t bytes) {
    constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
    const auto a = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t first = (a + kHuge - 1) & ~(kHuge - 1), last = (a + bytes) & ~(kHuge - 1);
    if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#ifdef MADV_POPULATE_WRITE
    constexpr std::uintptr_t kPage = 4096;
    const std::uintptr_t pf = (a + kPage - 1) & ~(kPage - 1), pl = (a + bytes) & ~(kPage - 1);
    if (pl > pf) ::madvise(reinterpret_cast<void*>(pf), pl - pf, MADV_POPULATE_WRITE);
#endif
}

/// `v` with room for `n` elements, on huge pages where that applies (see advise_huge_pages).
template <class T> void reserve_huge(std::vector<T>& v, std::size_t n) {
    if (n <= v.capacity()) return;
    v.reserve(n);
    advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

/// `v` resized to `n` value-initialised elements, on huge pages where that applies.
template <class T> void resize_huge(std::vector<T>& v, std::size_t n) {
    reserve_huge(v, n);
    v.resize(n);
}

} // namespace shade::detail
