// Contact sheets and text for `shade grid` (see sheet.h).
#include "sheet.h"

#include <filesystem>
#include <fstream>
#include <iterator>

#include <stb/stb_truetype.h>

#include "shade/error.h"

namespace shade::app {

struct Font::Impl {
    std::vector<unsigned char> data;
    stbtt_fontinfo info;
};

Font::Font(const std::string& path) : m_impl(new Impl) {
    std::ifstream in(path, std::ios::binary);
    m_impl->data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (m_impl->data.empty() || !stbtt_InitFont(&m_impl->info, m_impl->data.data(), 0)) {
        delete m_impl;
        throw IoError(path + ": cannot read the font (install fonts-dejavu-core)");
    }
}
Font::~Font() { delete m_impl; }

int Font::width(const std::string& text, float size) const {
    const float scale = stbtt_ScaleForPixelHeight(&m_impl->info, size);
    int w = 0;
    for (unsigned char c : text) {
        int advance, lsb;
        stbtt_GetCodepointHMetrics(&m_impl->info, c, &advance, &lsb);
        w += static_cast<int>(advance * scale);
    }
    return w;
}

void Font::draw(DisplayImage& img, int x, int y, const std::string& text, float size, Rgb color) const {
    const float scale = stbtt_ScaleForPixelHeight(&m_impl->info, size);
    float pen = static_cast<float>(x);
    for (unsigned char c : text) {
        int advance, lsb, x0, y0, x1, y1;
        stbtt_GetCodepointHMetrics(&m_impl->info, c, &advance, &lsb);
        stbtt_GetCodepointBitmapBox(&m_impl->info, c, scale, scale, &x0, &y0, &x1, &y1);
        const int gw = x1 - x0, gh = y1 - y0;
        if (gw > 0 && gh > 0) {
            std::vector<unsigned char> glyph(static_cast<std::size_t>(gw) * gh);
            stbtt_MakeCodepointBitmap(&m_impl->info, glyph.data(), gw, gh, gw, scale, scale, c);
            const int ox = static_cast<int>(pen) + x0, oy = y + y0;
            for (int j = 0; j < gh; ++j)
                for (int i = 0; i < gw; ++i) {
                    const int px = ox + i, py = oy + j;
                    if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
                    const float a = glyph[static_cast<std::size_t>(j) * gw + i] / 255.0f;
                    float* v = &img.values[(static_cast<std::size_t>(py) * img.width + px) * img.channels()];
                    for (int k = 0; k < 3; ++k) v[k] = v[k] * (1 - a) + color[k] * a;
                }
        }
        pen += static_cast<float>(advance) * scale;
    }
}

std::string default_font_path() {
    for (const char* p : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf",
                          "/usr/share/fonts/dejavu/DejaVuSans.ttf"})
        if (std::filesystem::exists(p)) return p;
    return "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
}

namespace {
constexpr int kPad = 8;
// The sheet's layout for cells `cell_width` wide: the label's font size and the heights of a
// cell's label and of the title line (0 without a title), in pixels.
struct Layout {
    float label_size;
    int label_h, title_h;
};
Layout layout(int cell_width, bool title) {
    const float ls = std::clamp(static_cast<float>(cell_width) / 16.0f, 12.0f, 22.0f);
    return {ls, static_cast<int>(ls * 1.6f), title ? static_cast<int>(ls * 2.2f) : 0};
}
} // namespace

std::pair<int, int> sheet_size(std::size_t count, int columns, int cw, int ch, bool title) {
    const long long rows = (static_cast<long long>(count) + columns - 1) / columns;
    const Layout l = layout(cw, title);
    const long long w = kPad + static_cast<long long>(columns) * (cw + kPad),
                    h = kPad + l.title_h + rows * (ch + static_cast<long long>(l.label_h) + kPad);
    constexpr long long kMax = 1 << 30;
    return {static_cast<int>(std::min(w, kMax)), static_cast<int>(std::min(h, kMax))};
}

DisplayImage contact_sheet(const std::vector<SheetCell>& cells, int columns, const std::string& title,
                           const Font& font) {
    const int cw = cells.empty() ? 0 : cells[0].image.width, ch = cells.empty() ? 0 : cells[0].image.height;
    const auto [label_size, label_h, title_h] = layout(cw, !title.empty());
    const int pad = kPad;
    DisplayImage sheet;
    std::tie(sheet.width, sheet.height) = sheet_size(cells.size(), columns, cw, ch, !title.empty());
    sheet.values.assign(static_cast<std::size_t>(sheet.width) * sheet.height * 3, 0.12f);
    if (!title.empty())
        font.draw(sheet, pad, pad + static_cast<int>(label_size * 1.3f), title, label_size * 1.2f,
                  {0.95f, 0.95f, 0.95f});
    for (std::size_t i = 0; i < cells.size(); ++i) {
        const int col = static_cast<int>(i) % columns, row = static_cast<int>(i) / columns;
        const int x0 = pad + col * (cw + pad), y0 = pad + title_h + row * (ch + label_h + pad);
        const DisplayImage& c = cells[i].image;
        for (int y = 0; y < ch; ++y)
            for (int x = 0; x < cw; ++x)
                for (int k = 0; k < 3; ++k)
                    sheet.values[(static_cast<std::size_t>(y0 + y) * sheet.width + x0 + x) * 3 + k] =
                        c.values[(static_cast<std::size_t>(y) * cw + x) * c.channels() + k];
        font.draw(sheet, x0 + 2, y0 + ch + static_cast<int>(label_size * 1.15f), cells[i].label, label_size,
                  {0.9f, 0.9f, 0.9f});
    }
    return sheet;
}

} // namespace shade::app
