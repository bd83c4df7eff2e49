// The EULUMDAT reader (core/ldt_reader.cpp): the symmetries' planes, the
// conversion to candela, the opening, and one-line "file:LINE" errors for
// malformed files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/photometric_reader.h"
#include "test_util.h"

namespace radsim {
namespace {

// A valid EULUMDAT file made line by line, Mc planes equally spaced over
// [0, 360), the stored planes as the format's Mc1..Mc2 table says.
struct Ldt {
    int isym = 4;
    int mc = 12;
    std::vector<double> gamma = {0, 45, 90, 135, 180};
    int lamps = 2;
    double flux = 2400;  // the set's total, lm
    double factor = 1.5;
    double area_length = 600, area_width = 200;
    double heights[4] = {10, 20, 30, 40};
    std::function<double(double, int)> custom;  // replaces value() when set

    // cd/klm at the file's C angle and gamma index: distinct on every plane
    // but the poles, which are one value on all planes, as in a real file.
    double value(double c, int g) const {
        if (custom) return custom(c, g);
        if (g == 0) return 400;
        if (g + 1 == int(gamma.size())) return 2;
        return 100 + c + 1000 * g;
    }

    std::vector<int> stored() const {
        std::vector<int> k;
        if (isym == 0)
            for (int i = 0; i < mc; ++i) k.push_back(i);
        if (isym == 1) k.push_back(0);
        if (isym == 2)
            for (int i = 0; i <= mc / 2; ++i) k.push_back(i);
        if (isym == 3)
            for (int i = 0; i <= mc / 2; ++i) k.push_back((3 * mc / 4 + i) % mc);
        if (isym == 4)
            for (int i = 0; i <= mc / 4; ++i) k.push_back(i);
        return k;
    }
    double c_angle(int k) const { return 360.0 * k / mc; }

    std::vector<std::string> lines() const {
        auto num = [](double v) {
            char b[32];
            std::snprintf(b, sizeof b, "%.10g", v);
            return std::string(b);
        };
        std::vector<std::string> l = {"radsim test",
                                      "1",
                                      std::to_string(isym),
                                      std::to_string(mc),
                                      num(360.0 / mc),
                                      std::to_string(gamma.size()),
                                      "45",
                                      "report",
                                      "luminaire",
                                      "number",
                                      "test.ldt",
                                      "date",
                                      "620",
                                      "220",
                                      "60",
                                      num(area_length),
                                      num(area_width)};
        for (double h : heights) l.push_back(num(h));
        for (const char* s : {"60", "80"}) l.push_back(s);
        l.push_back(num(factor));
        l.push_back("0");
        for (const std::string& s :
             {std::string("1"), std::to_string(lamps), std::string("LED"), num(flux),
              std::string("3000K"), std::string("1A"), std::string("20")})
            l.push_back(s);
        for (int i = 0; i < 10; ++i) l.push_back("0.5");
        for (int k = 0; k < mc; ++k) l.push_back(num(c_angle(k)));
        for (double g : gamma) l.push_back(num(g));
        for (int k : stored())
            for (size_t g = 0; g < gamma.size(); ++g) l.push_back(num(value(c_angle(k), int(g))));
        return l;
    }
    std::string text(const char* eol = "\n") const { return join(lines(), eol); }
    static std::string join(const std::vector<std::string>& l, const char* eol = "\n") {
        std::string t;
        for (const auto& s : l) t += s + eol;
        return t;
    }
};

// Candela at row `row`, gamma index g.
double cd(const PhotometricWeb& w, size_t row, size_t g) {
    return w.candela.at(row * w.vertical.size() + g);
}

TEST(LdtReader, RotationallySymmetricFileIsOnePlaneInCandela) {
    PhotometricWeb w = read_ldt(test::source_path("tests/data/photometry/rotational.ldt"));
    EXPECT_EQ(w.type, PhotometricType::C);
    ASSERT_EQ(w.horizontal, std::vector<double>{0});
    ASSERT_EQ(w.vertical.size(), 19u);
    for (size_t g = 0; g < 19; ++g) EXPECT_EQ(w.vertical[g], 10.0 * double(g));
    // cd/klm x 5.2 klm (the set's total flux, not per lamp) x 1.25
    const double cdklm[19] = {320, 318, 310, 296, 275, 248, 214, 172, 121, 60,
                              12,  4,   2,   1,   0.5, 0.2, 0.1, 0,   0};
    ASSERT_EQ(w.candela.size(), 19u);
    for (size_t g = 0; g < 19; ++g) EXPECT_NEAR(cd(w, 0, g), cdklm[g] * 6.5, 1e-9) << g;
    EXPECT_EQ(w.lamp_lumens, 5200);
    EXPECT_NE(w.source.find("rotational.ldt"), std::string::npos);
}

// Each symmetry: its horizontal range, the number of planes, and every
// plane's values in its own row (distinct per plane, so a shuffle shows).
class LdtSymmetry : public testing::TestWithParam<int> {};

TEST_P(LdtSymmetry, PlanesLandOnTheContractsRange) {
    Ldt f;
    f.isym = GetParam();
    PhotometricWeb w = read_ldt_text(f.text(), "sym.ldt");
    std::vector<double> h;
    switch (f.isym) {
        case 0:
            for (int k = 0; k <= 12; ++k) h.push_back(30.0 * k);
            break;
        case 1:
            h = {0};
            break;
        case 2:
            for (int k = 0; k <= 6; ++k) h.push_back(30.0 * k);
            break;
        case 3:
            for (int k = 0; k <= 6; ++k) h.push_back(90 + 30.0 * k);
            break;
        case 4:
            for (int k = 0; k <= 3; ++k) h.push_back(30.0 * k);
            break;
    }
    ASSERT_EQ(w.horizontal, h);
    ASSERT_EQ(w.vertical, f.gamma);
    ASSERT_EQ(w.candela.size(), h.size() * f.gamma.size());
    const double scale = 2.4 * 1.5;
    for (size_t r = 0; r < h.size(); ++r) {
        // The file's plane for this row: Isym 3 mirrors C -> 180 - C; 360 is C0.
        double c = f.isym == 3 ? std::fmod(540 - h[r], 360) : std::fmod(h[r], 360);
        for (size_t g = 0; g < f.gamma.size(); ++g)
            EXPECT_NEAR(cd(w, r, g), f.value(c, int(g)) * scale, 1e-9)
                << "Isym " << f.isym << ", row " << r << " (C" << h[r] << "), gamma " << f.gamma[g];
    }
}

// Through the web's own symmetry (PhotometricWeb::intensity_at): every C
// plane of the file, stored or mirrored, has the value of the stored plane
// that the symmetry makes it equal to.
TEST_P(LdtSymmetry, EveryCPlaneComesBackThroughTheWebsSymmetry) {
    Ldt f;
    f.isym = GetParam();
    PhotometricWeb w = read_ldt_text(f.text(), "sym.ldt");
    for (int k = 0; k < f.mc; ++k) {
        const double c = f.c_angle(k);
        double from = c;  // the stored plane equal to C by symmetry
        if (f.isym == 1) from = 0;
        if (f.isym == 2 && c > 180) from = 360 - c;
        if (f.isym == 3 && c > 90 && c < 270) from = std::fmod(540 - c, 360);
        if (f.isym == 4) {
            from = c > 180 ? 360 - c : c;
            if (from > 90) from = 180 - from;
        }
        for (size_t g = 0; g < f.gamma.size(); ++g)
            EXPECT_NEAR(w.intensity_at(c, f.gamma[g]), f.value(from, int(g)) * 2.4 * 1.5, 1e-9)
                << "Isym " << f.isym << ", C" << c << ", gamma " << f.gamma[g];
    }
}

INSTANTIATE_TEST_SUITE_P(Isym, LdtSymmetry, testing::Range(0, 5));

TEST(LdtReader, OpeningInMetresFromTheLuminousArea) {
    Ldt f;
    PhotometricWeb w = read_ldt_text(f.text(), "box.ldt");
    EXPECT_FALSE(w.round);
    EXPECT_DOUBLE_EQ(w.length, 0.6);    // along x, C0
    EXPECT_DOUBLE_EQ(w.width, 0.2);     // along y, C90
    EXPECT_DOUBLE_EQ(w.height, 0.025);  // the mean of the four heights

    f.area_length = 150;
    f.area_width = 0;  // round: the length is the diameter
    w = read_ldt_text(f.text(), "round.ldt");
    EXPECT_TRUE(w.round);
    EXPECT_DOUBLE_EQ(w.length, 0.15);
    EXPECT_DOUBLE_EQ(w.width, 0.15);
}

TEST(LdtReader, CommaDecimalsAndCrlf) {
    PhotometricWeb w = read_ldt(test::source_path("tests/data/photometry/comma-crlf.ldt"));
    ASSERT_EQ(w.horizontal, (std::vector<double>{0, 90, 180}));
    ASSERT_EQ(w.vertical, (std::vector<double>{0, 30, 60, 90, 120, 150, 180}));
    EXPECT_NEAR(cd(w, 0, 1), 240.25, 1e-12);  // 1 lamp, 1000 lm, factor 1,0
    EXPECT_NEAR(cd(w, 1, 3), 100, 1e-12);
    EXPECT_NEAR(cd(w, 2, 5), 2.5, 1e-12);
    EXPECT_TRUE(w.round);
    EXPECT_DOUBLE_EQ(w.length, 0.15);
    EXPECT_DOUBLE_EQ(w.height, 0.0025);
    EXPECT_EQ(w.lamp_lumens, 1000);
}

TEST(LdtReader, LineEndsLfCrlfAndCrAreTheSame) {
    Ldt f;
    std::vector<double> lf = read_ldt_text(f.text("\n"), "a.ldt").candela;
    EXPECT_EQ(read_ldt_text(f.text("\r\n"), "a.ldt").candela, lf);
    EXPECT_EQ(read_ldt_text(f.text("\r"), "a.ldt").candela, lf);
    std::string no_last_eol = f.text();
    no_last_eol.pop_back();
    EXPECT_EQ(read_ldt_text(no_last_eol, "a.ldt").candela, lf);
}

TEST(LdtReader, LinesAfterTheIntensitiesAreIgnored) {
    Ldt f;
    std::vector<double> plain = read_ldt_text(f.text(), "a.ldt").candela;
    EXPECT_EQ(read_ldt_text(f.text() + "\nsome trailer\n1 2 3\n", "a.ldt").candela, plain);
}

TEST(LdtReader, AbsolutePhotometryHasNoLampLumens) {
    Ldt f;
    f.lamps = -1;  // the flux is the luminaire's own
    PhotometricWeb w = read_ldt_text(f.text(), "abs.ldt");
    EXPECT_EQ(w.lamp_lumens, 0);
    EXPECT_NEAR(cd(w, 0, 0), 400 * 2.4 * 1.5, 1e-9);
    f.lamps = 3;
    EXPECT_EQ(read_ldt_text(f.text(), "rel.ldt").lamp_lumens, 2400);
}

// Each variant is one fault in the valid file of `Ldt` (Isym 4, Mc 12, Ng 5,
// one lamp set): line 26 is n, 27-32 the lamp set, 33-42 the direct ratios,
// 43-54 the C angles, 55-59 the gamma angles, 60-79 the intensities.
struct Malformed {
    const char* name;
    std::function<std::string()> text;
    int line;              // the line the message must name
    const char* must_say;  // a piece of the message
};

std::string with_line(int n, const std::string& s) {
    std::vector<std::string> l = Ldt().lines();
    l.at(size_t(n - 1)) = s;
    return Ldt::join(l);
}
std::string first_lines(int n) {
    std::vector<std::string> l = Ldt().lines();
    l.resize(size_t(n));
    return Ldt::join(l);
}
std::string inserted_after(int n, const std::string& s) {
    std::vector<std::string> l = Ldt().lines();
    l.insert(l.begin() + n, s);
    return Ldt::join(l);
}
Malformed set_line(const char* name, int n, const char* s, const char* must_say) {
    return {name, [=] { return with_line(n, s); }, n, must_say};
}

const std::vector<Malformed>& malformed() {
    static const std::vector<Malformed> m = {
        {"empty file", [] { return std::string(); }, 1, "empty"},
        {"ends after Isym", [] { return first_lines(3); }, 4, "ends before"},
        {"ends before the lamp sets", [] { return first_lines(26); }, 27, "ends before"},
        {"ends within the C angles", [] { return first_lines(45); }, 46, "ends before"},
        {"ends within the intensities", [] { return first_lines(70); }, 71, "ends before"},
        set_line("Isym 5", 3, "5", "Isym"),
        set_line("Isym is text", 3, "four", "not a number"),
        set_line("Isym 2.5", 3, "2.5", "whole number"),
        set_line("Mc 0", 4, "0", "Mc"),
        set_line("Mc huge", 4, "100000000", "Mc"),
        set_line("Mc not a multiple of 4 for Isym 4", 4, "10", "multiple of 4"),
        set_line("Ng 0", 6, "0", "Ng"),
        set_line("empty line for Dg", 7, "", "empty"),
        set_line("two numbers on one line", 22, "60 70", "not a number"),
        set_line("conversion factor is text", 24, "one", "not a number"),
        set_line("conversion factor 0", 24, "0", "conversion factor"),
        set_line("21 lamp sets", 26, "21", "lamp sets"),
        set_line("no lamps", 27, "0", "number of lamps"),
        set_line("no lamp flux", 29, "0", "flux"),
        set_line("first C angle not 0", 43, "5", "not 0"),
        set_line("C angles descend", 45, "20", "ascend"),
        set_line("C90 missing for Isym 4", 46, "95", "C90"),
        set_line("C angle 360", 54, "360", "outside"),
        set_line("gamma angles descend", 57, "30", "ascend"),
        set_line("gamma 190", 59, "190", "outside"),
        set_line("negative intensity", 65, "-1", "negative"),
        set_line("NaN intensity", 66, "nan", "not a number"),
        set_line("infinite intensity", 61, "inf", "not a number"),
        set_line("hexadecimal intensity", 62, "0x10", "not a number"),
        set_line("intensity overflows a double", 63, "1e999", "out of range"),
        set_line("absurd intensity", 64, "1e300", "more than"),
        set_line("two decimal commas", 67, "1,2,3", "not a number"),
        {"garbage line within the intensities", [] { return inserted_after(62, "junk"); }, 63,
         "not a number"},
    };
    return m;
}

TEST(LdtReader, MalformedFilesAreOneLineErrorsWithTheirLine) {
    ASSERT_GE(malformed().size(), 12u);
    // The base file itself is valid, so each variant's error is its own fault.
    EXPECT_NO_THROW(read_ldt_text(Ldt().text(), "base.ldt"));
    for (const Malformed& m : malformed()) {
        SCOPED_TRACE(m.name);
        const std::string path = "dir/bad.ldt";
        try {
            read_ldt_text(m.text(), path);
            ADD_FAILURE() << "accepted";
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_EQ(msg.rfind(path + ":" + std::to_string(m.line) + ": ", 0), 0u) << msg;
            EXPECT_NE(msg.find(m.must_say), std::string::npos) << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        }
    }
}

TEST(LdtReader, MissingFileAndDirectoryAreInputErrors) {
    const std::string missing = test::source_path("tests/data/photometry/no-such-file.ldt");
    try {
        read_ldt(missing);
        ADD_FAILURE() << "accepted a missing file";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(missing + ": ", 0), 0u) << e.what();
    }
    const std::string dir = test::source_path("tests/data/photometry");
    try {
        read_ldt(dir);
        ADD_FAILURE() << "accepted a directory";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(dir + ": ", 0), 0u) << e.what();
    }
}

// Needs PhotometricWeb::flux() (core/photometric_web.cpp): the integral of a
// constant intensity over the sphere is 4 pi I, exactly for the bilinear web.
TEST(LdtReader, ConstantRotationalFileHasFluxFourPiI) {
    Ldt f;
    f.isym = 1;
    f.mc = 1;
    f.gamma = {0, 15, 30, 60, 90, 120, 150, 165, 180};
    f.custom = [](double, int) { return 250.0; };
    PhotometricWeb w = read_ldt_text(f.text(), "flat.ldt");
    const double intensity = 250 * 2.4 * 1.5;
    EXPECT_NEAR(w.flux(), 4 * M_PI * intensity, 1e-9 * 4 * M_PI * intensity);
}

}  // namespace
}  // namespace radsim
