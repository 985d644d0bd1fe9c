// Guards in front of Assimp: checks of a PLY or COLLADA file's structure, made before the
// library sees the bytes, for the inputs on which Assimp 5.2 crashes, aborts, hangs or
// allocates without bound (issue 12): PLY headers it loops on, bodies shorter than their header
// says, element counts no body can hold; COLLADA nested so deep or instancing so often (or
// itself) that its recursive reader overflows the stack or expands the graph exponentially.
#include <charconv>
#include <cstdlib>
#include <map>
#include <set>

#include "model_loaders.h"

namespace shade::detail {

namespace {

std::vector<std::string_view> words_of(std::string_view line) {
    std::vector<std::string_view> w;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        const std::size_t b = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
        if (i > b) w.push_back(line.substr(b, i - b));
    }
    return w;
}

// PLY scalar types and their sizes in bytes (Turk 1994, "The PLY polygon file format").
int ply_type_size(std::string_view t) {
    static const std::map<std::string_view, int> kTypes = {{"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},
                                                           {"short", 2}, {"ushort", 2},  {"int16", 2},  {"uint16", 2},
                                                           {"int", 4},   {"uint", 4},    {"int32", 4},  {"uint32", 4},
                                                           {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
    const auto it = kTypes.find(t);
    return it == kTypes.end() ? 0 : it->second;
}

struct PlyProperty {
    bool list = false;
    std::string_view count_type, type;
};
struct PlyElement {
    std::string_view name;
    long long count = 0;
    std::vector<PlyProperty> properties;
    int line = 0;
};

// An integer of `type` read from the little- or big-endian bytes at `p`.
long long ply_integer(const unsigned char* p, std::string_view type, bool big) {
    const int n = ply_type_size(type);
    unsigned long long u = 0;
    for (int k = 0; k < n; ++k) u |= static_cast<unsigned long long>(p[big ? k : n - 1 - k]) << (8 * (n - 1 - k));
    const bool is_signed =
        type == "char" || type == "int8" || type == "short" || type == "int16" || type == "int" || type == "int32";
    if (is_signed && n < 8 && (u >> (8 * n - 1)) & 1) return static_cast<long long>(u) - (1ll << (8 * n));
    return static_cast<long long>(u);
}

} // namespace

void check_ply(std::string_view bytes, const std::filesystem::path& path) {
    int n = 0; // the line of the header being read
    const auto fail = [&](const std::string& what) { throw InputError(Diagnostic{path.string(), n, 0, what}); };
    std::size_t at = 0;
    std::string format;
    std::vector<PlyElement> elements;
    for (;;) {
        ++n;
        const std::size_t end = bytes.find('\n', at);
        if (end == std::string_view::npos || n > 10000) {
            if (n == 1) fail("not a PLY file: expected 'ply' on the first line");
            fail("the PLY header has no 'end_header'");
        }
        std::string_view line = bytes.substr(at, end - at);
        at = end + 1;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (n == 1) {
            if (line != "ply") fail("not a PLY file: expected 'ply' on the first line");
            continue;
        }
        const std::vector<std::string_view> w = words_of(line);
        if (w.empty()) fail("empty line in the PLY header");
        if (w[0] == "end_header") break;
        if (w[0] == "comment" || w[0] == "obj_info") continue;
        if (w[0] == "format") {
            if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
                fail("expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
            format = w[1];
            continue;
        }
        if (w[0] == "element") {
            long long count = -1;
            if (w.size() != 3 ||
                std::from_chars(w[2].data(), w[2].data() + w[2].size(), count).ptr != w[2].data() + w[2].size() ||
                count < 0 || count > (1ll << 28))
                fail("expected 'element NAME COUNT' with a count up to 2^28");
            elements.push_back({w[1], count, {}, n});
            continue;
        }
        if (w[0] == "property") {
            if (elements.empty()) fail("a property before any element");
            const bool list = w.size() == 5 && w[1] == "list" && ply_type_size(w[2]) && ply_type_size(w[3]);
            if (!list && !(w.size() == 3 && ply_type_size(w[1])))
                fail("expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
            if (list && (w[2] == "float" || w[2] == "double" || w[2] == "float32" || w[2] == "float64"))
                fail("a list count must be an integer type");
            elements.back().properties.push_back(list ? PlyProperty{true, w[2], w[3]} : PlyProperty{false, {}, w[1]});
            continue;
        }
        fail("unexpected '" + std::string(w[0]) + "' in the PLY header");
    }
    if (elements.empty()) fail("the PLY header declares no element");
    if (format.empty()) fail("the PLY header has no 'format' line");
    for (const PlyElement& e : elements)
        if (e.count > 0 && e.properties.empty()) {
            n = e.line;
            fail("element '" + std::string(e.name) + "' has no properties");
        }
    // The body: exactly what the header declares must be there (Assimp aborts or reads past the
    // end otherwise). Every step below consumes input, so the walk is linear in the file.
    const int header_lines = n;
    n = 0;
    const std::string_view body = bytes.substr(at);
    const auto truncated = [&](const PlyElement& e, long long item) {
        fail("the PLY body ends in element '" + std::string(e.name) + "' " + std::to_string(item) + " of " +
             std::to_string(e.count) + " (truncated file?)");
    };
    if (format == "ascii") {
        // One element per line, as the format is written (and as Assimp reads it): the line
        // holds exactly the numbers its properties declare.
        std::size_t i = 0;
        n = header_lines;
        const auto number = [](std::string_view t) {
            double d = 0;
            return !t.empty() && std::from_chars(t.data(), t.data() + t.size(), d).ptr == t.data() + t.size();
        };
        for (const PlyElement& e : elements)
            for (long long item = 0; item < e.count; ++item) {
                if (i >= body.size()) truncated(e, item);
                std::size_t end = body.find('\n', i);
                if (end == std::string_view::npos) end = body.size();
                const std::vector<std::string_view> w = words_of(body.substr(i, end - i));
                i = end + 1;
                ++n;
                std::size_t k = 0;
                const auto bad = [&](const std::string& what) {
                    fail("element '" + std::string(e.name) + "' " + std::to_string(item) + ": " + what);
                };
                for (const PlyProperty& p : e.properties) {
                    long long items = 1;
                    if (p.list) {
                        if (k >= w.size()) bad("the line ends before its properties do");
                        const std::string_view t = w[k++];
                        if (std::from_chars(t.data(), t.data() + t.size(), items).ptr != t.data() + t.size() ||
                            items < 0)
                            bad("expected a list length, found '" + std::string(t.substr(0, 32)) + "'");
                    }
                    if (static_cast<unsigned long long>(items) > w.size() - k)
                        bad("the line ends before its properties do");
                    for (long long j = 0; j < items; ++j, ++k)
                        if (!number(w[k])) bad("expected a number, found '" + std::string(w[k].substr(0, 32)) + "'");
                }
                if (k != w.size()) bad("more numbers on the line than its properties declare");
            }
    } else {
        const bool big = format == "binary_big_endian";
        std::size_t i = 0;
        for (const PlyElement& e : elements)
            for (long long item = 0; item < e.count; ++item)
                for (const PlyProperty& p : e.properties) {
                    unsigned long long items = 1;
                    if (p.list) {
                        const int cs = ply_type_size(p.count_type);
                        if (body.size() - i < static_cast<std::size_t>(cs)) truncated(e, item);
                        const long long c =
                            ply_integer(reinterpret_cast<const unsigned char*>(body.data() + i), p.count_type, big);
                        if (c < 0) fail("element '" + std::string(e.name) + "': a negative list length");
                        items = static_cast<unsigned long long>(c);
                        i += cs;
                    }
                    const unsigned long long need = items * ply_type_size(p.type);
                    if (need > body.size() - i) truncated(e, item);
                    i += need;
                }
    }
}

void check_collada(std::string_view xml, const std::filesystem::path& path) {
    constexpr int kMaxDepth = 512; // element nesting, and chains of instanced nodes
    const auto fail = [&](int line, const std::string& what) {
        throw InputError(Diagnostic{path.string(), line, 0, what});
    };
    // One pass over the tags: element depth, each <node> with its parent, id, the nodes it
    // instances (instance_node url="#id") and the triangles of the geometry it instances.
    struct Node {
        int parent = -1, line = 0;
        std::vector<std::string> instances;
        std::vector<std::string> geometries;
    };
    std::vector<Node> nodes;
    std::map<std::string, int, std::less<>> node_by_id;
    std::map<std::string, double, std::less<>> geometry_triangles;
    std::vector<std::pair<std::string, int>> open; // element names, and the node index when one
    std::vector<int> node_stack;
    std::string geometry; // the <geometry> being read
    int line = 1;
    std::size_t i = 0;
    const auto advance_to = [&](std::size_t j) {
        for (; i < j && i < xml.size(); ++i)
            if (xml[i] == '\n') ++line;
        i = std::min(j, xml.size());
    };
    while (i < xml.size()) {
        const std::size_t lt = xml.find('<', i);
        if (lt == std::string_view::npos) break;
        advance_to(lt);
        const auto skip_past = [&](std::string_view end) {
            const std::size_t e = xml.find(end, i);
            if (e == std::string_view::npos) fail(line, "unterminated markup in the COLLADA file");
            advance_to(e + end.size());
        };
        if (xml.substr(i, 4) == "<!--") {
            skip_past("-->");
            continue;
        }
        if (xml.substr(i, 9) == "<![CDATA[") {
            skip_past("]]>");
            continue;
        }
        if (xml.substr(i, 2) == "<?" || xml.substr(i, 2) == "<!") {
            skip_past(">");
            continue;
        }
        // A tag: its name, then attributes (quoted values may hold '>').
        const bool closing = xml.substr(i, 2) == "</";
        std::size_t j = i + (closing ? 2 : 1);
        const std::size_t name_start = j;
        while (j < xml.size() && !std::isspace(static_cast<unsigned char>(xml[j])) && xml[j] != '>' && xml[j] != '/')
            ++j;
        std::string_view name = xml.substr(name_start, j - name_start);
        if (const std::size_t colon = name.find(':'); colon != std::string_view::npos) name = name.substr(colon + 1);
        std::map<std::string_view, std::string_view> attrs;
        bool self_closing = false;
        for (;;) {
            while (j < xml.size() && std::isspace(static_cast<unsigned char>(xml[j]))) ++j;
            if (j >= xml.size()) fail(line, "unterminated tag in the COLLADA file");
            if (xml[j] == '>') break;
            if (xml[j] == '/') {
                self_closing = true;
                ++j;
                continue;
            }
            const std::size_t ab = j;
            while (j < xml.size() && xml[j] != '=' && xml[j] != '>' &&
                   !std::isspace(static_cast<unsigned char>(xml[j])))
                ++j;
            const std::string_view key = xml.substr(ab, j - ab);
            while (j < xml.size() && std::isspace(static_cast<unsigned char>(xml[j]))) ++j;
            if (j < xml.size() && xml[j] == '=') {
                ++j;
                while (j < xml.size() && std::isspace(static_cast<unsigned char>(xml[j]))) ++j;
                if (j >= xml.size() || (xml[j] != '"' && xml[j] != '\'')) fail(line, "an unquoted attribute value");
                const char q = xml[j];
                const std::size_t ve = xml.find(q, j + 1);
                if (ve == std::string_view::npos) fail(line, "unterminated attribute value");
                attrs[key] = xml.substr(j + 1, ve - j - 1);
                j = ve + 1;
            } else if (key.empty()) {
                ++j; // stray character: skip it
            }
        }
        const int tag_line = line;
        advance_to(j + 1);
        const auto url_id = [&](std::string_view key) {
            const auto it = attrs.find(key);
            return it == attrs.end() ? std::string()
                                     : std::string(it->second.substr(it->second.starts_with('#') ? 1 : 0));
        };
        if (closing) {
            if (open.empty()) fail(tag_line, "a closing tag without an opening one");
            if (open.back().second >= 0) node_stack.pop_back();
            if (open.back().first == "geometry") geometry.clear();
            open.pop_back();
            continue;
        }
        if (open.size() >= kMaxDepth)
            fail(tag_line, "elements are nested deeper than " + std::to_string(kMaxDepth) + " levels");
        int node = -1;
        if (name == "node") {
            node = static_cast<int>(nodes.size());
            nodes.push_back({node_stack.empty() ? -1 : node_stack.back(), tag_line, {}, {}});
            if (const auto id = url_id("id"); !id.empty()) node_by_id.emplace(id, node);
        } else if (name == "instance_node" && !node_stack.empty()) {
            nodes[node_stack.back()].instances.push_back(url_id("url"));
        } else if (name == "instance_geometry" && !node_stack.empty()) {
            nodes[node_stack.back()].geometries.push_back(url_id("url"));
        } else if (name == "geometry") {
            geometry = url_id("id");
        } else if (!geometry.empty() && (name == "triangles" || name == "polylist" || name == "polygons" ||
                                         name == "trifans" || name == "tristrips")) {
            const auto it = attrs.find("count");
            geometry_triangles[geometry] += it == attrs.end() ? 0 : std::atof(std::string(it->second).c_str());
        }
        if (!self_closing) {
            open.push_back({std::string(name), node});
            if (node >= 0) node_stack.push_back(node);
        }
    }
    // What each node expands to, children and instanced nodes included (memoised, iterative):
    // instance counts, triangles, and the length of the longest chain below it.
    std::vector<std::vector<int>> below(nodes.size());
    for (std::size_t k = 0; k < nodes.size(); ++k) {
        if (nodes[k].parent >= 0) below[nodes[k].parent].push_back(static_cast<int>(k));
        for (const std::string& id : nodes[k].instances)
            if (const auto it = node_by_id.find(id); it != node_by_id.end()) below[k].push_back(it->second);
    }
    struct Expansion {
        double instances = 0, triangles = 0;
        int depth = 0;
    };
    std::vector<Expansion> ex(nodes.size());
    std::vector<int> state(nodes.size(), 0); // 0 new, 1 on the stack, 2 done
    for (std::size_t root = 0; root < nodes.size(); ++root) {
        if (state[root]) continue;
        std::vector<std::pair<int, std::size_t>> stack{{static_cast<int>(root), 0}};
        state[root] = 1;
        while (!stack.empty()) {
            auto& [k, next] = stack.back();
            if (next < below[k].size()) {
                const int c = below[k][next++];
                if (state[c] == 1) fail(nodes[c].line, "node instances itself (an instance_node cycle)");
                if (state[c] == 0) {
                    state[c] = 1;
                    stack.push_back({c, 0});
                }
                continue;
            }
            Expansion e{1, 0, 0};
            for (const std::string& g : nodes[k].geometries)
                if (const auto it = geometry_triangles.find(g); it != geometry_triangles.end())
                    e.triangles += it->second;
            for (int c : below[k]) {
                e.instances += ex[c].instances;
                e.triangles += ex[c].triangles;
                e.depth = std::max(e.depth, ex[c].depth + 1);
            }
            ex[k] = e;
            state[k] = 2;
            if (e.depth > kMaxDepth)
                fail(nodes[k].line, "nodes and instanced nodes are nested deeper than " + std::to_string(kMaxDepth));
            const auto size = [](double x) {
                char s[32];
                std::snprintf(s, sizeof s, "%.0f", x);
                return std::string(s);
            };
            if (e.instances > static_cast<double>(kMaxInstances))
                fail(nodes[k].line, "the node graph expands to " + size(e.instances) + " nodes, more than " +
                                        std::to_string(kMaxInstances) + " (it instances the same nodes too often)");
            if (e.triangles > static_cast<double>(kMaxInstancedTriangles))
                fail(nodes[k].line, "the node graph places " + size(e.triangles) + " triangles, more than " +
                                        std::to_string(kMaxInstancedTriangles) +
                                        " (it instances the same nodes too often)");
            stack.pop_back();
        }
    }
}

} // namespace shade::detail
