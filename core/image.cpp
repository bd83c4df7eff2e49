#include "core/image.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "core/output_file.h"
#include "core/photometry.h"

namespace radsim {

std::string pfm_data(const Image& img) {
    std::string data =
        "PF\n" + std::to_string(img.width) + " " + std::to_string(img.height) + "\n-1.0\n";
    size_t header = data.size();
    data.resize(header + size_t(img.width) * img.height * 12);
    char* out = &data[header];
    for (int y = img.height - 1; y >= 0; --y)
        for (int x = 0; x < img.width; ++x) {
            float v[3] = {float(img.at(x, y).r), float(img.at(x, y).g), float(img.at(x, y).b)};
            std::memcpy(out, v, 12);
            out += 12;
        }
    return data;
}

void write_pfm(const std::string& path, const Image& img) {
    write_file_atomic(path, pfm_data(img));
}

Image read_pfm(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string magic;
    int w = 0, h = 0;
    double scale = 0;
    in >> magic >> w >> h >> scale;
    in.get();
    if (!in || magic != "PF" || w <= 0 || h <= 0 || scale >= 0)
        throw std::runtime_error(path + ": not a PFM file");
    Image img(w, h);
    for (int y = h - 1; y >= 0; --y)
        for (int x = 0; x < w; ++x) {
            float v[3];
            in.read(reinterpret_cast<char*>(v), 12);
            img.at(x, y) = Rgb(v[0], v[1], v[2]);
        }
    if (!in) throw std::runtime_error(path + ": truncated PFM file");
    return img;
}

double srgb_encode(double c) {
    c = std::clamp(c, 0.0, 1.0);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

std::vector<uint8_t> tone_map(const Image& img, double exposure_ev, double key_cd_m2) {
    // Log-average luminance (Reinhard Eq. 1), key 0.18.
    double sum = 0, lmax = 0;
    size_t n = img.pixels.size();
    for (const Rgb& p : img.pixels) {
        double l = std::max(0.0, luminance_y(p));
        sum += std::log(1e-6 + l);
        lmax = std::max(lmax, l);
    }
    const bool fixed = key_cd_m2 > 0;
    double lavg = fixed ? key_cd_m2 / kLuminousEfficacy : n ? std::exp(sum / double(n)) : 1.0;
    double scale = 0.18 / std::max(lavg, 1e-9) * std::pow(2.0, exposure_ev);
    double lwhite = fixed ? HUGE_VAL : std::max(1e-9, lmax * scale);
    std::vector<uint8_t> out(n * 3);
    for (size_t i = 0; i < n; ++i) {
        const Rgb& p = img.pixels[i];
        double l = std::max(0.0, luminance_y(p)) * scale;
        // Reinhard Eq. 4: L (1 + L/Lwhite²) / (1 + L), applied to luminance, colour kept.
        double ld = l * (1 + l / (lwhite * lwhite)) / (1 + l);
        double k = l > 0 ? ld / l * scale : 0;
        for (int c = 0; c < 3; ++c)
            out[3 * i + c] = uint8_t(std::lround(255 * srgb_encode(p[c] * k)));
    }
    return out;
}

std::vector<uint8_t> false_colour(const std::vector<double>& values, int width, int height,
                                  double lo, double hi, bool log_scale) {
    // Ramp stops: dark blue, cyan, green, yellow, red.
    static const double stops[5][3] = {
        {0.05, 0.05, 0.5}, {0.0, 0.7, 0.9}, {0.1, 0.75, 0.2}, {0.95, 0.9, 0.1}, {0.85, 0.1, 0.1}};
    std::vector<uint8_t> out(size_t(width) * height * 3);
    for (size_t i = 0; i < out.size() / 3 && i < values.size(); ++i) {
        double v = values[i], t;
        if (log_scale)
            t = (std::log10(std::max(v, lo)) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
        else
            t = (v - lo) / (hi - lo);
        t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) * 4 : 0;
        int k = std::min(3, int(t));
        double f = t - k;
        for (int c = 0; c < 3; ++c)
            out[3 * i + c] =
                uint8_t(std::lround(255 * ((1 - f) * stops[k][c] + f * stops[k + 1][c])));
    }
    return out;
}

}  // namespace radsim
