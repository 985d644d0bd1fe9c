// Reading viewer scripts (see script.h).
#include "script.h"

#include <sstream>

#include "shade/error.h"
#include "shade/io.h"

namespace shade::view {

std::vector<Action> read_script(const std::filesystem::path& path) {
    const std::string text = read_text_file(path);
    std::vector<Action> out;
    std::vector<Diagnostic> errors;
    std::istringstream in(text);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        const auto first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
        std::istringstream words(line.substr(first));
        Action a;
        a.line = n;
        words >> a.name;
        const ActionSpec* spec = nullptr;
        for (const ActionSpec& s : kActions)
            if (a.name == s.name) spec = &s;
        if (!spec) {
            std::string list;
            for (const ActionSpec& s : kActions) list += (list.empty() ? "" : ", ") + std::string(s.name);
            errors.push_back({path.string(), n, static_cast<int>(first) + 1,
                              "unknown action '" + a.name + "' (expected one of: " + list + ")"});
            continue;
        }
        if (a.name == "set") { // the value is the rest of the line, spaces and all
            std::string p, value;
            words >> p;
            std::getline(words, value);
            const auto v = value.find_first_not_of(" \t");
            if (!p.empty()) a.args.push_back(p);
            if (v != std::string::npos) a.args.push_back(value.substr(v));
        } else {
            for (std::string w; words >> w;) a.args.push_back(w);
        }
        const int count = static_cast<int>(a.args.size());
        if (count < spec->min_args || count > spec->max_args) {
            errors.push_back({path.string(), n, static_cast<int>(first) + 1,
                              "wrong arguments for '" + a.name + "': expected " + spec->help});
            continue;
        }
        out.push_back(std::move(a));
    }
    if (!errors.empty()) throw InputError(std::move(errors));
    return out;
}

} // namespace shade::view
