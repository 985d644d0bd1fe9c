// Contact sheets for `shade grid`: display images laid out in a labelled grid, with text drawn
// from a TrueType font of a Debian package (fonts-dejavu-core) by stb_truetype.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "shade/image.h"

namespace shade::app {

/// A font loaded from a .ttf file; throws IoError when it cannot be read.
class Font {
  public:
    explicit Font(const std::string& path);
    ~Font();
    Font(const Font&) = delete;
    Font& operator=(const Font&) = delete;
    /// Draw `text` (UTF-8, Latin-1 range) with its baseline at (x, y), `size` pixels tall.
    void draw(DisplayImage& img, int x, int y, const std::string& text, float size, Rgb color) const;
    /// Width in pixels of `text` at `size`.
    int width(const std::string& text, float size) const;

  private:
    struct Impl;
    Impl* m_impl;
};

/// The default label font (DejaVu Sans), found in the usual Debian locations.
std::string default_font_path();

/// One cell of a sheet.
struct SheetCell {
    DisplayImage image; ///< RGB, all cells the same size
    std::string label;
};

/// The size in pixels (width, height) of a sheet of `count` cells of `cell_width` x
/// `cell_height` in `columns` columns, with a title line when `title`.
std::pair<int, int> sheet_size(std::size_t count, int columns, int cell_width, int cell_height, bool title);

/// Lay out `cells` in `columns` columns with each label under its image and `title` on top.
DisplayImage contact_sheet(const std::vector<SheetCell>& cells, int columns, const std::string& title,
                           const Font& font);

} // namespace shade::app
