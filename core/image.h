// Linear HDR images, PFM output and display tone mapping.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec.h"

namespace radsim {

struct Image {
    int width = 0, height = 0;
    std::vector<Rgb> pixels;  // row 0 is the top row
    Image() = default;
    Image(int w, int h) : width(w), height(h), pixels(size_t(w) * h) {}
    Rgb& at(int x, int y) { return pixels[size_t(y) * width + x]; }
    const Rgb& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
};

// Portable float map, little-endian, bottom-to-top rows (as the format says).
std::string pfm_data(const Image& img);
void write_pfm(const std::string& path, const Image& img);
Image read_pfm(const std::string& path);

// OpenEXR (core/exr_image.cpp, the only file with OpenEXR's headers): 32-bit
// float R, G, B channels, ZIP-compressed, row 0 at the top, as the bytes of
// the file. read_exr throws InputError naming the file when it cannot read it.
std::string exr_data(const Image& img);
Image read_exr(const std::string& path);

// Display mapping: exposure so that the log-average luminance maps to middle
// grey (Reinhard et al. 2002, "Photographic Tone Reproduction", Eq. 1-3), the
// global operator L/(1+L) with white point, then the sRGB transfer curve.
// exposure_ev shifts the key by powers of two. With key_cd_m2 > 0 the mapping
// is fixed instead of the image's own: that luminance (cd/m²) is middle grey
// and no white point is taken from the image (Reinhard Eq. 3, L/(1+L)), so
// that two images (design variants) show the same luminance alike.
std::vector<uint8_t> tone_map(const Image& img, double exposure_ev = 0.0, double key_cd_m2 = 0.0);
double srgb_encode(double linear);

// False colour for a scalar map (e.g. luminance in cd/m²): a perceptual
// blue-green-yellow-red ramp from lo to hi (log scale when log_scale).
std::vector<uint8_t> false_colour(const std::vector<double>& values, int width, int height,
                                  double lo, double hi, bool log_scale);

}  // namespace radsim
