// Small file helpers every loader shares: reading a whole file, checking that one exists, and
// the lowercased extension that picks a format.
#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "shade/io.h"

namespace shade {

std::string lower_extension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

void require_file(const std::filesystem::path& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw InputError(Diagnostic{path.string(), 0, 0, "is a directory, expected a file"});
    if (!std::filesystem::is_regular_file(path, ec))
        throw InputError(Diagnostic{path.string(), 0, 0, "cannot open file (does it exist and is it readable?)"});
}

std::string read_text_file(const std::filesystem::path& path) {
    require_file(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(Diagnostic{path.string(), 0, 0, "cannot open file (does it exist and is it readable?)"});
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw InputError(Diagnostic{path.string(), 0, 0, "read error"});
    return s.str();
}

} // namespace shade
