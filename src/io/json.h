// A small strict JSON (RFC 8259) reader that remembers where every value and key starts, so
// scene-file diagnostics can say file:line:col. We use our own instead of nlohmann-json because
// Debian 12's 3.11 reports no positions for values, and every later error ("unknown field",
// "expected 3 numbers") must point at its place in the file.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shade::json {

struct Position {
    int line = 0, column = 0;
};

struct Member;

struct Value {
    enum class Type { null, boolean, number, string, array, object };
    Type type = Type::null;
    Position pos;
    bool boolean = false;
    double number = 0;
    std::string string;
    std::vector<Value> items;      // array
    std::vector<Member> members;   // object, in file order
    std::vector<Position> key_pos; // object: where each key starts

    const Value* find(std::string_view key) const;
    bool is_object() const { return type == Type::object; }
    bool is_array() const { return type == Type::array; }
    bool is_number() const { return type == Type::number; }
    bool is_string() const { return type == Type::string; }
};

/// One field of an object (a pair whose second half is a Value, complete only here).
struct Member {
    std::string first;
    Value second;
};

/// Name of a type for messages ("a number", "an object"...).
const char* type_name(Value::Type t);

/// Parse `text`; throws InputError naming `file`, line and column on the first syntax error.
Value parse(std::string_view text, const std::string& file);

/// `v` as JSON text that `parse` reads back to the same values: objects one member a line,
/// indented by two spaces a level; arrays of plain values on one line; numbers in the shortest
/// form that reads back to the same double.
std::string write(const Value& v);

} // namespace shade::json
