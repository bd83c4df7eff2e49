// Tests of radsim_viewer: the VTK files read back with VTK's own readers, and
// `radsim view` failing cleanly (exit 2, one line) or rendering a screenshot.
#include <gtest/gtest.h>
#include <unistd.h>
#include <vtkCell.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLStructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "core/patches.h"
#include "core/photometry.h"
#include "core/scene.h"
#include "test_util.h"
#include "viewer/chart.h"
#include "viewer/colour_range.h"
#include "viewer/sensor_cells.h"
#include "viewer/viewer.h"
#include "viewer/vtk_output.h"

namespace fs = std::filesystem;
using namespace radsim;

namespace {

// A unit square of two triangles plus a larger triangle (area 1) sharing the
// square's edge x = 1, all facing +z, so vertices 1 and 2 average patches of
// different areas.
PatchMesh test_mesh() {
    PatchMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {3, 0, 0}};
    m.tri = {0, 1, 2, 0, 2, 3, 1, 4, 2};
    for (uint32_t p = 0; p < 3; ++p) {
        const Vec3 a = m.vertex(p, 0), b = m.vertex(p, 1), c = m.vertex(p, 2);
        const Vec3 n = cross(b - a, c - a);
        m.centroid.push_back((a + b + c) / 3.0);
        m.normal.push_back(normalize(n));
        m.area.push_back(0.5 * length(n));
        m.material.push_back(p == 2 ? 1 : 0);
        m.region.push_back(0);
        m.twin.push_back(-1);
        m.is_twin.push_back(0);
        m.geom_patch.push_back(p);
    }
    m.reflectance = {Rgb(0.5), Rgb(0.5), Rgb(0.2, 0.4, 0.6)};
    m.exitance = {Rgb(0), Rgb(0), Rgb(10, 9, 8)};
    m.build_vertex_adjacency();
    return m;
}
// A unit square of two triangles facing down (-z), and with `twin` also the
// same square facing up (a two-sided surface: each side's front lies on the
// other's back).
PatchMesh square_facing_down(bool twin) {
    PatchMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.tri = {0, 2, 1, 0, 3, 2};
    if (twin) m.tri.insert(m.tri.end(), {0, 1, 2, 0, 2, 3});
    for (uint32_t p = 0; p < m.tri.size() / 3; ++p) {
        const Vec3 a = m.vertex(p, 0), b = m.vertex(p, 1), c = m.vertex(p, 2);
        const Vec3 n = cross(b - a, c - a);
        m.centroid.push_back((a + b + c) / 3.0);
        m.normal.push_back(normalize(n));
        m.area.push_back(0.5 * length(n));
        m.material.push_back(0);
        m.region.push_back(0);
        m.twin.push_back(-1);
        m.is_twin.push_back(0);
        m.geom_patch.push_back(p);
        m.reflectance.push_back(Rgb(0.5));
        m.exitance.push_back(Rgb(0));
    }
    m.build_vertex_adjacency();
    return m;
}
const std::vector<Rgb> kRadiosity = {{1, 2, 3}, {4, 5, 6}, {0.5, 0.25, 8}};
const std::vector<Rgb> kIrradiance = {{2, 4, 6}, {8, 10, 12}, {20, 10, 5}};

class ViewerTest : public ::testing::Test {
  protected:
    void SetUp() override {
        static int counter = 0;
        const std::string name =
            "radsim_test_viewer_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
        dir = fs::temp_directory_path() / name;
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string path(const std::string& name) const { return (dir / name).string(); }
    // Names of the files in the directory: a write leaves no temporary behind.
    std::set<std::string> files() const {
        std::set<std::string> names;
        for (const auto& e : fs::directory_iterator(dir))
            names.insert(e.path().filename().string());
        return names;
    }
    std::string write_test_vtp() const {
        const std::string p = path("patches.vtp");
        write_patches_vtp(p, test_mesh(), kRadiosity, kIrradiance);
        return p;
    }
    fs::path dir;
};

vtkSmartPointer<vtkPolyData> read_vtp(const std::string& p) {
    vtkNew<vtkXMLPolyDataReader> r;
    r->SetFileName(p.c_str());
    r->Update();
    return r->GetOutput();
}

void expect_array(vtkFieldData* fd, const char* name, int components, vtkIdType tuples) {
    vtkDataArray* a = vtkDataArray::SafeDownCast(fd->GetAbstractArray(name));
    ASSERT_NE(a, nullptr) << "missing array " << name;
    EXPECT_EQ(a->GetNumberOfComponents(), components) << name;
    EXPECT_EQ(a->GetNumberOfTuples(), tuples) << name;
}

void expect_rgb(vtkDataArray* a, vtkIdType i, const Rgb& c) {
    EXPECT_DOUBLE_EQ(a->GetComponent(i, 0), c.r) << a->GetName() << "[" << i << "]";
    EXPECT_DOUBLE_EQ(a->GetComponent(i, 1), c.g) << a->GetName() << "[" << i << "]";
    EXPECT_DOUBLE_EQ(a->GetComponent(i, 2), c.b) << a->GetName() << "[" << i << "]";
}

std::string read_text(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_F(ViewerTest, PatchesVtpRoundTrip) {
    const PatchMesh m = test_mesh();
    const std::string p = write_test_vtp();
    EXPECT_EQ(files(), std::set<std::string>{"patches.vtp"});
    const std::string head = read_text(p).substr(0, 400);
    EXPECT_NE(head.find("vtkZLibDataCompressor"), std::string::npos) << head;

    auto poly = read_vtp(p);
    ASSERT_EQ(poly->GetNumberOfCells(), 3);
    ASSERT_EQ(poly->GetNumberOfPoints(), 5);
    for (vtkIdType c = 0; c < 3; ++c) {  // cell i is patch i, on the mesh's vertices
        vtkIdType n = 0;
        const vtkIdType* ids = nullptr;
        poly->GetCellPoints(c, n, ids);
        ASSERT_EQ(n, 3);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(ids[k], vtkIdType(m.tri[3 * c + k]));
    }
    double x[3];
    poly->GetPoint(4, x);
    EXPECT_EQ(Vec3(x[0], x[1], x[2]), m.positions[4]);

    vtkCellData* cd = poly->GetCellData();
    expect_array(cd, "radiosity", 3, 3);
    expect_array(cd, "irradiance", 3, 3);
    expect_array(cd, "lux", 1, 3);
    expect_array(cd, "reflectance", 3, 3);
    expect_array(cd, "emission", 3, 3);
    expect_array(cd, "area", 1, 3);
    expect_array(poly->GetPointData(), "radiosity", 3, 5);

    double total = 0;
    for (vtkIdType i = 0; i < 3; ++i) total += cd->GetArray("area")->GetComponent(i, 0);
    EXPECT_NEAR(total, m.total_area(), 1e-12);
    EXPECT_DOUBLE_EQ(m.total_area(), 2.0);

    for (vtkIdType i = 0; i < 3; ++i) {
        // lux = 179 · (0.265 R + 0.670 G + 0.065 B) of the irradiance (interface.md, "Units").
        const Rgb& e = kIrradiance[i];
        EXPECT_NEAR(cd->GetArray("lux")->GetComponent(i, 0),
                    179.0 * (0.265 * e.r + 0.670 * e.g + 0.065 * e.b), 1e-9);
        expect_rgb(cd->GetArray("radiosity"), i, kRadiosity[i]);
        expect_rgb(cd->GetArray("irradiance"), i, kIrradiance[i]);
        expect_rgb(cd->GetArray("reflectance"), i, m.reflectance[i]);
        expect_rgb(cd->GetArray("emission"), i, m.exitance[i]);
    }

    // Point radiosity: area-weighted mean over the vertex's patches, from the CSR.
    vtkDataArray* pb = poly->GetPointData()->GetArray("radiosity");
    for (uint32_t v = 0; v < 5; ++v) {
        Rgb sum;
        double w = 0;
        for (uint32_t k = m.vertex_patch_offsets[v]; k < m.vertex_patch_offsets[v + 1]; ++k) {
            const uint32_t q = m.vertex_patches[k];
            sum += kRadiosity[q] * m.area[q];
            w += m.area[q];
        }
        const Rgb want = sum / w;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(pb->GetComponent(v, c), want[c], 1e-12) << v;
    }
    // Vertex 2 touches all three patches: (0.5 B0 + 0.5 B1 + 1 B2) / 2.
    EXPECT_NEAR(pb->GetComponent(2, 2), (0.5 * 3 + 0.5 * 6 + 1 * 8) / 2.0, 1e-12);
}

TEST_F(ViewerTest, MeshingOnlyRunWritesZeros) {
    const std::string p = path("mesh.vtp");
    write_patches_vtp(p, test_mesh(), {}, {});
    auto poly = read_vtp(p);
    ASSERT_EQ(poly->GetNumberOfCells(), 3);
    for (const char* name : {"radiosity", "irradiance", "lux"}) {
        vtkDataArray* a = poly->GetCellData()->GetArray(name);
        ASSERT_NE(a, nullptr) << name;
        for (vtkIdType i = 0; i < 3; ++i) EXPECT_EQ(a->GetComponent(i, 0), 0.0) << name;
    }
    expect_array(poly->GetPointData(), "radiosity", 3, 5);
    EXPECT_EQ(poly->GetCellData()->GetArray("emission")->GetComponent(2, 0), 10.0);
}

TEST_F(ViewerTest, WriteFailuresThrowAndLeaveNothing) {
    const std::string missing_dir = path("no/such/dir/patches.vtp");
    try {
        write_patches_vtp(missing_dir, test_mesh(), kRadiosity, kIrradiance);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()).rfind(missing_dir + ": cannot write", 0), 0u) << e.what();
    }
    EXPECT_THROW(write_patches_vtp(path("p.vtp"), test_mesh(), {Rgb(1)}, {}),
                 std::invalid_argument);
    EXPECT_TRUE(files().empty());
}

TEST_F(ViewerTest, GridSensorsVts) {
    SensorSet s;
    s.name = "workplane";
    s.nu = 3;
    s.nv = 2;
    s.origin = {0.5, 0.5, 0.8};
    s.u = {3, 0, 0};
    s.v = {0, 2, 0};
    std::vector<Rgb> e;
    for (int j = 0; j < s.nv; ++j)
        for (int i = 0; i < s.nu; ++i) {  // interface.md: origin + (i+0.5)/nu u + (j+0.5)/nv v
            s.points.push_back(
                {s.origin + s.u * ((i + 0.5) / s.nu) + s.v * ((j + 0.5) / s.nv), {0, 0, 1}});
            e.push_back(Rgb(i + 1.0, j + 2.0, 0.5 * i));
        }
    EXPECT_EQ(sensor_file_extension(s), ".vts");
    const std::string p = path("workplane" + sensor_file_extension(s));
    write_sensors_vtk(p, s, e);
    EXPECT_EQ(files(), std::set<std::string>{"workplane.vts"});

    vtkNew<vtkXMLStructuredGridReader> r;
    r->SetFileName(p.c_str());
    r->Update();
    vtkStructuredGrid* g = r->GetOutput();
    int dims[3];
    g->GetDimensions(dims);
    EXPECT_EQ(std::make_tuple(dims[0], dims[1], dims[2]), std::make_tuple(3, 2, 1));
    ASSERT_EQ(g->GetNumberOfPoints(), 6);
    expect_array(g->GetPointData(), "lux", 1, 6);
    expect_array(g->GetPointData(), "irradiance", 3, 6);
    for (vtkIdType k = 0; k < 6; ++k) {  // VTK's point id is the sensor index j·nu + i
        double x[3];
        g->GetPoint(k, x);
        EXPECT_EQ(Vec3(x[0], x[1], x[2]), s.points[k].position) << k;
        expect_rgb(g->GetPointData()->GetArray("irradiance"), k, e[k]);
        EXPECT_NEAR(g->GetPointData()->GetArray("lux")->GetComponent(k, 0), to_photometric(e[k]),
                    1e-9);
    }
    EXPECT_THROW(write_sensors_vtk(p, s, {Rgb(1)}), std::invalid_argument);
    s.points.pop_back();
    EXPECT_THROW(write_sensors_vtk(p, s, {}), std::invalid_argument);
}

TEST_F(ViewerTest, PointSensorsVtp) {
    SensorSet s;
    s.name = "probes";
    s.points = {{{1, 2, 0.8}, {0, 0, 1}}, {{2, 2, 0.8}, {0, 1, 0}}};
    const std::vector<Rgb> e = {{1, 1, 1}, {3, 2, 1}};
    EXPECT_EQ(sensor_file_extension(s), ".vtp");
    const std::string p = path("probes.vtp");
    write_sensors_vtk(p, s, e);

    auto poly = read_vtp(p);
    ASSERT_EQ(poly->GetNumberOfPoints(), 2);
    EXPECT_EQ(poly->GetNumberOfVerts(), 2);
    EXPECT_EQ(poly->GetNumberOfPolys(), 0);
    vtkPointData* pd = poly->GetPointData();
    expect_array(pd, "lux", 1, 2);
    expect_array(pd, "irradiance", 3, 2);
    expect_array(pd, "normal", 3, 2);
    for (vtkIdType k = 0; k < 2; ++k) {
        EXPECT_NEAR(pd->GetArray("lux")->GetComponent(k, 0), 179.0 * luminance_y(e[k]), 1e-9);
        expect_rgb(pd->GetArray("irradiance"), k, e[k]);
        const Vec3& n = s.points[k].normal;
        expect_rgb(pd->GetArray("normal"), k, Rgb(n.x, n.y, n.z));
    }
}

TEST_F(ViewerTest, PngRowZeroIsTop) {
    const int w = 4, h = 3;
    std::vector<uint8_t> rgb(w * h * 3, 0);
    for (int x = 0; x < w; ++x) {
        rgb[3 * x] = 255;                      // top row red
        rgb[3 * ((h - 1) * w + x) + 2] = 255;  // bottom row blue
    }
    const std::string p = path("img.png");
    write_png(p, w, h, rgb);
    EXPECT_EQ(files(), std::set<std::string>{"img.png"});
    vtkNew<vtkPNGReader> r;
    r->SetFileName(p.c_str());
    r->Update();
    int dims[3];
    r->GetOutput()->GetDimensions(dims);
    ASSERT_EQ(dims[0], w);
    ASSERT_EQ(dims[1], h);
    // VTK's row h-1 is the top of the picture.
    auto* top = static_cast<uint8_t*>(r->GetOutput()->GetScalarPointer(0, h - 1, 0));
    auto* bottom = static_cast<uint8_t*>(r->GetOutput()->GetScalarPointer(0, 0, 0));
    EXPECT_EQ(int(top[0]), 255);
    EXPECT_EQ(int(top[2]), 0);
    EXPECT_EQ(int(bottom[0]), 0);
    EXPECT_EQ(int(bottom[2]), 255);
    EXPECT_THROW(write_png(p, w, h, std::vector<uint8_t>(5)), std::invalid_argument);
}

TEST_F(ViewerTest, ViewMissingFileIsInputError) {
    ViewOptions opt;
    opt.file = path("absent.vtp");
    testing::internal::CaptureStderr();
    EXPECT_EQ(run_view(opt), 2);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(err.rfind(opt.file + ": cannot read", 0), 0u) << err;
    EXPECT_EQ(err.find('\n'), err.size() - 1) << "one line: " << err;
}

TEST_F(ViewerTest, ViewNonVtpIsInputError) {
    std::ofstream(path("junk.vtp")) << "this is not XML\n";
    std::ofstream(path("junk.vts")) << "this is not XML either\n";
    std::ofstream(path("patches.vts")) << read_text(write_test_vtp());  // a .vtp named .vts
    std::ofstream(path("bad.vtp")) << read_text(write_test_vtp()).substr(0, 900);  // truncated
    for (const char* name : {"junk.vtp", "junk.vts", "patches.vts", "bad.vtp", "absent.vts"}) {
        ViewOptions opt;
        opt.file = path(name);
        testing::internal::CaptureStderr();
        EXPECT_EQ(run_view(opt), 2) << name;
        const std::string err = testing::internal::GetCapturedStderr();
        EXPECT_EQ(err.rfind(opt.file + ": cannot read", 0), 0u) << err;
        EXPECT_EQ(err.find('\n'), err.size() - 1) << "one line: " << err;
    }
}

// The sensor files `solve` writes, as the viewer shows them: a rectangle per
// sensor point carrying its values, cell k for sensor k. A grid's tile it
// (cells of the spacing, centred on the points); a point's face its normal.
TEST_F(ViewerTest, SensorGridsAndPointSetsBecomeACellPerPoint) {
    SensorSet grid;
    grid.name = "g";
    grid.nu = 3;
    grid.nv = 2;
    std::vector<Rgb> e;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i) {
            grid.points.push_back({{0.5 * i, 0.25 * j, 0.8}, {0, 0, 1}});
            e.push_back(Rgb(1.0 + i + 3 * j));
        }
    write_sensors_vtk(path("sensors_g.vts"), grid, e);
    vtkNew<vtkXMLStructuredGridReader> gr;
    gr->SetFileName(path("sensors_g.vts").c_str());
    gr->Update();
    std::string why;
    vtkSmartPointer<vtkPolyData> cells = grid_sensor_cells(gr->GetOutput(), why);
    ASSERT_TRUE(cells) << why;
    ASSERT_EQ(cells->GetNumberOfPolys(), 6);
    vtkDataArray* lux = cells->GetCellData()->GetArray("lux");
    ASSERT_TRUE(lux);
    for (vtkIdType k = 0; k < 6; ++k) {
        EXPECT_NEAR(lux->GetTuple1(k), kLuminousEfficacy * (1.0 + double(k)), 1e-9) << k;
        double b[6];
        cells->GetCell(k)->GetBounds(b);
        const SensorPoint& s = grid.points[size_t(k)];
        EXPECT_NEAR(0.5 * (b[0] + b[1]), s.position.x, 1e-12) << k;
        EXPECT_NEAR(0.5 * (b[2] + b[3]), s.position.y, 1e-12) << k;
        EXPECT_NEAR(b[1] - b[0], 0.5, 1e-12) << "the spacing along u";
        EXPECT_NEAR(b[3] - b[2], 0.25, 1e-12) << "the spacing along v";
        EXPECT_NEAR(b[4], 0.8, 1e-12);
        EXPECT_NEAR(b[5], 0.8, 1e-12);
    }

    SensorSet probes;
    probes.name = "p";
    probes.points = {{{0, 0, 1}, {0, 0, 1}}, {{2, 0, 1}, {1, 0, 0}}};
    write_sensors_vtk(path("sensors_p.vtp"), probes, {Rgb(2.0), Rgb(3.0)});
    vtkNew<vtkXMLPolyDataReader> pr;
    pr->SetFileName(path("sensors_p.vtp").c_str());
    pr->Update();
    cells = point_sensor_cells(pr->GetOutput(), why);
    ASSERT_TRUE(cells) << why;
    ASSERT_EQ(cells->GetNumberOfPolys(), 2);
    EXPECT_NEAR(cells->GetCellData()->GetArray("lux")->GetTuple1(1), kLuminousEfficacy * 3, 1e-9);
    // Each square faces its sensor's normal (counter-clockwise about it).
    const Vec3 normals[2] = {{0, 0, 1}, {1, 0, 0}};
    for (vtkIdType k = 0; k < 2; ++k) {
        vtkCell* c = cells->GetCell(k);
        double p0[3], p1[3], p2[3];
        c->GetPoints()->GetPoint(0, p0);
        c->GetPoints()->GetPoint(1, p1);
        c->GetPoints()->GetPoint(2, p2);
        const Vec3 n = cross(Vec3{p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]},
                             Vec3{p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]});
        EXPECT_GT(dot(normalize(n), normals[k]), 0.999) << k;
    }

    // And on screen, under a display: both open and show more than one colour.
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display)
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_DISPLAY",
                                    "no DISPLAY: run under xvfb-run -a to test rendering");
    for (const char* name : {"sensors_g.vts", "sensors_p.vtp"}) {
        ViewOptions opt;
        opt.file = path(name);
        opt.screenshot = path(std::string(name) + ".png");
        opt.width = 320;
        opt.height = 240;
        ASSERT_EQ(run_view(opt), 0) << name;
        vtkNew<vtkPNGReader> r;
        r->SetFileName(opt.screenshot.c_str());
        r->Update();
        vtkImageData* img = r->GetOutput();
        std::set<int> colours;
        for (int y = 0; y < 240; y += 4)
            for (int x = 0; x < 320 * 85 / 100; x += 4) {
                auto* q = static_cast<uint8_t*>(img->GetScalarPointer(x, y, 0));
                colours.insert((int(q[0]) << 16) | (int(q[1]) << 8) | int(q[2]));
            }
        EXPECT_GT(colours.size(), 2u) << name << ": the background and more than one sensor colour";
    }
}

TEST_F(ViewerTest, ViewUnknownArrayListsTheArrays) {
    ViewOptions opt;
    opt.file = write_test_vtp();
    opt.array = "nope";
    testing::internal::CaptureStderr();
    EXPECT_EQ(run_view(opt), 2);
    EXPECT_EQ(testing::internal::GetCapturedStderr(),
              opt.file +
                  ": no cell array 'nope' (available: radiosity, irradiance, lux, "
                  "reflectance, emission, area)\n");
}

// Without a display VTK would abort the process; run_view must return 2 instead.
TEST_F(ViewerTest, ViewWithoutDisplayIsInputError) {
    const char* old = std::getenv("DISPLAY");
    const std::string saved = old ? old : "";
    ::unsetenv("DISPLAY");
    ViewOptions opt;
    opt.file = write_test_vtp();
    opt.screenshot = path("shot.png");
    testing::internal::CaptureStderr();
    const int status = run_view(opt);
    const std::string err = testing::internal::GetCapturedStderr();
    if (old) ::setenv("DISPLAY", saved.c_str(), 1);
    EXPECT_EQ(status, 2);
    EXPECT_EQ(err.rfind("radsim view: no X display; run it under xvfb-run -a radsim view ", 0), 0u)
        << err;
    EXPECT_FALSE(fs::exists(opt.screenshot));
}

// The automatic colour range shows the room: an office-like field, 99.8% of
// the area between 100 and 300 lx, a 0.014 lx patch under the desk and a
// 1e5 lx lamp, each 0.1% of the area. The extremes set the old range
// (0.014 to 1e5, one colour for the whole room on a log scale).
TEST(ColourRange, TheAutomaticRangeSpansTheAreaNotItsExtremes) {
    std::vector<double> lux, area;
    for (int i = 0; i < 998; ++i) lux.push_back(100 + 200 * i / 997.0), area.push_back(1);
    lux.push_back(0.014), area.push_back(1);
    lux.push_back(1e5), area.push_back(1);
    for (bool log : {false, true}) {
        const ColourRange r = automatic_colour_range(lux, area, log);
        EXPECT_EQ(r.log_scale, log);
        EXPECT_FALSE(r.fixed);
        // lo at 1% of the area, hi at 99.5%: exactly those entries of the ramp.
        // (sorted: the dark patch, then ramp entry k at k + 2 of 1000)
        EXPECT_NEAR(r.lo, 100 + 200 * 8 / 997.0, 1e-9) << log;
        EXPECT_NEAR(r.hi, 100 + 200 * 993 / 997.0, 1e-9) << log;
    }
    // By area, not by count: the 0.014 lx patch made half the floor is the low end.
    area[998] = 998;
    EXPECT_EQ(automatic_colour_range(lux, area, false).lo, 0.014);
    // Without weights every value counts once.
    EXPECT_NEAR(automatic_colour_range(lux, {}, false).hi, 100 + 200 * 993 / 997.0, 1e-9);
}

TEST(ColourRange, DegenerateFieldsGetAUsableRange) {
    const double nan = std::nan("");
    ColourRange r = automatic_colour_range({nan, INFINITY}, {}, false);
    EXPECT_EQ(r.lo, 0);
    EXPECT_EQ(r.hi, 1);
    r = automatic_colour_range({0, 0, 0}, {}, false);
    EXPECT_EQ(r.lo, 0);
    EXPECT_EQ(r.hi, 1);
    r = automatic_colour_range({200, 200}, {1, 1}, false);
    EXPECT_DOUBLE_EQ(r.lo, 190);
    EXPECT_DOUBLE_EQ(r.hi, 210);
    // A log scale over zeros is linear; zeros beside positive values are left out.
    r = automatic_colour_range({0, 0}, {}, true);
    EXPECT_FALSE(r.log_scale);
    r = automatic_colour_range({0, 0, 0, 5, 50}, {}, true);
    EXPECT_TRUE(r.log_scale);
    EXPECT_EQ(r.lo, 5);
    EXPECT_EQ(r.hi, 50);
    // Six decades at most.
    r = automatic_colour_range({1e-9, 1e3}, {1, 1}, true);
    EXPECT_DOUBLE_EQ(r.lo, 1e-3);
    // Zero weights (degenerate patches) do not count.
    r = automatic_colour_range({1, 7, 9}, {0, 1, 1}, false);
    EXPECT_EQ(r.lo, 7);
}

TEST(ColourRange, ARangeAskedForMustBeFiniteAndOrdered) {
    EXPECT_EQ(colour_range_problem(0, 500, false), "");
    EXPECT_EQ(colour_range_problem(10, 500, true), "");
    EXPECT_EQ(colour_range_problem(500, 10, false), "500,10: MIN must be below MAX");
    EXPECT_EQ(colour_range_problem(0, 10, true), "0,10: a log scale (--log) needs MIN above 0");
    EXPECT_EQ(colour_range_problem(std::nan(""), 10, false), "must be two finite numbers MIN,MAX");
}

// Isolux levels: round steps across a linear range, 1-2-5 on a log one.
TEST(ColourRange, IsoluxLevelsAreRoundNumbersInsideTheRange) {
    EXPECT_EQ(contour_levels(0, 100, false), (std::vector<double>{20, 40, 60, 80}));
    EXPECT_EQ(contour_levels(0, 12.5, false, 5), (std::vector<double>{2.5, 5, 7.5, 10}));
    EXPECT_EQ(contour_levels(320, 780, false),
              (std::vector<double>{400, 500, 600, 700}));  // step 100 for 6.9 lines asked
    EXPECT_EQ(contour_levels(1, 1000, true),
              (std::vector<double>{2, 5, 10, 20, 50, 100, 200, 500}));
    EXPECT_TRUE(contour_levels(5, 5, false).empty());
    EXPECT_TRUE(contour_levels(0, 10, true).empty()) << "no log scale from zero";
}

// A sensor grid whose lux rises along x: with --isolux black, labelled lines
// cross it (the turbo scale and the background have no black); without, none.
// A scene's camera is looked through (--scene, --camera), and a camera that
// is not in it is an input error.
TEST_F(ViewerTest, IsoluxLinesAndASceneCamera) {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display)
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_DISPLAY",
                                    "no DISPLAY: run under xvfb-run -a to test rendering");
    SensorSet grid;
    grid.name = "g";
    grid.nu = 20;
    grid.nv = 12;
    std::vector<Rgb> e;
    for (int j = 0; j < grid.nv; ++j)
        for (int i = 0; i < grid.nu; ++i) {
            grid.points.push_back({{0.2 * i, 0.2 * j, 0.8}, {0, 0, 1}});
            e.push_back(Rgb(1.0 + i));
        }
    write_sensors_vtk(path("sensors_g.vts"), grid, e);
    auto black_pixels = [&](const ViewOptions& opt) {
        vtkNew<vtkPNGReader> r;
        r->SetFileName(opt.screenshot.c_str());
        r->Update();
        vtkImageData* img = r->GetOutput();
        int n = 0;
        for (int y = 0; y < opt.height; ++y)
            for (int x = 0; x < opt.width * 85 / 100; ++x) {
                auto* q = static_cast<uint8_t*>(img->GetScalarPointer(x, y, 0));
                n += q[0] < 25 && q[1] < 25 && q[2] < 25;
            }
        return n;
    };
    ViewOptions opt;
    opt.file = path("sensors_g.vts");
    opt.width = 480;
    opt.height = 360;
    opt.screenshot = path("plain.png");
    ASSERT_EQ(run_view(opt), 0);
    const int plain = black_pixels(opt);
    opt.isolux = true;
    opt.screenshot = path("isolux.png");
    ASSERT_EQ(run_view(opt), 0);
    const int lines = black_pixels(opt);
    std::printf("black pixels: %d without isolux lines, %d with\n", plain, lines);
    EXPECT_EQ(plain, 0);
    EXPECT_GT(lines, 200);

    {
        std::ofstream f(path("scene.json"));
        f << R"({"radsim": 1, "name": "v", "materials": {"m": {"reflectance": 0.5}},
          "surfaces": [{"polygon": [[0,0,0],[4,0,0],[4,4,0],[0,4,0]], "material": "m"}],
          "cameras": {"top": {"eye": [1.9, 1.1, 6], "target": [1.9, 1.1, 0.8], "up": [0, 1, 0],
                              "fov_deg": 60}}})";
    }
    opt.isolux = false;
    opt.scene = path("scene.json");
    opt.camera = "top";
    opt.screenshot = path("top.png");
    ASSERT_EQ(run_view(opt), 0);
    {
        // Straight down on the grid's centre: the centre pixel of the model's
        // viewport shows a sensor, not the background.
        vtkNew<vtkPNGReader> r;
        r->SetFileName(opt.screenshot.c_str());
        r->Update();
        auto* q = static_cast<uint8_t*>(r->GetOutput()->GetScalarPointer(480 * 43 / 100, 180, 0));
        auto* corner = static_cast<uint8_t*>(r->GetOutput()->GetScalarPointer(1, 358, 0));
        EXPECT_FALSE(q[0] == corner[0] && q[1] == corner[1] && q[2] == corner[2]);
    }
    opt.camera = "side";
    opt.screenshot = path("side.png");
    EXPECT_EQ(run_view(opt), 2);
    EXPECT_FALSE(std::filesystem::exists(opt.screenshot));
}

TEST_F(ViewerTest, ABadRangeIsAnInputError) {
    ViewOptions opt;
    opt.file = write_test_vtp();
    opt.screenshot = path("shot.png");
    for (const std::vector<double>& range : {std::vector<double>{5, 1}, std::vector<double>{1}}) {
        opt.range = range;
        testing::internal::CaptureStderr();
        EXPECT_EQ(run_view(opt), 2);
        const std::string err = testing::internal::GetCapturedStderr();
        EXPECT_EQ(err.rfind("radsim view: --range ", 0), 0u) << err;
        EXPECT_EQ(err.find('\n'), err.size() - 1) << "one line: " << err;
    }
    EXPECT_FALSE(fs::exists(opt.screenshot));
}

TEST_F(ViewerTest, ViewerScreenshot) {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display)
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_DISPLAY",
                                    "no DISPLAY: run under xvfb-run -a to test rendering");
    ViewOptions opt;
    opt.file = write_test_vtp();
    opt.screenshot = path("shot.png");
    opt.width = 480;
    opt.height = 360;
    opt.edges = true;
    ASSERT_EQ(run_view(opt), 0);
    EXPECT_EQ(files(), (std::set<std::string>{"patches.vtp", "shot.png"}));

    vtkNew<vtkPNGReader> r;
    r->SetFileName(opt.screenshot.c_str());
    r->Update();
    vtkImageData* img = r->GetOutput();
    int dims[3];
    img->GetDimensions(dims);
    ASSERT_EQ(dims[0], opt.width);
    ASSERT_EQ(dims[1], opt.height);
    ASSERT_GE(img->GetNumberOfScalarComponents(), 3);
    auto pixel = [&](int x, int y) {
        auto* p = static_cast<uint8_t*>(img->GetScalarPointer(x, y, 0));
        return (int(p[0]) << 16) | (int(p[1]) << 8) | int(p[2]);
    };
    std::set<int> all, bar;
    for (int y = 0; y < dims[1]; ++y)
        for (int x = 0; x < dims[0]; ++x) {
            all.insert(pixel(x, y));
            if (x > dims[0] * 85 / 100) bar.insert(pixel(x, y));
        }
    EXPECT_GT(all.size(), 1u) << "a single flat colour";
    // The colour bar (right edge) shows the 256-entry table: many distinct colours.
    EXPECT_GT(bar.size(), 64u);
    // The camera looks at the model's centre, inside patch 2: not the background.
    EXPECT_NE(pixel(dims[0] / 2, dims[1] / 2), pixel(1, dims[1] - 2));
}

// Back faces under --backfaces: the viewer looks from above (frame_model), so
// a square facing down is seen from behind. Culled by default (the pixel at
// the centre is the background), magenta with --backfaces; a two-sided
// square's front, which lies on its twin's back, still shows its own colour.
TEST_F(ViewerTest, BackFacesInTheirOwnColour) {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display)
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_DISPLAY",
                                    "no DISPLAY: run under xvfb-run -a to test rendering");
    auto centre = [&](bool twin, bool backfaces, bool edges) {
        const PatchMesh m = square_facing_down(twin);
        ViewOptions opt;
        opt.file = path("square.vtp");
        write_patches_vtp(opt.file, m, std::vector<Rgb>(m.size(), Rgb(3.0)),
                          std::vector<Rgb>(m.size(), Rgb(6.0)));
        opt.screenshot = path("square.png");
        opt.width = 320;
        opt.height = 240;
        opt.backfaces = backfaces;
        opt.edges = edges;
        EXPECT_EQ(run_view(opt), 0);
        vtkNew<vtkPNGReader> r;
        r->SetFileName(opt.screenshot.c_str());
        r->Update();
        vtkImageData* img = r->GetOutput();
        int dims[3];
        img->GetDimensions(dims);
        // The model's viewport is the left 86%: near its centre, off the square's
        // diagonal (an edge between its triangles with --edges).
        auto* p =
            static_cast<uint8_t*>(img->GetScalarPointer(dims[0] * 43 / 100 - 20, dims[1] / 2, 0));
        return std::make_tuple(int(p[0]), int(p[1]), int(p[2]));
    };
    const auto magenta =
        std::make_tuple(int(255 * kBackFaceColour[0]), int(255 * kBackFaceColour[1]),
                        int(255 * kBackFaceColour[2]));
    EXPECT_EQ(centre(false, true, false), magenta);
    EXPECT_EQ(centre(false, true, true), magenta) << "with the patch edges";
    const auto culled = centre(false, false, false);
    EXPECT_NE(culled, magenta);
    // Culled: the dark grey-blue background, (54, 56, 66) at mid-height.
    EXPECT_LT(std::max({std::get<0>(culled), std::get<1>(culled), std::get<2>(culled)}), 100);
    const auto two_sided = centre(true, true, false);
    EXPECT_NE(two_sided, magenta) << "a two-sided surface's front shows through its twin's back";
    EXPECT_NE(two_sided, culled);
}

// A y-up model (a floor in the xz plane facing +y): the default z-up view
// looks at it from below (+y is "back" there: culled, the background);
// --up y looks down on it and shows its colour. --up x is refused.
TEST_F(ViewerTest, AYUpModelIsSeenFromAboveWithUpY) {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display)
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_DISPLAY",
                                    "no DISPLAY: run under xvfb-run -a to test rendering");
    PatchMesh m = square_facing_down(false);
    // (x, y, z) -> (x, -z, y): the normal -z becomes +y.
    for (Vec3& v : m.positions) v = Vec3(v.x, -v.z, v.y);
    for (Vec3& n : m.normal) n = Vec3(n.x, -n.z, n.y);
    for (Vec3& c : m.centroid) c = Vec3(c.x, -c.z, c.y);
    ASSERT_NEAR(m.normal[0].y, 1.0, 1e-12);
    ViewOptions opt;
    opt.file = path("floor.vtp");
    write_patches_vtp(opt.file, m, std::vector<Rgb>(m.size(), Rgb(3.0)),
                      std::vector<Rgb>(m.size(), Rgb(6.0)));
    opt.width = 320;
    opt.height = 240;
    auto centre_brightness = [&](const std::string& up) {
        opt.up = up;
        opt.screenshot = path("floor_" + up + ".png");
        EXPECT_EQ(run_view(opt), 0) << up;
        vtkNew<vtkPNGReader> r;
        r->SetFileName(opt.screenshot.c_str());
        r->Update();
        auto* p =
            static_cast<uint8_t*>(r->GetOutput()->GetScalarPointer(320 * 43 / 100 - 20, 120, 0));
        return std::max({int(p[0]), int(p[1]), int(p[2])});
    };
    EXPECT_LT(centre_brightness("z"), 100) << "seen from below: culled";
    EXPECT_GT(centre_brightness("y"), 100) << "seen from above: the floor's colour";
    opt.up = "x";
    opt.screenshot = path("floor_x.png");
    EXPECT_EQ(run_view(opt), 2);
    EXPECT_FALSE(std::filesystem::exists(opt.screenshot));
}

// The benchmarks' log-log chart: a PNG of the asked size with the series'
// colours in it, or (without a display) a reason and no file.
TEST_F(ViewerTest, LogLogChartPng) {
    ChartSpec spec{"error against time", "wall time (s)", "relative RMS error", {}, 640, 400};
    spec.series.push_back({"fast", {0.1, 1, 10}, {0.1, 0.01, 0.001}});
    spec.series.push_back({"slow", {1, 10, 100}, {0.2, 0.05, 0.02}});
    spec.series.push_back({"solvers", {2, 3}, {0.003, 0.004}, true});
    const std::string png = path("chart.png");
    if (!std::getenv("DISPLAY") || !*std::getenv("DISPLAY")) {
        EXPECT_NE(write_loglog_chart(png, spec), "");
        EXPECT_TRUE(files().empty());
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_DISPLAY",
                                    "no DISPLAY: run under xvfb-run -a to test rendering");
    }
    ASSERT_EQ(write_loglog_chart(png, spec), "");
    vtkNew<vtkPNGReader> r;
    r->SetFileName(png.c_str());
    r->Update();
    int dims[3];
    r->GetOutput()->GetDimensions(dims);
    EXPECT_EQ(dims[0], 640);
    EXPECT_EQ(dims[1], 400);
    // The first two series' colours (Okabe-Ito blue and vermilion) are drawn.
    std::set<int> colours;
    for (int y = 0; y < dims[1]; ++y)
        for (int x = 0; x < dims[0]; ++x) {
            auto* p = static_cast<uint8_t*>(r->GetOutput()->GetScalarPointer(x, y, 0));
            colours.insert((int(p[0]) << 16) | (int(p[1]) << 8) | int(p[2]));
        }
    EXPECT_TRUE(colours.count((0 << 16) | (114 << 8) | 178));
    EXPECT_TRUE(colours.count((213 << 16) | (94 << 8) | 0));
}
