// The fast OBJ geometry reader (obj_data.h). The file is cut at line ends into chunks, and read
// in two parallel passes over them: the first counts what each chunk defines (vertices,
// normals, texture coordinates, triangles) and collects its material and smoothing statements;
// from those counts every attribute and every triangle has its place in the result before a
// number is read, so the second pass parses straight into the final arrays, resolving relative
// and absolute indices against the counts defined so far and writing each triangle into its
// material group. Nothing is allocated per statement and nothing is copied afterwards. It
// accepts exactly what the reference reader accepts without a diagnostic, and gives up
// (std::nullopt) on anything else, so that every message comes from the reference reader.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <span>
#include <thread>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "geometry/huge_pages.h"
#include "io/obj_data.h"

namespace shade::obj {

namespace {

// Eight bytes at a time in a 64-bit word (byte 0 the first in memory: little-endian).
namespace swar {
static_assert(std::endian::native == std::endian::little, "the byte scans assume a little-endian machine");
constexpr std::uint64_t kOnes = 0x0101010101010101ull, kHigh = 0x8080808080808080ull, kLow7 = 0x7F7F7F7F7F7F7F7Full;
// The high bit of every byte of x equal to c, exactly (no carries between bytes).
constexpr std::uint64_t equal(std::uint64_t x, char c) {
    const std::uint64_t t = x ^ (kOnes * static_cast<unsigned char>(c));
    return ~(((t & kLow7) + kLow7) | t | kLow7);
}
} // namespace swar

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }
using detail::is_digit;

// The tokens of the statement at `p`, which ends at a newline or a '#' (a comment); `end` is the
// chunk's end.
struct Cursor {
    const char* p;
    const char* end;
    bool at_end() const { return p == end || *p == '\n' || *p == '#'; }
    bool done() {
        while (p < end && blank(*p)) ++p;
        return at_end();
    }
    std::string_view token() {
        while (p < end && blank(*p)) ++p;
        const char* s = p;
        while (!at_end() && !blank(*p)) ++p;
        return {s, static_cast<std::size_t>(p - s)};
    }
    // The rest of the statement, trimmed (names may contain spaces), as the reference's rest_of_line.
    std::string rest() {
        while (p < end && (*p == ' ' || *p == '\t')) ++p;
        const char* s = p;
        while (!at_end()) ++p;
        const char* e = p;
        while (e > s && blank(e[-1])) --e;
        return std::string(s, e);
    }
    // The number of tokens left in the statement (as many as token() would give), leaving the
    // cursor at its end: one pass without branches per character.
    std::uint32_t count_tokens() {
        std::uint32_t n = 0;
        std::uint64_t blank_before = 0x80; // the byte before p is blank (the keyword's end)
        while (end - p >= 8) {
            std::uint64_t x;
            std::memcpy(&x, p, 8);
            const std::uint64_t stop = swar::equal(x, '\n') | swar::equal(x, '#');
            const std::uint64_t b = swar::equal(x, ' ') | swar::equal(x, '\t') | swar::equal(x, '\r');
            const std::uint64_t before_stop = stop ? ((stop & (0 - stop)) >> 7) - 1 : ~std::uint64_t{0};
            const std::uint64_t starts = ~b & ((b << 8) | blank_before) & before_stop & swar::kHigh;
            n += static_cast<std::uint32_t>(((starts >> 7) * swar::kOnes) >> 56); // the bytes set: at most 8
            if (stop) {
                p += std::countr_zero(stop) / 8;
                return n;
            }
            blank_before = b >> 56;
            p += 8;
        }
        for (bool in_blank = blank_before != 0; !at_end(); ++p) {
            const bool b = blank(*p);
            n += in_blank & !b;
            in_blank = b;
        }
        return n;
    }
    // The keyword of the statement at the cursor: the attribute and face keywords at a line's
    // start followed by a blank are told from two or three characters ("v", "vn", "vt", "f"),
    // anything else is the token.
    std::string_view keyword() {
        if (end - p >= 3 && blank(p[1]) && (*p == 'v' || *p == 'f')) return {p++, 1};
        if (end - p >= 3 && *p == 'v' && (p[1] == 'n' || p[1] == 't') && blank(p[2])) {
            p += 2;
            return {p - 2, 2};
        }
        return token();
    }
    // Past the end of this line.
    void next_line() {
        if (p < end && *p == '\n') return void(++p); // where a statement read to its end stops
        for (; end - p >= 8; p += 8) {               // lines are short: eight bytes at a time, no call
            std::uint64_t x;
            std::memcpy(&x, p, 8);
            if (const std::uint64_t nl = swar::equal(x, '\n')) {
                p += std::countr_zero(nl) / 8 + 1;
                return;
            }
        }
        const auto* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
        p = nl ? nl + 1 : end;
    }
};

// A corner as written: the raw indices, 0 where absent (indices beyond 32 bits are left to the
// reference reader).
struct RawCorner {
    std::int32_t v, vt, vn;
};

// Whether a token ends at `q` (as Cursor::token ends it).
bool token_ends(const char* q, const char* end) { return q == end || blank(*q) || *q == '\n' || *q == '#'; }

// The number token at the cursor (not at the statement's end): read in place when
// parse_float_prefix decides it and it ends the token, else the token through parse_float.
bool number(Cursor& c, float& out) {
    if (const char* q = parse_float_prefix(c.p, c.end, out); q && token_ends(q, c.end)) {
        c.p = q;
        return true;
    }
    const auto f = parse_float(c.token());
    if (f) out = *f;
    return f.has_value();
}

// Parses numbers into out[0..max) until the statement ends; their count, or -1 when one is not a
// finite number or there are more than max.
int numbers(Cursor& c, float* out, int max) {
    int n = 0;
    while (!c.done()) {
        if (n == max || !number(c, out[n++])) return -1;
    }
    return n;
}

bool parse_corner(std::string_view s, RawCorner& out) {
    std::string_view parts[3];
    int nparts = 0;
    for (;;) { // v, v/vt, v//vn or v/vt/vn, split as the reference reader splits them
        const auto slash = s.find('/');
        if (nparts == 2 || slash == std::string_view::npos) {
            parts[nparts++] = s;
            break;
        }
        parts[nparts++] = s.substr(0, slash);
        s = s.substr(slash + 1);
    }
    const auto index = [](std::string_view t, std::int32_t& i) {
        const auto v = parse_int(t);
        if (!v || *v == 0 || *v > 0x7FFFFFFF || *v < -0x7FFFFFFF) return false;
        i = static_cast<std::int32_t>(*v);
        return true;
    };
    out = {0, 0, 0};
    if (!index(parts[0], out.v)) return false;
    if (nparts >= 2 && !parts[1].empty() && !index(parts[1], out.vt)) return false;
    if (nparts == 3 && !parts[2].empty() && !index(parts[2], out.vn)) return false;
    return true;
}

// An index as parse_corner accepts it, in its common form: [-]digits (at most 10), not 0, within
// 32 bits. Where it stopped, or nullptr (then parse_corner decides).
const char* index_prefix(const char* p, const char* end, std::int32_t& out) {
    const bool negative = p != end && *p == '-';
    p += negative;
    const char* const s = p;
    std::uint64_t v = 0;
    p = detail::read_digits(p, end, v);
    if (p == s || p - s > 10 || v == 0 || v > 0x7FFFFFFF) return nullptr;
    out = static_cast<std::int32_t>(negative ? -v : v);
    return p;
}

// The corner token at the cursor: read in place in the forms v, v/vt, v//vn, v/vt/vn (an empty
// part is absent, as parse_corner has it), else the token through parse_corner.
bool corner(Cursor& c, RawCorner& out) {
    const char* p = c.p;
    const char* const end = c.end;
    out = {0, 0, 0};
    const auto part = [&](std::int32_t& i) { // after a '/': empty, or an index
        ++p;
        if (p != end && (is_digit(*p) || *p == '-')) p = index_prefix(p, end, i);
    };
    p = index_prefix(p, end, out.v);
    if (p && p != end && *p == '/') part(out.vt);
    if (p && p != end && *p == '/') part(out.vn);
    if (p && token_ends(p, end)) {
        c.p = p;
        return true;
    }
    return parse_corner(c.token(), out);
}

// Pass 1 over a chunk: what it defines and its statements other than attributes and faces.
struct Census {
    std::uint32_t v = 0, vt = 0, vn = 0, tris = 0;
    struct Event { // before the chunk's triangle `tri`: a usemtl (material) or an `s` (smoothing)
        std::uint32_t tri;
        bool is_material;
        std::string material;
        long smoothing;
    };
    std::vector<Event> events;
    std::vector<std::string> mtllibs;
    bool smoothing_groups = false;
    bool ok = true;
};

void census(std::string_view text, Census& c) {
    for (Cursor cur{text.data(), text.data() + text.size()}; cur.p < cur.end; cur.next_line()) {
        const std::string_view kw = cur.keyword();
        if (kw.empty()) continue;
        if (kw == "v") {
            ++c.v;
        } else if (kw == "vn") {
            ++c.vn;
        } else if (kw == "vt") {
            ++c.vt;
        } else if (kw == "f") {
            const std::uint32_t corners = cur.count_tokens();
            if (corners < 3) return void(c.ok = false);
            c.tris += corners - 2;
        } else if (kw == "usemtl") {
            c.events.push_back({c.tris, true, cur.rest(), 0});
        } else if (kw == "mtllib") {
            c.mtllibs.push_back(cur.rest());
        } else if (kw == "s") {
            c.smoothing_groups = true;
            const std::string_view t = cur.token();
            if (t.empty() || !cur.done()) return void(c.ok = false);
            long value = 0;
            if (t != "off") {
                const auto v = parse_int(t);
                if (!v || *v < 0) return void(c.ok = false);
                value = *v;
            }
            c.events.push_back({c.tris, false, {}, value});
        } else if (kw != "o" && kw != "g" && kw != "l" && kw != "p") {
            return void(c.ok = false); // the reference reader warns about it
        }
    }
}

// Resolves a raw index against `count` defined so far: false when out of range.
bool resolve(long raw, std::size_t count, std::int32_t& out) {
    const long i = raw > 0 ? raw - 1 : static_cast<long>(count) + raw;
    if (i < 0 || i >= static_cast<long>(count)) return false;
    out = static_cast<std::int32_t>(i);
    return true;
}

// A run of a chunk's triangles with one material and smoothing group, in file order, and where
// it goes in its group.
struct Run {
    std::size_t chunk, group;
    std::uint32_t first, end; // the chunk's triangles
    long smoothing;
    std::size_t dest; // its first triangle's place in the group
};

// Where pass 2 of a chunk writes: the attributes defined before it, and its runs in order.
struct Place {
    std::size_t v, vt, vn;
    std::span<const Run> runs;
};

// Pass 2 over a chunk: every statement's numbers and indices checked and written in place.
bool fill(std::string_view text, const Place& at, Data& d) {
    std::size_t nv = at.v, nvt = at.vt, nvn = at.vn; // defined so far
    std::uint32_t tri = 0;                           // the chunk's triangles so far
    const Run* run = at.runs.data();
    const Run* const runs_end = run + at.runs.size();
    std::vector<IndexedCorner> poly;
    for (Cursor cur{text.data(), text.data() + text.size()}; cur.p < cur.end; cur.next_line()) {
        const std::string_view kw = cur.keyword();
        if (kw.empty()) continue;
        float x[7];
        if (kw == "v") {
            if (numbers(cur, x, 7) < 3) return false;
            d.positions[nv++] = {x[0], x[1], x[2]};
        } else if (kw == "vn") {
            if (numbers(cur, x, 3) != 3) return false;
            d.normals[nvn++] = {x[0], x[1], x[2]};
        } else if (kw == "vt") {
            const int n = numbers(cur, x, 3);
            if (n < 1) return false;
            d.uvs[nvt++] = {x[0], 1 - (n > 1 ? x[1] : 0.0f)};
        } else if (kw == "f") {
            poly.clear();
            while (!cur.done()) {
                RawCorner raw;
                IndexedCorner c;
                std::int32_t v = 0;
                if (!corner(cur, raw) || !resolve(raw.v, nv, v) || (raw.vt != 0 && !resolve(raw.vt, nvt, c.uv)) ||
                    (raw.vn != 0 && !resolve(raw.vn, nvn, c.normal)))
                    return false;
                c.position = static_cast<std::uint32_t>(v);
                poly.push_back(c);
            }
            for (std::size_t k = 1; k + 1 < poly.size(); ++k, ++tri) {
                while (run != runs_end && run->end <= tri) ++run;
                if (run == runs_end) return false; // not the census's triangles (cannot happen)
                Group& g = d.groups[run->group];
                const std::size_t out = run->dest + (tri - run->first);
                g.corners[3 * out] = poly[0];
                g.corners[3 * out + 1] = poly[k];
                g.corners[3 * out + 2] = poly[k + 1];
                if (d.smoothing_groups) g.smoothing[out] = run->smoothing;
            }
        } // the other statements were read by the census
    }
    return true;
}

} // namespace

std::optional<Data> read_fast(std::string_view text, std::size_t nchunks) {
    if (text.size() >= 0x7FFFFFFFu) return std::nullopt; // indices would not fit IndexedCorner
    nchunks = std::max<std::size_t>(1, std::min(nchunks, text.size() / 64 + 1));
    std::vector<std::size_t> cut{0};
    for (std::size_t k = 1; k < nchunks; ++k) {
        std::size_t at = std::max(cut.back(), text.size() * k / nchunks);
        const auto nl = text.find('\n', at);
        at = nl == std::string_view::npos ? text.size() : nl + 1;
        if (at > cut.back() && at < text.size()) cut.push_back(at);
    }
    cut.push_back(text.size());
    const std::size_t n = cut.size() - 1;
    const auto chunk = [&](std::size_t c) { return text.substr(cut[c], cut[c + 1] - cut[c]); };
    std::vector<Census> census_of(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t c) { census(chunk(c), census_of[c]); });

    Data d;
    std::vector<Place> place(n);
    std::size_t nv = 0, nvt = 0, nvn = 0;
    for (std::size_t c = 0; c < n; ++c) {
        const Census& cs = census_of[c];
        if (!cs.ok) return std::nullopt;
        place[c] = {nv, nvt, nvn, {}};
        nv += cs.v, nvt += cs.vt, nvn += cs.vn;
        d.smoothing_groups |= cs.smoothing_groups;
        d.mtllibs.insert(d.mtllibs.end(), cs.mtllibs.begin(), cs.mtllibs.end());
    }
    if (nv >= 0x7FFFFFFFu || nvt >= 0x7FFFFFFFu || nvn >= 0x7FFFFFFFu) return std::nullopt;

    // The runs, chunk by chunk in file order, and the groups' sizes (first use orders them).
    std::vector<Run> runs;
    std::unordered_map<std::string, std::size_t> group_of{{"", 0}};
    d.groups.push_back({"", {}, {}});
    std::vector<std::size_t> group_size{0};
    std::size_t group = 0;
    long smoothing = 0;
    std::vector<std::size_t> first_run(n + 1, 0);
    for (std::size_t c = 0; c < n; ++c) {
        first_run[c] = runs.size();
        std::uint32_t at = 0;
        const auto close = [&](std::uint32_t upto) {
            if (upto > at) {
                runs.push_back({c, group, at, upto, smoothing, group_size[group]});
                group_size[group] += upto - at;
            }
            at = upto;
        };
        for (const Census::Event& e : census_of[c].events) {
            close(e.tri);
            if (!e.is_material) {
                smoothing = e.smoothing;
                continue;
            }
            const auto [it, added] = group_of.try_emplace(e.material, d.groups.size());
            if (added) {
                d.groups.push_back({e.material, {}, {}});
                group_size.push_back(0);
            }
            group = it->second;
        }
        close(census_of[c].tris);
    }
    first_run[n] = runs.size();
    for (std::size_t c = 0; c < n; ++c)
        place[c].runs = std::span<const Run>(runs).subspan(first_run[c], first_run[c + 1] - first_run[c]);

    // Every array at its final size, then pass 2 writes each element once, in parallel.
    // (The arrays are value-initialised first, each on its own thread.)
    tbb::parallel_for(std::size_t{0}, d.groups.size() + 3, [&](std::size_t k) {
        if (k == 0)
            shade::detail::resize_huge(d.positions, nv);
        else if (k == 1)
            shade::detail::resize_huge(d.uvs, nvt);
        else if (k == 2)
            shade::detail::resize_huge(d.normals, nvn);
        else {
            Group& g = d.groups[k - 3];
            shade::detail::resize_huge(g.corners, 3 * group_size[k - 3]);
            if (d.smoothing_groups) shade::detail::resize_huge(g.smoothing, group_size[k - 3]);
        }
    });
    std::atomic<bool> ok{true};
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t c) {
        if (ok && !fill(chunk(c), place[c], d)) ok = false;
    });
    if (!ok) return std::nullopt;
    std::erase_if(d.groups, [](const Group& g) { return g.corners.empty(); });
    if (d.groups.empty()) return std::nullopt; // the reference reader says "no faces"
    return d;
}

Data read(std::string_view text, const std::string& name, Warnings* warnings) {
    const std::size_t threads = std::max(1u, std::thread::hardware_concurrency());
    if (auto d = read_fast(text, std::max<std::size_t>(threads, text.size() >> 20))) return std::move(*d);
    return read_reference(text, name, warnings);
}

} // namespace shade::obj
