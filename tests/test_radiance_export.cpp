// The Radiance export of `radsim bench effort`: the .rad text itself, and —
// where Radiance is installed (scripts/install-radiance.sh) — Radiance's own
// irradiance under a square lamp against the closed form (Howell B-3), which
// proves the units (L = M/pi), the orientation and the sensor format.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include "core/radiance_export.h"
#include "test_util.h"

using namespace radsim;

namespace {

std::string read_all(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// Howell B-3: differential area to a parallel rectangle a x b, below one corner at distance c.
double point_corner_rectangle(double a, double b, double c) {
    double A = a / c, B = b / c;
    return 1 / (2 * M_PI) *
           (A / std::sqrt(1 + A * A) * std::atan(B / std::sqrt(1 + A * A)) +
            B / std::sqrt(1 + B * B) * std::atan(A / std::sqrt(1 + B * B)));
}

// A 1 m square lamp of exitance M facing down at z = 1 over a grey floor, and
// sensors on the floor under its centre and under a corner.
Scene lamp_over_floor(double M) {
    Scene s;
    int floor = test::grey(s, "floor", 0.4), lamp = test::grey(s, "lamp panel", 0.0, M);
    s.add_polygon(test::rect_z(-3, -3, 3, 3, 0, true, floor));
    s.add_polygon(test::rect_z(0, 0, 1, 1, 1, false, lamp));
    SensorSet set;
    set.name = "floor";
    set.points = {{{0.5, 0.5, 0.0}, {0, 0, 1}}, {{0.0, 0.0, 0.0}, {0, 0, 1}}, {{2.0, 0.5, 0.0}, {0, 0, 1}}};
    s.sensor_sets.push_back(set);
    return s;
}

std::string radiance_bin() {
    if (const char* e = std::getenv("RADSIM_RADIANCE")) return e;
    std::ifstream f(test::source_path(".venv-radiance/bin-dir"));
    std::string line;
    std::getline(f, line);
    return line;
}

}  // namespace

TEST(RadianceExport, MaterialsAndPolygons) {
    Scene s = lamp_over_floor(2 * M_PI);
    std::string dir = ::testing::TempDir();
    write_radiance_scene(s, dir + "/t.rad");
    write_radiance_sensors(s, dir + "/t.pts");
    std::string rad = read_all(dir + "/t.rad");
    // Names without white space; the lamp's radiance is M / pi = 2 per channel.
    EXPECT_NE(rad.find("void plastic m0_floor\n0\n0\n5 0.4 0.4 0.4 0 0"), std::string::npos) << rad;
    EXPECT_NE(rad.find("void light m1_lamp_panel\n0\n0\n3 2 2 2"), std::string::npos) << rad;
    EXPECT_NE(rad.find("m0_floor polygon p0\n0\n0\n12\n"), std::string::npos);
    EXPECT_NE(rad.find("m1_lamp_panel polygon p1\n"), std::string::npos);
    EXPECT_EQ(read_all(dir + "/t.pts"), "0.5 0.5 0 0 0 1\n0 0 0 0 0 1\n2 0.5 0 0 0 1\n");
}

TEST(RadianceExport, RadianceAgreesWithTheClosedForm) {
    const std::string bin = radiance_bin();
    struct stat st {};
    if (bin.empty() || ::stat((bin + "/rtrace").c_str(), &st) != 0)
        GTEST_SKIP() << "Radiance not installed (bash scripts/install-radiance.sh)";
    const double M = 10.0;
    Scene s = lamp_over_floor(M);
    std::string dir = ::testing::TempDir();
    write_radiance_scene(s, dir + "/lamp.rad");
    write_radiance_sensors(s, dir + "/lamp.pts");
    std::string lib = bin.substr(0, bin.rfind('/')) + "/lib";
    std::string cmd = "RAYPATH=.:" + lib + " " + bin + "/oconv " + dir + "/lamp.rad > " + dir + "/lamp.oct && RAYPATH=.:" +
                      lib + " " + bin + "/rtrace -h -I+ -w -ab 0 -ds 0.005 -dj 0 " + dir + "/lamp.oct < " + dir +
                      "/lamp.pts > " + dir + "/lamp.out";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream f(dir + "/lamp.out");
    // Direct irradiance E = M F: centre = 4 corners of 0.5 x 0.5; corner; beside (x = 2: 2 m to 1 m minus 1 m).
    const double exact[3] = {4 * M * point_corner_rectangle(0.5, 0.5, 1.0), M * point_corner_rectangle(1, 1, 1),
                             M * (point_corner_rectangle(2, 0.5, 1) - point_corner_rectangle(1, 0.5, 1)) * 2};
    for (double e : exact) {
        double r, g, b;
        ASSERT_TRUE(f >> r >> g >> b);
        EXPECT_NEAR(r, e, 0.01 * e);
        EXPECT_DOUBLE_EQ(r, g);
        EXPECT_DOUBLE_EQ(r, b);
    }
}
