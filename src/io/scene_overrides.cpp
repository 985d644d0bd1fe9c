// Overrides of a scene file before it is read (SceneOverride: the CLI's --set, grid --vary, the
// viewer's edits), and the edited file written back as JSON.

#include "scene_reader.h"

namespace shade {

namespace scene_json {

// Apply one override to the parsed document (see SceneOverride).
void apply_override(Value& root, const SceneOverride& o, const std::string& file) {
    const auto fail = [&](const std::string& what) {
        throw InputError(Diagnostic{file, 0, 0, "--set " + o.path + "=" + o.value + ": " + what});
    };
    Value replacement;
    try {
        replacement = json::parse(o.value, "--set");
    } catch (const InputError& e) {
        // A bare word is a string; what starts like a number, array, object or string is JSON
        // that failed (1e400: "number out of range").
        if (!o.value.empty() && std::string_view("-+.0123456789[{\"").find(o.value[0]) != std::string_view::npos)
            fail(e.diagnostics().front().message);
        replacement.type = Value::Type::string;
        replacement.string = o.value;
    }
    Value* at = &root;
    std::size_t start = 0;
    while (true) {
        const std::size_t dot = o.path.find('.', start);
        const std::string key = o.path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (key.empty()) fail("empty field name in the path");
        Value* next = nullptr;
        if (at->is_array()) {
            std::size_t index = 0;
            const auto res = std::from_chars(key.data(), key.data() + key.size(), index);
            if (res.ec != std::errc() || res.ptr != key.data() + key.size() || index >= at->items.size())
                fail("'" + key + "' is not an index of the array (it has " + std::to_string(at->items.size()) +
                     " items)");
            next = &at->items[index];
        } else {
            if (at->type == Value::Type::null) at->type = Value::Type::object;
            if (!at->is_object()) fail("'" + key + "' is inside " + json::type_name(at->type) + ", not an object");
            for (auto& [k, v] : at->members)
                if (k == key) next = &v;
            // A field of a material that does not exist is a typo, not a new material.
            if (!next && at == root.find("materials") && dot != std::string::npos) {
                std::vector<std::string_view> names;
                for (const auto& m : at->members) names.push_back(m.first);
                fail("the scene has no material '" + key + "'" + did_you_mean(key, names));
            }
            if (!next) {
                at->members.push_back({key, Value{}});
                at->key_pos.push_back({});
                next = &at->members.back().second;
            }
        }
        at = next;
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    *at = std::move(replacement);
}

} // namespace scene_json

using json::Value;
using scene_json::apply_override;

std::string scene_json_with_overrides(std::string_view text, const std::string& name,
                                      const std::vector<SceneOverride>& overrides) {
    Value root = json::parse(text, name);
    for (const SceneOverride& o : overrides) apply_override(root, o, name);
    return json::write(root);
}

} // namespace shade
