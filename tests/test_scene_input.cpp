// Scene-file and OBJ input: the features of interface.md, and one test per
// class of bad input (the corpus in tests/data/bad, listed in expected.tsv).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/scene_reader.h"
#include "test_util.h"

using namespace radsim;

namespace {

struct BadCase {
    std::string file, expect;
};

std::vector<BadCase> bad_cases() {
    std::vector<BadCase> out;
    std::ifstream in(test::source_path("tests/data/bad/expected.tsv"));
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::stringstream ss(line);
        std::string file, status, expect;
        std::getline(ss, file, '\t');
        std::getline(ss, status, '\t');
        std::getline(ss, expect);
        out.push_back({file, expect});
    }
    return out;
}

std::string write_temp(const std::string& name, const std::string& text) {
    std::string path = ::testing::TempDir() + name;
    std::ofstream(path) << text;
    return path;
}

}  // namespace

TEST(BadInput, EveryCorpusFileIsAnInputErrorNamingThePlace) {
    auto cases = bad_cases();
    ASSERT_GE(cases.size(), 25u);
    for (const BadCase& c : cases) {
        std::string path = test::source_path("tests/data/bad/" + c.file);
        try {
            read_scene_file(path);
            ADD_FAILURE() << c.file << ": accepted";
        } catch (const InputError& e) {
            std::string msg = e.what();
            EXPECT_EQ(msg.find('\n'), std::string::npos) << c.file << ": more than one line";
            bool found = false;
            std::string alts = c.expect;
            size_t pos;
            while (true) {
                pos = alts.find(" || ");
                std::string alt = alts.substr(0, pos);
                found = found || msg.find(alt) != std::string::npos;
                if (pos == std::string::npos) break;
                alts = alts.substr(pos + 4);
            }
            EXPECT_TRUE(found) << c.file << ": message '" << msg << "' does not name '" << c.expect
                               << "'";
        }
    }
}

TEST(SceneInput, ObjPolygonsNegativeIndicesGroupsAndMtl) {
    write_temp("t.mtl", "newmtl glow\nKd 0.5 0.4 0.3\nKe 2 2 2\nnewmtl plain\nKd 0.2 0.2 0.2\n");
    write_temp("t.obj",
               "mtllib t.mtl\no first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl glow\nf 1 2 3 4\n"
               "g second\nv 0 0 1\nv 0 1 1\nv 1 1 1\nusemtl plain\nf -3 -2 -1\nusemtl white\nf "
               "5/1/1 6//2 7\n");
    std::string scene = write_temp("t.json", R"({"radsim": 1, "units": "cm",
        "materials": {"white": {"reflectance": 0.7}},
        "surfaces": [{"obj": "t.obj", "transform": {"translate": [100, 0, 0]}}]})");
    Scene s = read_scene_file(scene);
    ASSERT_EQ(s.polygons.size(), 3u);
    EXPECT_EQ(s.polygons[0].vertices.size(), 4u);
    // cm -> m, then the translation (in scene units) of 1 m.
    EXPECT_NEAR(s.polygons[0].vertices[1].x, 1.01, 1e-12);
    const Material& glow = s.materials[s.polygons[0].material];
    EXPECT_EQ(glow.name, "glow");
    EXPECT_NEAR(glow.reflectance.g, 0.4, 1e-7);    // tinyobjloader reads MTL values as float
    EXPECT_NEAR(glow.exitance.r, 2 * M_PI, 1e-9);  // Ke is radiance
    EXPECT_EQ(s.materials[s.polygons[2].material].name, "white");
}

TEST(SceneInput, EmissionFluxRadianceAndBoxes) {
    std::string scene = write_temp("e.json", R"({"radsim": 1,
        "materials": {"w": {"reflectance": [0.1, 0.2, 0.3]},
                      "f": {"emission": {"flux": 12}}, "r": {"emission": {"radiance": 1}}},
        "surfaces": [{"box": {"min": [0,0,0], "max": [2,2,2]}, "material": "w", "faces": "inward"},
                     {"polygon": [[0,0,1],[1,0,1],[1,1,1],[0,1,1]], "material": "f"},
                     {"polygon": [[0,0,1.5],[1,0,1.5],[1,1,1.5]], "material": "r",
                      "transform": {"scale": 2, "rotate_deg": [0, 0, 90], "translate": [1, 1, 0]}}],
        "sensors": [{"name": "g", "grid": {"origin": [0,0,0], "u": [2,0,0], "v": [0,2,0], "nu": 2, "nv": 3}}],
        "cameras": {"c": {"eye": [1,1,1], "target": [1,2,1]}},
        "settings": {"solver": "jacobi", "max_patch_area": 0.5}})");
    Scene s = read_scene_file(scene);
    EXPECT_EQ(s.polygons.size(), 8u);
    EXPECT_NEAR(s.materials[s.find_material("f")].exitance.g, 12.0, 1e-12);  // 12 W over 1 m²
    EXPECT_NEAR(s.materials[s.find_material("r")].exitance.g, M_PI, 1e-12);
    // Inward box: the floor faces up.
    EXPECT_NEAR(polygon_normal(s.polygons[0].vertices).z, 1.0, 1e-12);
    // Scale 2, rotate 90° about z: (1,0,1.5) -> (2,0,3) -> (0,2,3) -> (1,3,3).
    const Vec3& q = s.polygons[7].vertices[1];
    EXPECT_NEAR(q.x, 1, 1e-12);
    EXPECT_NEAR(q.y, 3, 1e-12);
    EXPECT_NEAR(q.z, 3, 1e-12);
    ASSERT_EQ(s.sensor_sets[0].points.size(), 6u);
    EXPECT_NEAR(s.sensor_sets[0].points[3].position.x, 1.5, 1e-12);  // index j*nu + i: (1, 1)
    EXPECT_NEAR(s.sensor_sets[0].points[3].position.y, 1.0, 1e-12);
    EXPECT_EQ(s.settings.solver, SolverMethod::Jacobi);
}

TEST(SceneInput, ObjReadErrorsNameTheLine) {
    std::string obj = write_temp("bad1.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
    std::string scene = write_temp("bad1.json", R"({"radsim": 1, "materials": {"w": {}},
        "surfaces": [{"obj": "bad1.obj", "material": "w"}]})");
    try {
        read_scene_file(scene);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("bad1.obj:3"), std::string::npos) << e.what();
    }
    write_temp("bad2.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
    std::string scene2 =
        write_temp("bad2.json", R"({"radsim": 1, "surfaces": [{"obj": "bad2.obj"}]})");
    try {
        read_scene_file(scene2);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("bad2.obj:4"), std::string::npos) << e.what();
    }
}

TEST(SceneInput, BuiltInCodeWithoutFiles) {
    Scene s;
    int m = test::grey(s, "w", 0.5, 1.0);
    s.add_box({0, 0, 0}, {1, 1, 1}, m, true, "code");
    EXPECT_EQ(s.polygons.size(), 6u);
    EXPECT_NEAR(s.total_area(), 6.0, 1e-12);
}

// What is wrong with a scene but not fatal is said (Scene::warnings, printed
// by the command line and listed in report.json): no emitter, a size that
// does not fit a building, an OBJ face off its plane (split into triangles,
// while the same polygon in the scene file is an error).
TEST(SceneInput, WarningsForDarkTinyAndWarpedInput) {
    std::string dark = write_temp("dark.json", R"({"radsim": 1, "units": "mm",
        "materials": {"white": {"reflectance": 0.5}},
        "surfaces": [{"box": {"min": [0, 0, 0], "max": [8, 8, 8]}, "material": "white"}]})");
    Scene d = read_scene_file(dark);
    ASSERT_EQ(d.warnings.size(), 2u);
    EXPECT_NE(d.warnings[0].find("no surface emits light"), std::string::npos) << d.warnings[0];
    EXPECT_NE(d.warnings[1].find("13.9 mm across (units \"mm\")"), std::string::npos)
        << d.warnings[1];

    write_temp("warped.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0.1\nv 0 1 0\nf 1 2 3 4\nf 1 2 4\n");
    std::string warped = write_temp("warped.json", R"({"radsim": 1,
        "materials": {"lamp": {"reflectance": 0, "emission": {"exitance": 1}}},
        "surfaces": [{"obj": "warped.obj", "material": "lamp"}]})");
    Scene w = read_scene_file(warped);
    // Newell's normal of the quad is (-0.1, -0.1, 2)/|.|: its corners 1 and 3
    // lie 0.1/sqrt(4.02) = 0.0499 m off the plane through corner 0.
    ASSERT_EQ(w.warnings.size(), 1u);
    EXPECT_NE(w.warnings[0].find("warped.obj:5: 1 faces are not planar (up to 0.0499 m"),
              std::string::npos)
        << w.warnings[0];
    EXPECT_EQ(w.polygons.size(), 3u) << "the warped quad as two triangles, and the triangle";
}
