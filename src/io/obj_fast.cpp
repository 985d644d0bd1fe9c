// The fast OBJ geometry reader (obj_data.h): the file cut at line ends into chunks parsed in
// parallel without per-statement allocation, then joined: attribute arrays concatenated,
// relative and absolute indices resolved against the counts defined so far, triangles sorted
// into their material groups. It accepts exactly what the reference reader accepts without a
// diagnostic, and gives up (std::nullopt) on anything else, so that every message comes from
// the reference reader.
#include <algorithm>
#include <atomic>
#include <cstring>
#include <thread>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "io/obj_data.h"

namespace shade::obj {

namespace {

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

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
    // Past the end of this line.
    void next_line() {
        const auto* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
        p = nl ? nl + 1 : end;
    }
};

// A corner as written: the raw indices, 0 where absent (indices beyond 32 bits are left to the
// reference reader).
struct RawCorner {
    std::int32_t v, vt, vn;
};

// What one chunk holds; `tri` fields count the chunk's own triangles.
struct Chunk {
    std::vector<Vec3> v, vn;
    std::vector<Vec2> vt;
    std::vector<RawCorner> corners;
    struct Counts { // attributes defined in this chunk before triangle `tri` and after the previous Counts
        std::uint32_t tri, v, vt, vn;
    };
    std::vector<Counts> counts;
    struct Event { // before triangle `tri`: a usemtl (material) or an `s` (smoothing)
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

// Parses numbers into out[0..max) until the statement ends; their count, or -1 when one is not a
// finite number or there are more than max.
int numbers(Cursor& c, float* out, int max) {
    int n = 0;
    while (!c.done()) {
        if (n == max) return -1;
        const auto f = parse_float(c.token());
        if (!f) return -1;
        out[n++] = *f;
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

void parse_chunk(std::string_view text, Chunk& c) {
    const char* p = text.data();
    const char* const end = p + text.size();
    std::vector<RawCorner> poly;
    Chunk::Counts last{0, 0, 0, 0};
    bool counted = false;
    for (Cursor cur{p, end}; cur.p < end; cur.next_line()) {
        const std::string_view kw = cur.token();
        if (kw.empty()) continue;
        float x[7];
        const auto tri = static_cast<std::uint32_t>(c.corners.size() / 3);
        if (kw == "v") {
            if (numbers(cur, x, 7) < 3) return void(c.ok = false);
            c.v.push_back({x[0], x[1], x[2]});
        } else if (kw == "vn") {
            if (numbers(cur, x, 3) != 3) return void(c.ok = false);
            c.vn.push_back({x[0], x[1], x[2]});
        } else if (kw == "vt") {
            const int n = numbers(cur, x, 3);
            if (n < 1) return void(c.ok = false);
            c.vt.push_back({x[0], 1 - (n > 1 ? x[1] : 0.0f)});
        } else if (kw == "f") {
            poly.clear();
            while (!cur.done()) {
                RawCorner r;
                if (!parse_corner(cur.token(), r)) return void(c.ok = false);
                poly.push_back(r);
            }
            if (poly.size() < 3) return void(c.ok = false);
            const Chunk::Counts now{tri, static_cast<std::uint32_t>(c.v.size()),
                                    static_cast<std::uint32_t>(c.vt.size()), static_cast<std::uint32_t>(c.vn.size())};
            if (!counted || now.v != last.v || now.vt != last.vt || now.vn != last.vn) {
                c.counts.push_back(now);
                last = now;
                counted = true;
            }
            for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
                c.corners.push_back(poly[0]);
                c.corners.push_back(poly[k]);
                c.corners.push_back(poly[k + 1]);
            }
        } else if (kw == "usemtl") {
            c.events.push_back({tri, true, cur.rest(), 0});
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
            c.events.push_back({tri, false, {}, value});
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
    std::vector<Chunk> chunks(n);
    tbb::parallel_for(std::size_t{0}, n,
                      [&](std::size_t c) { parse_chunk(text.substr(cut[c], cut[c + 1] - cut[c]), chunks[c]); });

    Data d;
    std::vector<std::size_t> base_v(n + 1, 0), base_vt(n + 1, 0), base_vn(n + 1, 0);
    for (std::size_t c = 0; c < n; ++c) {
        if (!chunks[c].ok) return std::nullopt;
        base_v[c + 1] = base_v[c] + chunks[c].v.size();
        base_vt[c + 1] = base_vt[c] + chunks[c].vt.size();
        base_vn[c + 1] = base_vn[c] + chunks[c].vn.size();
        d.smoothing_groups |= chunks[c].smoothing_groups;
    }
    if (base_v[n] >= 0x7FFFFFFFu || base_vt[n] >= 0x7FFFFFFFu || base_vn[n] >= 0x7FFFFFFFu) return std::nullopt;
    d.positions.reserve(base_v[n]);
    d.uvs.reserve(base_vt[n]);
    d.normals.reserve(base_vn[n]);
    for (const Chunk& c : chunks) {
        d.positions.insert(d.positions.end(), c.v.begin(), c.v.end());
        d.uvs.insert(d.uvs.end(), c.vt.begin(), c.vt.end());
        d.normals.insert(d.normals.end(), c.vn.begin(), c.vn.end());
        d.mtllibs.insert(d.mtllibs.end(), c.mtllibs.begin(), c.mtllibs.end());
    }

    // Runs of triangles with one material and smoothing group, in file order.
    struct Run {
        std::size_t chunk, group;
        std::uint32_t first, end; // the chunk's triangles
        long smoothing;
        std::size_t dest; // first triangle in the group
    };
    std::vector<Run> runs;
    std::unordered_map<std::string, std::size_t> group_of{{"", 0}};
    d.groups.push_back({"", {}, {}});
    std::vector<std::size_t> group_size{0};
    std::size_t group = 0;
    long smoothing = 0;
    for (std::size_t c = 0; c < n; ++c) {
        const auto tris = static_cast<std::uint32_t>(chunks[c].corners.size() / 3);
        std::uint32_t at = 0;
        const auto close = [&](std::uint32_t upto) {
            if (upto > at) {
                runs.push_back({c, group, at, upto, smoothing, group_size[group]});
                group_size[group] += upto - at;
            }
            at = upto;
        };
        for (const Chunk::Event& e : chunks[c].events) {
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
        close(tris);
    }
    for (std::size_t g = 0; g < d.groups.size(); ++g) {
        d.groups[g].corners.resize(3 * group_size[g]);
        if (d.smoothing_groups) d.groups[g].smoothing.resize(group_size[g]);
    }

    // Resolve the indices, in parallel over chunks (each run writes its own range of its group).
    std::vector<std::vector<const Run*>> runs_of(n);
    for (const Run& r : runs) runs_of[r.chunk].push_back(&r);
    std::atomic<bool> ok{true};
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t c) {
        const Chunk& ch = chunks[c];
        std::size_t k = 0; // the Counts in force
        for (const Run* r : runs_of[c]) {
            Group& g = d.groups[r->group];
            for (std::uint32_t t = r->first; t < r->end; ++t) {
                while (k + 1 < ch.counts.size() && ch.counts[k + 1].tri <= t) ++k;
                const Chunk::Counts& cnt = ch.counts[k];
                const std::size_t out = r->dest + (t - r->first);
                for (int i = 0; i < 3; ++i) {
                    const RawCorner& raw = ch.corners[3 * t + i];
                    IndexedCorner& ic = g.corners[3 * out + i];
                    std::int32_t v = 0;
                    if (!resolve(raw.v, base_v[c] + cnt.v, v) ||
                        (raw.vt != 0 && !resolve(raw.vt, base_vt[c] + cnt.vt, ic.uv)) ||
                        (raw.vn != 0 && !resolve(raw.vn, base_vn[c] + cnt.vn, ic.normal))) {
                        ok = false;
                        return;
                    }
                    ic.position = static_cast<std::uint32_t>(v);
                }
                if (d.smoothing_groups) g.smoothing[out] = r->smoothing;
            }
        }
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
