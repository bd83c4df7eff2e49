// A 5x7 bitmap font for the few characters that image legends need (digits,
// exponent notation and unit names), so legends need no font library.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace radsim {

// Draws `text` into an RGB8 image (row 0 at the top) with its top-left corner
// at (x, y), each font pixel `scale` image pixels; unknown characters are blank.
void draw_text(std::vector<uint8_t>& rgb, int width, int height, int x, int y,
               const std::string& text, int scale, const uint8_t colour[3]);
int text_width(const std::string& text, int scale);

}  // namespace radsim
