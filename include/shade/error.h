// Diagnostics: what the library reports about bad input. A `Diagnostic` names the file, the
// 1-based line and column (0 when unknown) and what was expected; loaders collect every
// diagnostic of a file and then throw one `InputError` holding them all. The library never
// prints or exits; the CLI prints one line per diagnostic (docs/cli.md, exit codes).
#pragma once

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace shade {

/// One problem found in an input, at a position.
struct Diagnostic {
    std::string file;    ///< path as given by the caller; empty for in-memory input
    int line = 0;        ///< 1-based; 0 when the problem has no single position
    int column = 0;      ///< 1-based; 0 when unknown
    std::string message; ///< what is wrong and what was expected

    /// "file:line:col: message" (the parts that are known).
    std::string to_string() const;
};

/// Thrown by loaders and validation: every diagnostic of the input, at least one.
class InputError : public std::runtime_error {
  public:
    explicit InputError(std::vector<Diagnostic> diagnostics);
    explicit InputError(Diagnostic d) : InputError(std::vector<Diagnostic>{std::move(d)}) {}
    const std::vector<Diagnostic>& diagnostics() const { return m_diagnostics; }

  private:
    std::vector<Diagnostic> m_diagnostics;
};

/// Thrown for failures that are not the input's fault (a file that cannot be written...).
class IoError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// Levenshtein edit distance, used for "did you mean" suggestions.
int edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word` if it is close enough to be a likely typo, else "".
std::string closest_match(std::string_view word, const std::vector<std::string_view>& candidates);

/// " (did you mean 'x'?)" when a close candidate exists, else "".
std::string did_you_mean(std::string_view word, const std::vector<std::string_view>& candidates);

/// A table's names as a message lists them: "a, b or c" (`last` joins the last two).
std::string choice_list(std::span<const std::string_view> names, std::string_view last = "or");

/// `text` safe to show on a terminal: control bytes (below 0x20, 0x7f, C1 controls, and bytes of
/// invalid UTF-8) become `\xNN`, so a name read from a file cannot move the cursor, clear the
/// screen or change the terminal's title. Valid UTF-8 beyond ASCII is kept.
std::string printable(std::string_view text);

} // namespace shade
