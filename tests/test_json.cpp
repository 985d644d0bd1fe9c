// The JSON reader: values, positions, and RFC 8259's rejections with line:column.
#include <gtest/gtest.h>

#include "io/json.h"
#include "shade/error.h"

using namespace shade;

namespace {
Diagnostic parse_error(std::string_view text) {
    try {
        json::parse(text, "t.json");
    } catch (const InputError& e) {
        EXPECT_EQ(e.diagnostics().size(), 1u);
        return e.diagnostics()[0];
    }
    ADD_FAILURE() << "no error for: " << text;
    return {};
}
} // namespace

TEST(Json, ValuesAndPositions) {
    const json::Value v = json::parse("{\n  \"a\": [1, -2.5e1, true, null],\n  \"b\": \"x\\u00e9\\n\"\n}", "t.json");
    ASSERT_TRUE(v.is_object());
    const json::Value* a = v.find("a");
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->pos.line, 2);
    EXPECT_EQ(a->pos.column, 8);
    EXPECT_EQ(a->items[1].number, -25.0);
    EXPECT_EQ(a->items[1].pos.column, 12);
    EXPECT_TRUE(a->items[2].boolean);
    EXPECT_EQ(a->items[3].type, json::Value::Type::null);
    EXPECT_EQ(v.find("b")->string, "x\xc3\xa9\n");
    EXPECT_EQ(v.key_pos[1].line, 3);
    EXPECT_EQ(v.key_pos[1].column, 3);
}

TEST(Json, SurrogatePairs) {
    EXPECT_EQ(json::parse("\"\\ud83d\\ude00\"", "t").string, "\xf0\x9f\x98\x80");
    EXPECT_NE(parse_error("\"\\ud83d\"").message.find("surrogate"), std::string::npos);
}

TEST(Json, SyntaxErrorsHaveLineAndColumn) {
    const Diagnostic d = parse_error("{\n  \"a\": 1,\n  \"b\": ]\n}");
    EXPECT_EQ(d.file, "t.json");
    EXPECT_EQ(d.line, 3);
    EXPECT_EQ(d.column, 8);
    EXPECT_NE(d.message.find("expected a value"), std::string::npos);
    EXPECT_EQ(d.to_string().rfind("t.json:3:8: ", 0), 0u);
}

TEST(Json, Rejections) {
    for (const char* bad : {"{\"a\": 1,}",
                            "[1, 2,]",
                            "{\"a\" 1}",
                            "[01]",
                            "[1.]",
                            "[.5]",
                            "[+1]",
                            "[1e400]",
                            "{\"a\": 1, \"a\": 2}",
                            "\"tab\there\"",
                            "[1] [2]",
                            "{'a': 1}",
                            "// c\n{}",
                            "[nul]",
                            "\"abc",
                            "[1, 2",
                            "",
                            "   ",
                            "{\"a\":\"\\q\"}",
                            "[NaN]",
                            "[Infinity]"}) {
        SCOPED_TRACE(bad);
        parse_error(bad);
    }
}

TEST(Json, DeepNestingIsAnErrorNotACrash) {
    const std::string deep(100000, '[');
    EXPECT_NE(parse_error(deep).message.find("nesting"), std::string::npos);
}

TEST(Json, DuplicateKeyPointsAtTheSecondKey) {
    const Diagnostic d = parse_error("{\"a\": 1,\n \"a\": 2}");
    EXPECT_EQ(d.line, 2);
    EXPECT_EQ(d.column, 2);
}

// json::write is read back by json::parse to the same values (the viewer's "save scene").
TEST(JsonWrite, RoundTrip) {
    const std::string text = R"({"a": [1, 2.5, -3e-7, 0.1], "b": {"c": "q\"uo\\te\n", "d": [], "e": {}},
                                 "f": [true, false, null], "g": [[1, 2], {"h": 1e300}]})";
    const json::Value v = json::parse(text, "t.json");
    const std::string written = json::write(v);
    const json::Value w = json::parse(written, "w.json");
    EXPECT_EQ(json::write(w), written); // a fixed point
    ASSERT_TRUE(w.find("a") && w.find("a")->items.size() == 4);
    EXPECT_EQ(w.find("a")->items[2].number, -3e-7); // shortest form, same double
    EXPECT_EQ(w.find("a")->items[3].number, 0.1);
    EXPECT_EQ(w.find("b")->find("c")->string, "q\"uo\\te\n");
    EXPECT_TRUE(w.find("b")->find("d")->is_array() && w.find("b")->find("d")->items.empty());
    EXPECT_EQ(w.find("f")->items[2].type, json::Value::Type::null);
    EXPECT_EQ(w.find("g")->items[1].find("h")->number, 1e300);
}

// printable(): what every message of the CLI passes names through (docs/cli.md#messages-and-exit-codes).
TEST(Printable, EscapesControlBytesKeepsText) {
    EXPECT_EQ(shade::printable("plain name 1.5"), "plain name 1.5");
    EXPECT_EQ(shade::printable("a\x1b[2Jb"), "a\\x1b[2Jb"); // C0: ESC
    EXPECT_EQ(shade::printable(std::string("x\0y\ty\n\x7f", 7)), "x\\x00y\\x09y\\x0a\\x7f");
    EXPECT_EQ(shade::printable("\xc2\x9b"
                               "31m"),
              "\\xc2\\x9b31m");                                                          // C1 CSI in UTF-8
    EXPECT_EQ(shade::printable("bad\xff\xfe"), "bad\\xff\\xfe");                         // not UTF-8
    EXPECT_EQ(shade::printable("\xc0\xaf"), "\\xc0\\xaf");                               // overlong '/'
    EXPECT_EQ(shade::printable("caf\xc3\xa9 \xe6\x97\xa5"), "caf\xc3\xa9 \xe6\x97\xa5"); // kept
    EXPECT_EQ(shade::printable("\xe6\x97"), "\\xe6\\x97");                               // truncated sequence
}
