// EULUMDAT (.ldt) into a PhotometricWeb.
//
// The format is Stockmar's EULUMDAT (Light Consult, Berlin, 1990) as the
// public descriptions give it, the DIALux evo knowledge-base article
// "EULUMDAT format" and AGi32's "EULUMDAT file format" (whose table of the
// stored planes, Mc1..Mc2, open readers quote alike): one field per line, in a
// fixed order; the line numbers below are theirs.
//    1      company identification           text
//    2      Ityp, type indicator             0..3 (not needed here)
//    3      Isym, symmetry indicator         0..4
//    4      Mc, number of C planes in [0, 360)
//    5      Dc, distance between C planes    degrees, 0 if unequal
//    6      Ng, intensities per C plane
//    7      Dg, distance between gamma angles
//    8-12   report, luminaire name and number, file name, date/user   text
//    13-15  luminaire length (or diameter), width (0: round), height  mm
//    16-17  luminous area length (or diameter), width (0: round)      mm
//    18-21  luminous area height at C0, C90, C180, C270               mm
//    22-25  DFF %, LORL %, conversion factor CFLI, tilt during measurement
//    26     n, number of standard lamp sets, then n times six lines:
//           number of lamps (negative: absolute photometry), lamp type,
//           total luminous flux of the set (lm; the luminaire's flux when
//           absolute), colour appearance, colour rendering, wattage
//    27     ten direct ratios (room indices 0.6 .. 5)
//    28     the Mc C angles; 29 the Ng gamma angles
//    30     intensities in cd/klm, Ng per C plane, for the planes Mc1..Mc2 of
//           line 28 that the symmetry needs (the descriptions' table):
//           Isym 0: all; 1: the first; 2: C0..C180; 3: C270 through C0 to
//           C90 (Mc1 = 3 Mc/4 + 1, Mc2 = Mc1 + Mc/2, wrapping); 4: C0..C90.
// Lines after the intensities are ignored. Numbers may use a decimal comma,
// as European files often do; lines may end in LF, CRLF or CR.
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/photometric_reader.h"

namespace radsim {

namespace {

// Bounds that keep a corrupt or fuzzed file from allocating gigabytes or
// overflowing: 0.5 degree C planes, 0.1 degree gamma steps, 20 lamp sets
// (the descriptions' maximum), and no luminaire brighter than 1e12 cd.
constexpr int kMaxPlanes = 721, kMaxGammas = 1801, kMaxLampSets = 20;
constexpr double kMaxCandela = 1e12, kMaxFactor = 1e6, kMaxSizeMm = 1e6;
// Lumens, watts, direct ratios: no bound of their own but this.
constexpr double kLarge = 1e9;

std::vector<std::string_view> split_lines(const std::string& text) {
    std::vector<std::string_view> lines;
    size_t start = 0;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '\n' && text[i] != '\r') continue;
        lines.emplace_back(text.data() + start, i - start);
        if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
        start = i + 1;
    }
    if (start < text.size()) lines.emplace_back(text.data() + start, text.size() - start);
    return lines;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

// A decimal number: sign, digits with at most one '.' or ',', exponent. No
// "nan", "inf" or hexadecimal, which strtod alone would take.
bool parse_decimal(std::string_view tok, double& out) {
    std::string s(tok);
    size_t i = 0, digits = 0;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i) ++digits;
    if (i < s.size() && (s[i] == '.' || s[i] == ',')) {
        s[i] = '.';
        for (++i; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i) ++digits;
    }
    if (digits == 0) return false;
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        size_t exp_digits = 0;
        if (++i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
        for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i) ++exp_digits;
        if (exp_digits == 0) return false;
    }
    if (i != s.size()) return false;
    out = std::strtod(s.c_str(), nullptr);  // the C locale: radsim never sets another
    return true;
}

std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

// A line's text for a message: printable, at most 40 characters.
std::string quote(std::string_view s) {
    std::string q = "'";
    for (size_t i = 0; i < s.size() && i < 40; ++i) q += (s[i] >= 0x20 && s[i] < 0x7f) ? s[i] : '?';
    return q + (s.size() > 40 ? "...'" : "'");
}

class LdtParser {
  public:
    LdtParser(const std::string& text, const std::string& path)
        : path_(path), lines_(split_lines(text)) {}

    PhotometricWeb parse();

  private:
    const std::string& path_;
    std::vector<std::string_view> lines_;
    size_t next_ = 0;  // index of the next line to read; its number is next_ + 1

    [[noreturn]] void fail(size_t line, const std::string& what) const {
        throw InputError(path_ + ":" + std::to_string(line) + ": " + what);
    }
    // The line just read, for messages about its value.
    size_t here() const { return next_; }

    std::string_view take(const std::string& what) {
        if (next_ >= lines_.size()) fail(next_ + 1, "the file ends before " + what);
        return lines_[next_++];
    }
    double number(const std::string& what) {
        std::string_view raw = take(what), tok = trim(raw);
        double v = 0;
        if (tok.empty()) fail(here(), what + " is missing: the line is empty");
        if (!parse_decimal(tok, v)) fail(here(), what + ": " + quote(tok) + " is not a number");
        if (!std::isfinite(v)) fail(here(), what + ": " + quote(tok) + " is out of range");
        return v;
    }
    double number(const std::string& what, double lo, double hi) {
        double v = number(what);
        if (!(v >= lo && v <= hi))
            fail(here(), what + " is " + fmt(v) + "; it must be " + fmt(lo) + " to " + fmt(hi));
        return v;
    }
    int integer(const std::string& what, int lo, int hi) {
        double v = number(what, lo, hi);
        if (v != std::floor(v)) fail(here(), what + " is " + fmt(v) + ", not a whole number");
        return int(v);
    }
    // `count` angles, strictly ascending, within [lo, hi] or [lo, hi).
    std::vector<double> angles(int count, const std::string& what, double lo, double hi,
                               bool hi_included);
};

std::vector<double> LdtParser::angles(int count, const std::string& what, double lo, double hi,
                                      bool hi_included) {
    std::vector<double> a;
    for (int k = 0; k < count; ++k) {
        const std::string name =
            what + " " + std::to_string(k + 1) + " of " + std::to_string(count);
        const double v = number(name);
        if (!(v >= lo && (hi_included ? v <= hi : v < hi)))
            fail(here(), name + " is " + fmt(v) + ", outside [" + fmt(lo) + ", " + fmt(hi) +
                             (hi_included ? "]" : ")"));
        if (!a.empty() && !(v > a.back()))
            fail(here(), name + " is " + fmt(v) + ", not above the one before (" + fmt(a.back()) +
                             "): the angles must ascend");
        a.push_back(v);
    }
    return a;
}

PhotometricWeb LdtParser::parse() {
    if (lines_.empty()) fail(1, "the file is empty, not an EULUMDAT file");
    take("the company identification");
    integer("the type indicator Ityp", 0, 3);
    const int isym = integer("the symmetry indicator Isym", 0, 4);
    const int mc = integer("the number of C planes Mc", 1, kMaxPlanes);
    const int need = isym == 2 ? 2 : (isym >= 3 ? 4 : 1);  // the planes C180, C90 and C270
    if (mc % need != 0)
        fail(here(), "the number of C planes Mc is " + std::to_string(mc) + "; symmetry Isym " +
                         std::to_string(isym) + " needs a multiple of " + std::to_string(need));
    number("the distance between C planes Dc", 0, 360);
    const int ng = integer("the number of intensities per C plane Ng", 2, kMaxGammas);
    number("the distance between gamma angles Dg", 0, 180);
    for (const char* what : {"the measurement report number", "the luminaire name",
                             "the luminaire number", "the file name", "the date and user"})
        take(what);

    // The luminaire's outline is not needed; its luminous area is the opening.
    for (const char* what : {"the luminaire length", "the luminaire width", "the luminaire height"})
        number(what + std::string(" (mm)"), 0, kMaxSizeMm);
    const double area_length = number("the luminous area length (mm)", 0, kMaxSizeMm);
    const double area_width = number("the luminous area width (mm)", 0, kMaxSizeMm);
    double height_sum = 0;
    for (const char* c : {"C0", "C90", "C180", "C270"})
        height_sum +=
            number(std::string("the luminous area height at ") + c + " (mm)", 0, kMaxSizeMm);
    number("the downward flux fraction DFF (%)", 0, 100);
    number("the light output ratio LORL (%)", 0, 100);
    const double factor = number("the conversion factor for luminous intensities", 0, kMaxFactor);
    if (factor == 0) fail(here(), "the conversion factor for luminous intensities is 0");
    number("the tilt during measurement (degrees)", -180, 180);

    // Lamp sets: the intensities are per 1000 lm of the first set's total flux.
    const int sets = integer("the number of lamp sets n", 1, kMaxLampSets);
    int lamps = 0;
    double flux = 0;
    for (int s = 1; s <= sets; ++s) {
        const std::string set = " of lamp set " + std::to_string(s);
        const int count = integer("the number of lamps" + set, -1000000, 1000000);
        if (count == 0) fail(here(), "the number of lamps" + set + " is 0");
        take("the lamp type" + set);
        const double f = number("the total luminous flux" + set + " (lm)", 0, kLarge);
        if (s == 1 && f == 0) fail(here(), "the total luminous flux of lamp set 1 is 0");
        take("the colour appearance" + set);
        take("the colour rendering" + set);
        number("the wattage" + set + " (W)", 0, kLarge);
        if (s == 1) {
            lamps = count;
            flux = f;
        }
    }
    for (int k = 1; k <= 10; ++k) number("direct ratio " + std::to_string(k) + " of 10", 0, kLarge);

    const size_t c_first_line = next_ + 1;
    const std::vector<double> c = angles(mc, "C angle", 0, 360, false);
    if (c[0] != 0) fail(c_first_line, "the first C angle is " + fmt(c[0]) + ", not 0");
    const std::vector<double> gamma = angles(ng, "gamma angle", 0, 180, true);

    // The planes the symmetry stores, as indices into `c`; the mirror planes
    // must be where Isym says.
    auto expect_c = [&](int k, double angle) {
        if (c[size_t(k)] != angle)
            fail(c_first_line + size_t(k), "C angle " + std::to_string(k + 1) + " of " +
                                               std::to_string(mc) + " is " + fmt(c[size_t(k)]) +
                                               "; symmetry Isym " + std::to_string(isym) +
                                               " needs C" + fmt(angle) + " there");
    };
    std::vector<int> stored;
    switch (isym) {
        case 0:
            for (int k = 0; k < mc; ++k) stored.push_back(k);
            break;
        case 1:
            stored.push_back(0);
            break;
        case 2:
            expect_c(mc / 2, 180);
            for (int k = 0; k <= mc / 2; ++k) stored.push_back(k);
            break;
        case 3:
            expect_c(mc / 4, 90);
            expect_c(3 * mc / 4, 270);
            for (int k = 0; k <= mc / 2; ++k) stored.push_back((3 * mc / 4 + k) % mc);
            break;
        default:
            expect_c(mc / 4, 90);
            for (int k = 0; k <= mc / 4; ++k) stored.push_back(k);
            break;
    }

    const double scale = flux / 1000 * factor;  // cd/klm to cd
    std::vector<std::vector<double>> rows;
    for (int k : stored) {
        std::vector<double> row;
        for (int g = 0; g < ng; ++g) {
            const std::string what =
                "the intensity at C" + fmt(c[size_t(k)]) + ", gamma " + fmt(gamma[size_t(g)]);
            const double v = number(what + " (cd/klm)");
            if (v < 0) fail(here(), what + " is negative (" + fmt(v) + " cd/klm)");
            const double cd = v * scale;
            if (!(cd <= kMaxCandela))
                fail(here(), what + " is " + fmt(v) + " cd/klm, " + fmt(cd) +
                                 " cd with the lamp flux and conversion factor: more than " +
                                 fmt(kMaxCandela) + " cd");
            row.push_back(cd);
        }
        rows.push_back(std::move(row));
    }

    PhotometricWeb web;
    web.type = PhotometricType::C;
    web.source = path_;
    web.vertical = gamma;
    switch (isym) {
        case 0:  // closed by a copy of C0 at C360
            web.horizontal.assign(c.begin(), c.end());
            web.horizontal.push_back(360);
            rows.push_back(rows.front());
            break;
        case 1:
            web.horizontal = {0};
            break;
        case 3:  // C270 .. C0 .. C90 mirrored by C -> 180 - C: C90 .. C180 .. C270
            for (int k : stored)
                web.horizontal.push_back(c[size_t(k)] >= 270 ? 540 - c[size_t(k)]
                                                             : 180 - c[size_t(k)]);
            std::reverse(web.horizontal.begin(), web.horizontal.end());
            std::reverse(rows.begin(), rows.end());
            break;
        default:
            for (int k : stored) web.horizontal.push_back(c[size_t(k)]);
            break;
    }
    for (const auto& row : rows) web.candela.insert(web.candela.end(), row.begin(), row.end());

    // Relative photometry is per the rated lamp flux; absolute (a negative
    // lamp count) has none.
    web.lamp_lumens = lamps > 0 ? flux : 0;
    web.round = area_width == 0;
    web.length = area_length / 1000;
    web.width = web.round ? web.length : area_width / 1000;
    web.height = height_sum / 4 / 1000;
    web.finish();
    return web;
}

}  // namespace

PhotometricWeb read_ldt_text(const std::string& text, const std::string& path) {
    return LdtParser(text, path).parse();
}

PhotometricWeb read_ldt(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
        throw InputError(path + ": is a directory, not an EULUMDAT file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the EULUMDAT file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(path + ": cannot read the EULUMDAT file");
    std::string text = ss.str();
    if (text.size() > (size_t(64) << 20))
        throw InputError(path + ": the EULUMDAT file is larger than 64 MiB");
    return read_ldt_text(text, path);
}

}  // namespace radsim
