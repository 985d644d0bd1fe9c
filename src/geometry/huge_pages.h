// The large buffers of a model load and of a frame (internal to the library): 2 MB-aligned
// mappings, reused within the process (HugePool), prefaulted in batches where they are sized with
// reserve_huge or resize_huge, and backed by 2 MB pages only on request (SHADE_HUGE_PAGES=1).
// First touch of fresh memory is what a cold frame and a load spend most on. Which page size
// costs less depends on the machine (docs/performance.md, "Fresh memory"): on the VM of an
// earlier session a 4 KB fault cost tens of microseconds and 2 MB pages saved 0.4 s of a
// million-triangle load; on this project's VM now (free-page reporting to the host, lazily
// initialised guest memory) a fresh 2 MB page costs 2-3 ms after the machine has been idle a
// few seconds, and 4 KB pages make a cold raster-1m frame 2-3x faster.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory_resource>
#include <mutex>
#include <new>
#include <vector>

#include <sys/mman.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace shade::detail {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;
/// n rounded up to a whole number of huge pages.
constexpr std::size_t round_up_huge(std::size_t n) { return (n + kHugePage - 1) & ~(kHugePage - 1); }

/// Whether large buffers are advised for 2 MB pages (MADV_HUGEPAGE, for transparent huge pages
/// in "madvise" mode): only when the environment says SHADE_HUGE_PAGES=1 (read once).
inline bool huge_pages_wanted() {
    static const bool wanted = [] {
        const char* e = std::getenv("SHADE_HUGE_PAGES");
        return e && e[0] == '1' && e[1] == 0;
    }();
    return wanted;
}

/// Prefaults the whole pages inside [p, p + bytes) for writing, in calls of 4 MB over the
/// threads (the kernel's page allocation and zeroing, split; one call instead of a fault per
/// page). Call it before the memory is first touched. Only a hint: nothing happens where the
/// kernel predates MADV_POPULATE_WRITE (5.14).
inline void populate(const void* p, std::size_t bytes) {
#ifdef MADV_POPULATE_WRITE
    constexpr std::uintptr_t kPage = 4096, kPiece = std::uintptr_t{4} << 20;
    const auto a = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t first = (a + kPage - 1) & ~(kPage - 1), last = (a + bytes) & ~(kPage - 1);
    if (last <= first) return;
    tbb::parallel_for(tbb::blocked_range<std::uintptr_t>(0, (last - first + kPiece - 1) / kPiece, 1),
                      [&](const auto& r) {
                          const std::uintptr_t from = first + r.begin() * kPiece;
                          const std::uintptr_t to = std::min(last, first + r.end() * kPiece);
                          ::madvise(reinterpret_cast<void*>(from), to - from, MADV_POPULATE_WRITE);
                      });
#else
    (void)p, (void)bytes;
#endif
}

/// Advises huge pages (where wanted, huge_pages_wanted) for the whole 2 MB-aligned pages inside
/// [p, p + bytes) (none in a buffer under 2 MB, and never memory outside the buffer), then
/// prefaults the buffer (populate); call it before the memory is first touched. Only hints.
inline void advise_huge_pages(const void* p, std::size_t bytes) {
    const auto a = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t first = round_up_huge(a), last = (a + bytes) & ~(kHugePage - 1);
    if (last > first && huge_pages_wanted()) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
    populate(p, bytes);
}

/// `v` with room for `n` elements, on huge pages where that applies (see advise_huge_pages).
template <class T, class A> void reserve_huge(std::vector<T, A>& v, std::size_t n) {
    if (n <= v.capacity()) return;
    v.reserve(n);
    advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

/// `v` resized to `n` value-initialised elements, on huge pages where that applies.
template <class T, class A> void resize_huge(std::vector<T, A>& v, std::size_t n) {
    reserve_huge(v, n);
    v.resize(n);
}

/// A 2 MB-aligned mapping, or a 2 MB-aligned part of one: `size` bytes (a multiple of 2 MB) at `base`.
struct Mapping {
    std::byte* base;
    std::size_t size;
};

// Fresh 2 MB-aligned anonymous memory of `size` bytes (a multiple of 2 MB), advised for huge pages
// where wanted.
inline std::byte* map_fresh_huge(std::size_t size) {
    void* p = ::mmap(nullptr, size + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    // Keep the aligned `size` bytes inside the mapping, unmap the rest (the tail is never empty:
    // base < raw + kHugePage).
    auto* raw = static_cast<std::byte*>(p);
    auto* base = reinterpret_cast<std::byte*>(round_up_huge(reinterpret_cast<std::uintptr_t>(raw)));
    if (base > raw) ::munmap(raw, static_cast<std::size_t>(base - raw));
    ::munmap(base + size, static_cast<std::size_t>(raw + size + kHugePage - (base + size)));
    if (huge_pages_wanted()) ::madvise(base, size, MADV_HUGEPAGE);
    return base;
}

/// The huge mappings this process has freed, kept (up to kLimit bytes) for the next ones it
/// asks for. Memory that was touched once is already backed: reusing it skips the kernel's page
/// faults and zeroing (on this project's VM about 0.5 ms of CPU per MB of 4 KB pages, and 1 to
/// 1.5 ms per MB of fresh 2 MB pages once the host has taken them back). A model load frees its
/// parse buffers just before the first frame asks for its own, so the first frame reuses them
/// (docs/performance.md). Reused memory holds what it held: every user writes its memory before
/// reading it.
class HugePool {
  public:
    static constexpr std::size_t kLimit = std::size_t{512} << 20;
    HugePool() = default;
    HugePool(const HugePool&) = delete;
    HugePool& operator=(const HugePool&) = delete;
    ~HugePool() { trim(); } // (the process's pool is never destroyed)
    /// The process's pool (never destroyed, so that buffers freed during exit still find it).
    static HugePool& get() {
        static HugePool* const pool = new HugePool;
        return *pool;
    }
    /// `size` bytes (a multiple of 2 MB), 2 MB-aligned: the front of the smallest kept block that
    /// holds them, else fresh memory.
    std::byte* take(std::size_t size) {
        std::size_t got = 0; // (= size)
        return take(size, size, got);
    }
    /// Between `least` and `want` bytes (multiples of 2 MB), their number in `got`: the front of
    /// the smallest kept block of `want` bytes or more, else the largest kept block of `least`
    /// or more, whole, else fresh memory of `want` bytes.
    std::byte* take(std::size_t least, std::size_t want, std::size_t& got) {
        {
            const std::lock_guard lock(mutex_);
            auto fit = free_.end(), largest = free_.end();
            for (auto it = free_.begin(); it != free_.end(); ++it) {
                if (it->size >= want && (fit == free_.end() || it->size < fit->size)) fit = it;
                if (it->size >= least && (largest == free_.end() || it->size > largest->size)) largest = it;
            }
            if (const auto it = fit != free_.end() ? fit : largest; it != free_.end()) {
                got = std::min(want, it->size);
                std::byte* const p = it->base;
                it->base += got, it->size -= got;
                if (it->size == 0) free_.erase(it);
                kept_ -= got;
                return p;
            }
        }
        got = want;
        return map_fresh_huge(want);
    }
    /// Takes back what `take` gave (or a 2 MB-aligned part of it): kept while the pool holds
    /// less than kLimit, else unmapped. Joined to a kept neighbour so that a later, larger
    /// request can reuse both.
    void give(std::byte* p, std::size_t size) noexcept {
        const std::lock_guard lock(mutex_);
        if (kept_ + size > kLimit || (free_.size() == free_.capacity() && !grow())) {
            ::munmap(p, size);
            return;
        }
        kept_ += size;
        auto at = std::lower_bound(free_.begin(), free_.end(), p,
                                   [](const Mapping& b, const std::byte* q) { return b.base < q; });
        const bool after_prev = at != free_.begin() && std::prev(at)->base + std::prev(at)->size == p;
        const bool before_next = at != free_.end() && p + size == at->base;
        if (after_prev && before_next) {
            std::prev(at)->size += size + at->size;
            free_.erase(at);
        } else if (after_prev) {
            std::prev(at)->size += size;
        } else if (before_next) {
            at->base = p, at->size += size;
        } else {
            free_.insert(at, {p, size}); // (cannot throw: capacity was checked)
        }
    }

    /// The bytes kept now.
    std::size_t kept() {
        const std::lock_guard lock(mutex_);
        return kept_;
    }
    /// Gives everything kept back to the system (when nothing is likely to reuse it soon: a
    /// rasterizer's buffers, once it is gone, need not stay in this process).
    void trim() noexcept {
        const std::lock_guard lock(mutex_);
        for (const Mapping& b : free_) ::munmap(b.base, b.size);
        free_.clear();
        kept_ = 0;
    }

  private:
    bool grow() noexcept {
        try {
            free_.reserve(2 * free_.capacity() + 16);
            return true;
        } catch (...) {
            return false;
        }
    }
    std::mutex mutex_;
    std::vector<Mapping> free_; // by address, no two adjacent
    std::size_t kept_ = 0;
};

// 2 MB-aligned memory of `size` bytes (a multiple of 2 MB), advised for huge pages where wanted:
// reused from the pool where it can be, fresh otherwise. Give it back with unmap_huge.
inline std::byte* map_huge(std::size_t size) { return HugePool::get().take(size); }
inline void unmap_huge(std::byte* p, std::size_t size) noexcept { HugePool::get().give(p, size); }

/// An allocator for large arrays that are filled right after they are allocated (a frame's
/// buffers): from 1 MB on, 2 MB-aligned memory from the pool (advised for huge pages where wanted:
/// the whole array, not only the aligned pages inside it as with reserve_huge), given back to the
/// pool when freed (so the next large array may reuse its pages); smaller arrays come from the
/// ordinary allocator. It does not prefault: use reserve_huge or resize_huge for that.
template <class T> struct HugePageAllocator {
    using value_type = T;
    HugePageAllocator() = default;
    template <class U> HugePageAllocator(const HugePageAllocator<U>&) noexcept {}
    static std::size_t mapped(std::size_t n) {
        const std::size_t bytes = n * sizeof(T);
        return bytes < (std::size_t{1} << 20) ? 0 : round_up_huge(bytes);
    }
    T* allocate(std::size_t n) {
        if (n > std::size_t(-1) / 2 / sizeof(T)) throw std::bad_alloc();
        const std::size_t size = mapped(n);
        return size ? reinterpret_cast<T*>(map_huge(size)) : std::allocator<T>{}.allocate(n);
    }
    void deallocate(T* p, std::size_t n) noexcept {
        if (const std::size_t size = mapped(n))
            unmap_huge(reinterpret_cast<std::byte*>(p), size);
        else
            std::allocator<T>{}.deallocate(p, n);
    }
    template <class U> bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }
};
template <class T> using HugeVector = std::vector<T, HugePageAllocator<T>>;

/// Memory for many buffers of a few hundred KB (the rasterizer's per-chunk triangle arrays, kept
/// from frame to frame): bump allocation from blocks of the pool, 16 MB (or a larger request)
/// where the pool keeps none so large, else the largest it keeps. So a first frame reuses what a
/// model load freed, and small buffers share the blocks (and their 2 MB pages where those are
/// wanted). Thread-safe. Deallocation gives nothing back before the resource is destroyed (a
/// buffer that grows leaves its old storage behind, so use it for buffers whose size settles).
class HugePageArena final : public std::pmr::memory_resource {
  public:
    HugePageArena() = default;
    HugePageArena(const HugePageArena&) = delete;
    HugePageArena& operator=(const HugePageArena&) = delete;
    ~HugePageArena() override {
        for (const Mapping& b : blocks_) unmap_huge(b.base, b.size);
    }

  private:
    static constexpr std::size_t kBlock = std::size_t{16} << 20;
    void* do_allocate(std::size_t bytes, std::size_t align) override {
        const std::lock_guard lock(mutex_);
        std::size_t at = (used_ + align - 1) & ~(align - 1);
        if (blocks_.empty() || at + bytes > blocks_.back().size) {
            const std::size_t least = round_up_huge(bytes);
            blocks_.reserve(blocks_.size() + 1); // (so that the push cannot throw and lose the mapping)
            std::size_t size = 0;
            std::byte* const base = HugePool::get().take(least, std::max(kBlock, least), size);
            blocks_.push_back({base, size});
            at = 0;
        }
        used_ = at + bytes;
        return blocks_.back().base + at;
    }
    void do_deallocate(void*, std::size_t, std::size_t) override {}
    bool do_is_equal(const std::pmr::memory_resource& other) const noexcept override { return this == &other; }

    std::mutex mutex_;
    std::vector<Mapping> blocks_;
    std::size_t used_ = 0; // bytes taken from the newest block
};

} // namespace shade::detail
