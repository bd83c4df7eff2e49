// The IES LM-63 reader: every version's layout and multipliers, tilt data,
// and a one-line error naming the file and line for every malformed file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/photometric_reader.h"
#include "core/photometry.h"
#include "test_util.h"

using namespace radsim;

namespace {

// A downlight in LM-63-2002 form: 2 lamps of 1500 lm, multiplier 2, ballast
// 0.9, feet, a round opening of 0.5 ft; 3 vertical angles, 2 planes (0-180).
const char* kDownlight2002 =
    "IESNA:LM-63-2002\n"
    "[TEST] radsim test\n"
    "[MANUFAC] none\n"
    "TILT=NONE\n"
    "2 1500 2.0 3 2 1 1 -0.5 -0.5 0.25\n"
    "0.9 1 40\n"
    "0 45 90\n"
    "0 180\n"
    "100 80 10\n"
    "120, 90, 20\n";

std::string error_of(const std::string& text, const std::string& path = "lamp.ies") {
    try {
        read_ies_text(text, path);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
    const size_t k = s.find(from);
    EXPECT_NE(k, std::string::npos) << from;
    return k == std::string::npos ? s : s.replace(k, from.size(), to);
}

}  // namespace

TEST(IesReader, ReadsAn2002FileWithEveryMultiplier) {
    const PhotometricWeb w = read_ies_text(kDownlight2002, "lamp.ies");
    EXPECT_EQ(w.type, PhotometricType::C);
    EXPECT_EQ(w.vertical, (std::vector<double>{0, 45, 90}));
    EXPECT_EQ(w.horizontal, (std::vector<double>{0, 180}));
    ASSERT_EQ(w.candela.size(), 6u);
    // candela x multiplier 2 x ballast 0.9; the nadir values are the poles' mean.
    EXPECT_NEAR(w.candela[1], 80 * 1.8, 1e-12);
    EXPECT_NEAR(w.candela[5], 20 * 1.8, 1e-12);
    EXPECT_NEAR(w.candela[0], 110 * 1.8, 1e-12);
    EXPECT_NEAR(w.candela[3], 110 * 1.8, 1e-12);
    EXPECT_DOUBLE_EQ(w.lamp_lumens, 3000);
    EXPECT_TRUE(w.round);
    EXPECT_NEAR(w.width, 0.5 * 0.3048, 1e-12);
    EXPECT_NEAR(w.height, 0.25 * 0.3048, 1e-12);
    EXPECT_TRUE(w.tilt_angles.empty());
}

// LM-63-1995's second field of the ballast line is a multiplier (the
// ballast-lamp photometric factor); in LM-63-2019 it is the file generation
// type, which must not scale the candela.
TEST(IesReader, TheBallastLineSecondFieldFollowsTheVersion) {
    std::string v1995 = replaced(kDownlight2002, "IESNA:LM-63-2002", "IESNA:LM-63-1995");
    v1995 = replaced(v1995, "0.9 1 40", "0.9 0.5 40");
    EXPECT_NEAR(read_ies_text(v1995, "a.ies").candela[1], 80 * 2 * 0.9 * 0.5, 1e-12);
    std::string v2019 = replaced(kDownlight2002, "IESNA:LM-63-2002", "IES:LM-63-2019");
    v2019 = replaced(v2019, "0.9 1 40", "0.9 1.10001 40");
    EXPECT_NEAR(read_ies_text(v2019, "a.ies").candela[1], 80 * 2 * 0.9, 1e-12);
    // LM-63-1986: no format line, text up to TILT=.
    std::string v1986 = replaced(kDownlight2002, "IESNA:LM-63-2002\n", "");
    v1986 = replaced(v1986, "[TEST] radsim test", "a free text line of the 1986 form");
    EXPECT_NEAR(read_ies_text(v1986, "a.ies").candela[1], 80 * 1.8, 1e-12);
}

// Absolute photometry (-1 lumens) and metres; an isotropic source's flux.
TEST(IesReader, AnAbsoluteIsotropicFileHasFourPiTimesItsCandela) {
    const std::string text =
        "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 5 1 1 2 0.1 0.2 0\n1 1 10\n"
        "0 45 90 135 180\n0\n300 300 300 300 300\n";
    const PhotometricWeb w = read_ies_text(text, "iso.ies");
    EXPECT_EQ(w.lamp_lumens, 0);
    EXPECT_FALSE(w.round);
    EXPECT_DOUBLE_EQ(w.width, 0.1);
    EXPECT_DOUBLE_EQ(w.length, 0.2);
    EXPECT_NEAR(w.flux(), 4 * kPi * 300, 1e-9 * 4 * kPi * 300);
}

TEST(IesReader, ReadsTiltDataIncludedOrFromItsFile) {
    const std::string inc =
        replaced(kDownlight2002, "TILT=NONE\n", "TILT=INCLUDE\n1\n3\n0 45 90\n1.0 0.95 0.8\n");
    const PhotometricWeb w = read_ies_text(inc, "lamp.ies");
    EXPECT_EQ(w.tilt_geometry, 1);
    EXPECT_EQ(w.tilt_angles, (std::vector<double>{0, 45, 90}));
    EXPECT_EQ(w.tilt_factors, (std::vector<double>{1.0, 0.95, 0.8}));
    // TILT=<file>: relative to the IES file (tests/data/photometry/).
    const PhotometricWeb f = read_ies(test::source_path("tests/data/photometry/tilted.ies"));
    EXPECT_EQ(f.tilt_geometry, 2);
    EXPECT_EQ(f.tilt_angles, (std::vector<double>{0, 90}));
    EXPECT_EQ(f.tilt_factors, (std::vector<double>{1.0, 0.7}));
    const std::string missing =
        error_of(replaced(kDownlight2002, "TILT=NONE", "TILT=nowhere.tlt"), "/tmp/lamp.ies");
    EXPECT_EQ(missing,
              "/tmp/lamp.ies:4: TILT=nowhere.tlt: /tmp/nowhere.tlt: cannot open the IES tilt file");
}

// Each malformed file: an InputError that starts with the file, the line
// where the fault is, and says what is wrong.
TEST(IesReader, EveryMalformedFileNamesItsLine) {
    struct Case {
        std::string text, expect;
    };
    const std::string ok = kDownlight2002;
    const std::vector<Case> cases = {
        {"", "lamp.ies: no 'TILT=' line"},
        {"IESNA:LM-63-2002\n[TEST] x\n", "lamp.ies: no 'TILT=' line"},
        {replaced(ok, "TILT=NONE", "TILT="), "lamp.ies:4: TILT= names nothing"},
        {replaced(ok, "TILT=NONE\n", "TILT=INCLUDE\n4\n"),
         "lamp.ies:5: the lamp-to-luminaire geometry is 4"},
        {replaced(ok, "TILT=NONE\n", "TILT=INCLUDE\n1\n2\n0 90\n1 -1\n"),
         "lamp.ies:8: a tilt multiplying factor is negative"},
        {replaced(ok, "2 1500 2.0", "two 1500 2.0"),
         "lamp.ies:5: 'two' is not a number (the number of lamps)"},
        {replaced(ok, "2 1500 2.0", "2 0 2.0"), "lamp.ies:5: the lumens per lamp must be positive"},
        {replaced(ok, "2 1500 2.0", "2 1500 0"),
         "lamp.ies:5: the candela multiplier must be positive"},
        {replaced(ok, "2.0 3 2 1", "2.0 3.5 2 1"),
         "lamp.ies:5: the number of vertical angles is 3.5"},
        {replaced(ok, "2.0 3 2 1", "2.0 3 999999 1"),
         "lamp.ies:5: the number of horizontal angles is 999999"},
        {replaced(ok, "3 2 1 1", "3 2 4 1"), "lamp.ies:5: the photometric type is 4"},
        {replaced(ok, "3 2 1 1", "3 2 1 3"), "lamp.ies:5: the units type is 3"},
        {replaced(ok, "0.9 1 40", "0 1 40"), "lamp.ies:6: the ballast factor must be positive"},
        {replaced(ok, "0 45 90\n", "0 90 45\n"), "lamp.ies:7: vertical angles are not ascending"},
        {replaced(ok, "0 180\n", "0 120\n"), "lamp.ies: horizontal angles from 0 to 120"},
        {replaced(ok, "100 80 10", "100 -80 10"), "lamp.ies:9: a candela value is negative"},
        {replaced(ok, "100 80 10", "100 nan 10"),
         "lamp.ies:9: 'nan' is not a number (a candela value)"},
        {replaced(ok, "100 80 10", "100 1e999 10"), "lamp.ies:9: '1e999' is not a number"},
        {replaced(ok, "120, 90, 20\n", "120, 90\n"),
         "lamp.ies:10: the file ends before a candela value"},
        {replaced(ok, "120, 90, 20\n", "120, 90, 20\n7\n"),
         "lamp.ies:11: text after the last candela value"},
        {replaced(ok, "0.9 1 40\n", ""), "lamp.ies:6: the ballast factor must be positive"},
        {replaced(ok, "TILT=NONE\n", "TILT=INCLUDE\n1\n2\n90 0\n1 1\n"),
         "lamp.ies:7: tilt angles are not ascending"},
        {ok + std::string(1, '\0'), "lamp.ies: not a text file"},
    };
    for (const Case& c : cases) {
        const std::string e = error_of(c.text);
        EXPECT_EQ(e.rfind(c.expect, 0), 0u) << "got: " << e << "\nexpected: " << c.expect;
        EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    }
}

TEST(IesReader, AMissingFileOrADirectoryIsAnInputError) {
    auto err = [](const std::string& path) {
        try {
            read_photometric_file(path);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_EQ(err("/nonexistent/lamp.ies"), "/nonexistent/lamp.ies: cannot open the IES file");
    char tmpl[] = "/tmp/radsim-ies-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    const std::string dir = std::string(tmpl) + "/folder.ies";
    ASSERT_EQ(::mkdir(dir.c_str(), 0700), 0);
    EXPECT_EQ(err(dir), dir + ": is a directory, not an IES file");
    ::rmdir(dir.c_str());
    ::rmdir(tmpl);
    EXPECT_EQ(err("lamp.txt").find("lamp.txt: not a photometric file"), 0u);
}
