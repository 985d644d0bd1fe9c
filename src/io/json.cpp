// Strict recursive-descent JSON parser with positions (see json.h). Rejects what RFC 8259
// rejects: trailing commas, comments, leading zeros, control characters in strings, lone
// surrogates, duplicate keys (ambiguous in a scene), and nesting deeper than 200.
#include "json.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <unordered_set>

#include "shade/error.h"

namespace shade::json {

const Value* Value::find(std::string_view key) const {
    for (const auto& [k, v] : members)
        if (k == key) return &v;
    return nullptr;
}

const char* type_name(Value::Type t) {
    switch (t) {
    case Value::Type::null:
        return "null";
    case Value::Type::boolean:
        return "a boolean";
    case Value::Type::number:
        return "a number";
    case Value::Type::string:
        return "a string";
    case Value::Type::array:
        return "an array";
    case Value::Type::object:
        return "an object";
    }
    return "?";
}

namespace {
class Parser {
  public:
    Parser(std::string_view text, const std::string& file) : m_text(text), m_file(file) {}

    Value document() {
        skip_ws();
        Value v = value(0);
        skip_ws();
        if (m_i < m_text.size()) fail("unexpected text after the JSON document");
        return v;
    }

  private:
    std::string_view m_text;
    const std::string& m_file;
    std::size_t m_i = 0;
    int m_line = 1, m_col = 1;

    [[noreturn]] void fail(const std::string& what) { throw InputError(Diagnostic{m_file, m_line, m_col, what}); }
    Position here() const { return {m_line, m_col}; }
    bool at_end() const { return m_i >= m_text.size(); }
    char peek() const { return at_end() ? '\0' : m_text[m_i]; }
    void advance() {
        if (m_text[m_i] == '\n') {
            ++m_line;
            m_col = 1;
        } else if ((static_cast<unsigned char>(m_text[m_i]) & 0xC0) != 0x80) {
            ++m_col; // count code points, not UTF-8 continuation bytes
        }
        ++m_i;
    }
    void skip_ws() {
        while (!at_end() && (peek() == ' ' || peek() == '\t' || peek() == '\n' || peek() == '\r')) advance();
    }
    void expect(char c, const char* what) {
        if (peek() != c) fail(std::string("expected ") + what + describe_here());
        advance();
    }
    std::string describe_here() const {
        if (at_end()) return ", found the end of the file";
        const char c = peek();
        if (static_cast<unsigned char>(c) < 0x20) return ", found a control character";
        return std::string(", found '") + c + "'";
    }

    Value value(int depth) {
        if (depth > 200) fail("nesting deeper than 200 levels");
        Value v;
        v.pos = here();
        switch (peek()) {
        case '{':
            object(v, depth);
            break;
        case '[':
            array(v, depth);
            break;
        case '"':
            v.type = Value::Type::string;
            v.string = string();
            break;
        case 't':
            literal("true");
            v.type = Value::Type::boolean;
            v.boolean = true;
            break;
        case 'f':
            literal("false");
            v.type = Value::Type::boolean;
            break;
        case 'n':
            literal("null");
            break;
        default:
            if (peek() == '-' || (peek() >= '0' && peek() <= '9')) {
                v.type = Value::Type::number;
                v.number = number();
            } else {
                fail("expected a value (object, array, string, number, true, false or null)" + describe_here());
            }
        }
        return v;
    }

    void literal(std::string_view word) {
        if (m_text.substr(m_i, word.size()) != word) fail("expected '" + std::string(word) + "'");
        for (std::size_t k = 0; k < word.size(); ++k) advance();
    }

    void object(Value& v, int depth) {
        v.type = Value::Type::object;
        advance(); // {
        skip_ws();
        if (peek() == '}') {
            advance();
            return;
        }
        std::unordered_set<std::string> seen;
        for (;;) {
            skip_ws();
            const Position kp = here();
            if (peek() != '"') fail("expected a field name in double quotes" + describe_here());
            std::string key = string();
            // A hash set, not a scan of the members: an object of 100,000 keys stays linear.
            if (!seen.insert(key).second) {
                m_line = kp.line, m_col = kp.column;
                fail("duplicate field '" + key + "'");
            }
            skip_ws();
            expect(':', "':' after the field name");
            skip_ws();
            Value item = value(depth + 1);
            v.members.push_back({std::move(key), std::move(item)});
            v.key_pos.push_back(kp);
            skip_ws();
            if (peek() == ',') {
                advance();
                skip_ws();
                if (peek() == '}') fail("trailing comma before '}'");
                continue;
            }
            expect('}', "',' or '}' in the object");
            return;
        }
    }

    void array(Value& v, int depth) {
        v.type = Value::Type::array;
        advance(); // [
        skip_ws();
        if (peek() == ']') {
            advance();
            return;
        }
        for (;;) {
            skip_ws();
            v.items.push_back(value(depth + 1));
            skip_ws();
            if (peek() == ',') {
                advance();
                skip_ws();
                if (peek() == ']') fail("trailing comma before ']'");
                continue;
            }
            expect(']', "',' or ']' in the array");
            return;
        }
    }

    unsigned hex4() {
        unsigned u = 0;
        for (int k = 0; k < 4; ++k) {
            const char c = peek();
            u <<= 4;
            if (c >= '0' && c <= '9')
                u |= c - '0';
            else if (c >= 'a' && c <= 'f')
                u |= c - 'a' + 10;
            else if (c >= 'A' && c <= 'F')
                u |= c - 'A' + 10;
            else
                fail("expected 4 hex digits after \\u");
            advance();
        }
        return u;
    }

    static void append_utf8(std::string& s, unsigned cp) {
        if (cp < 0x80)
            s += static_cast<char>(cp);
        else if (cp < 0x800)
            s += static_cast<char>(0xC0 | (cp >> 6)), s += static_cast<char>(0x80 | (cp & 0x3F));
        else if (cp < 0x10000)
            s += static_cast<char>(0xE0 | (cp >> 12)), s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)),
                s += static_cast<char>(0x80 | (cp & 0x3F));
        else
            s += static_cast<char>(0xF0 | (cp >> 18)), s += static_cast<char>(0x80 | ((cp >> 12) & 0x3F)),
                s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)), s += static_cast<char>(0x80 | (cp & 0x3F));
    }

    std::string string() {
        advance(); // opening quote
        std::string s;
        for (;;) {
            if (at_end()) fail("unterminated string");
            const char c = peek();
            if (c == '"') {
                advance();
                return s;
            }
            if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string (write it as an escape)");
            if (c != '\\') {
                s += c;
                advance();
                continue;
            }
            advance();
            const char e = peek();
            if (at_end()) fail("unterminated string");
            advance();
            switch (e) {
            case '"':
                s += '"';
                break;
            case '\\':
                s += '\\';
                break;
            case '/':
                s += '/';
                break;
            case 'b':
                s += '\b';
                break;
            case 'f':
                s += '\f';
                break;
            case 'n':
                s += '\n';
                break;
            case 'r':
                s += '\r';
                break;
            case 't':
                s += '\t';
                break;
            case 'u': {
                unsigned cp = hex4();
                if (cp >= 0xD800 && cp <= 0xDBFF) {
                    if (peek() != '\\') fail("lone UTF-16 surrogate in \\u escape");
                    advance();
                    if (peek() != 'u') fail("lone UTF-16 surrogate in \\u escape");
                    advance();
                    const unsigned lo = hex4();
                    if (lo < 0xDC00 || lo > 0xDFFF) fail("invalid UTF-16 surrogate pair");
                    cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
                    fail("lone UTF-16 surrogate in \\u escape");
                }
                append_utf8(s, cp);
                break;
            }
            default:
                fail(std::string("unknown escape '\\") + e + "'");
            }
        }
    }

    double number() {
        const std::size_t start = m_i;
        auto digits = [&] {
            if (!(peek() >= '0' && peek() <= '9')) fail("expected a digit" + describe_here());
            while (peek() >= '0' && peek() <= '9') advance();
        };
        if (peek() == '-') advance();
        if (peek() == '0') {
            advance();
            if (peek() >= '0' && peek() <= '9') fail("leading zeros are not allowed in JSON numbers");
        } else {
            digits();
        }
        if (peek() == '.') {
            advance();
            digits();
        }
        if (peek() == 'e' || peek() == 'E') {
            advance();
            if (peek() == '+' || peek() == '-') advance();
            digits();
        }
        double d = 0;
        const auto res = std::from_chars(m_text.data() + start, m_text.data() + m_i, d);
        if (res.ec != std::errc() || !std::isfinite(d)) fail("number out of range");
        return d;
    }
};
} // namespace

Value parse(std::string_view text, const std::string& file) { return Parser(text, file).document(); }

namespace {
void write_string(std::string& out, const std::string& s) {
    out += '"';
    for (const char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
            out += buf;
        } else {
            out += c;
        }
    }
    out += '"';
}

void write_value(std::string& out, const Value& v, int indent) {
    switch (v.type) {
    case Value::Type::null:
        out += "null";
        return;
    case Value::Type::boolean:
        out += v.boolean ? "true" : "false";
        return;
    case Value::Type::number: {
        char buf[32];
        const auto res = std::to_chars(buf, buf + sizeof buf, v.number);
        out.append(buf, res.ptr);
        return;
    }
    case Value::Type::string:
        write_string(out, v.string);
        return;
    case Value::Type::array: {
        const bool flat =
            std::all_of(v.items.begin(), v.items.end(), [](const Value& x) { return !x.is_array() && !x.is_object(); });
        const std::string pad(2 * (indent + 1), ' ');
        out += '[';
        for (std::size_t i = 0; i < v.items.size(); ++i) {
            out += i ? (flat ? ", " : ",\n") : (flat ? "" : "\n");
            if (!flat) out += pad;
            write_value(out, v.items[i], indent + 1);
        }
        if (!flat && !v.items.empty()) out += "\n" + std::string(2 * indent, ' ');
        out += ']';
        return;
    }
    case Value::Type::object: {
        const std::string pad(2 * (indent + 1), ' ');
        out += '{';
        for (std::size_t i = 0; i < v.members.size(); ++i) {
            out += i ? ",\n" : "\n";
            out += pad;
            write_string(out, v.members[i].first);
            out += ": ";
            write_value(out, v.members[i].second, indent + 1);
        }
        if (!v.members.empty()) out += "\n" + std::string(2 * indent, ' ');
        out += '}';
        return;
    }
    }
}
} // namespace

std::string write(const Value& v) {
    std::string out;
    write_value(out, v, 0);
    out += '\n';
    return out;
}

} // namespace shade::json
