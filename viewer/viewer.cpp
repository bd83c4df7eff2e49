// `radsim view`: reads a patches.vtp and shows one cell array in false colour,
// in a window (trackball camera, click a patch to print its values) or as an
// offscreen screenshot.
//
// Debian's VTK 9.1 renders through X only and aborts the process when no X
// display is reachable, even offscreen (shared/notes/dependencies.md), so
// run_view checks for a display before it creates any render window.
#include "viewer/viewer.h"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellDataToPointData.h>
#include <vtkCommand.h>
#include <vtkContourFilter.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkLabeledContourMapper.h>
#include <vtkLogger.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkStaticCellLocator.h>
#include <vtkStringOutputWindow.h>
#include <vtkStripper.h>
#include <vtkStructuredGrid.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLStructuredGridReader.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "core/vec.h"
#include "viewer/colour_range.h"
#include "viewer/display.h"
#include "viewer/sensor_cells.h"
#include "viewer/vtk_output.h"

// Last: Xlib defines macros (None, Bool, Status, ...) that clash with VTK headers.
#include <X11/Xlib.h>
#include <unistd.h>

namespace radsim {

namespace {

// ---------------------------------------------------------------- reading

// Routes VTK's error and warning text into a string for the lifetime of the
// object, so that a bad file yields our one-line message, not VTK's pages.
// VTK 9.1 prints each message twice over: through vtkLogger to stderr and
// through the vtkOutputWindow, so both are redirected.
class CaptureVtkOutput {
  public:
    CaptureVtkOutput()
        : previous_(vtkOutputWindow::GetInstance()),
          stderr_verbosity_(vtkLogger::GetCurrentVerbosityCutoff()) {
        vtkOutputWindow::SetInstance(capture_);
        vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
    }
    ~CaptureVtkOutput() {
        vtkLogger::SetStderrVerbosity(stderr_verbosity_);
        vtkOutputWindow::SetInstance(previous_);
    }
    CaptureVtkOutput(const CaptureVtkOutput&) = delete;
    CaptureVtkOutput& operator=(const CaptureVtkOutput&) = delete;
    // The first VTK error, without its "ERROR: In file, line N" header and
    // "vtkClass (0x...): " prefix; empty when VTK reported none (warnings
    // alone do not make a file unreadable).
    std::string first_error() const {
        const std::string text = capture_->GetOutput();
        size_t at = text.find("ERROR: In ");
        if (at == std::string::npos) return "";
        size_t line = text.find('\n', at);
        if (line == std::string::npos) return "VTK reported an error";
        std::string msg = text.substr(line + 1, text.find('\n', line + 1) - line - 1);
        size_t colon = msg.find("): ");
        if (colon != std::string::npos) msg = msg.substr(colon + 3);
        return msg.empty() ? "VTK reported an error" : msg;
    }

  private:
    vtkSmartPointer<vtkOutputWindow> previous_;
    vtkLogger::Verbosity stderr_verbosity_;
    vtkNew<vtkStringOutputWindow> capture_;
};

// VTK trusts a file's connectivity and array lengths; a vertex id past the
// points or a short array would make the renderer read out of bounds. Empty
// when the data are consistent, else what is wrong.
std::string check_consistent(vtkPolyData* poly) {
    const double npoints = double(poly->GetNumberOfPoints());
    for (vtkCellArray* cells :
         {poly->GetVerts(), poly->GetLines(), poly->GetPolys(), poly->GetStrips()}) {
        vtkDataArray* ids = cells ? cells->GetConnectivityArray() : nullptr;
        if (!ids || ids->GetNumberOfTuples() == 0) continue;
        double range[2];
        ids->GetRange(range, 0);
        if (range[0] < 0 || range[1] >= npoints)
            return "a cell uses vertex " +
                   std::to_string(int64_t(range[0] < 0 ? range[0] : range[1])) + " of " +
                   std::to_string(int64_t(npoints)) + " points";
    }
    vtkCellData* cd = poly->GetCellData();
    for (int i = 0; i < cd->GetNumberOfArrays(); ++i) {
        vtkAbstractArray* a = cd->GetAbstractArray(i);
        if (a && a->GetNumberOfTuples() != poly->GetNumberOfCells())
            return std::string("cell array '") + (a->GetName() ? a->GetName() : "?") + "' has " +
                   std::to_string(a->GetNumberOfTuples()) + " values for " +
                   std::to_string(poly->GetNumberOfCells()) + " cells";
    }
    return "";
}

// Reads a VTK XML file of the `kind` Reader reads, its errors captured: the
// data, or null with the reason in `why`.
template <class Reader, class Data>
vtkSmartPointer<Data> read_xml(const std::string& path, const char* kind, std::string& why) {
    CaptureVtkOutput quiet;
    vtkNew<Reader> reader;
    if (!reader->CanReadFile(path.c_str())) {
        why = std::string("not a VTK XML ") + kind + " file";
        return nullptr;
    }
    reader->SetFileName(path.c_str());
    reader->Update();
    const std::string message = quiet.first_error();
    if (reader->GetErrorCode() != 0 || !message.empty()) {
        why = message.empty() ? "the file is damaged" : message;
        return nullptr;
    }
    return reader->GetOutput();
}

// Reads a .vtp, or returns null with the reason in `why`.
vtkSmartPointer<vtkPolyData> read_vtp(const std::string& path, std::string& why) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        why = "no such file";
        return nullptr;
    }
    if (!std::filesystem::is_regular_file(path, ec)) {
        why = "not a regular file";
        return nullptr;
    }
    if (!std::ifstream(path, std::ios::binary)) {
        why = std::strerror(errno);
        return nullptr;
    }
    vtkSmartPointer<vtkPolyData> poly =
        read_xml<vtkXMLPolyDataReader, vtkPolyData>(path, "PolyData (.vtp)", why);
    if (!poly) return nullptr;
    if (poly->GetNumberOfCells() == 0) {
        why = "it has no cells to show";
        return nullptr;
    }
    why = check_consistent(poly);
    return why.empty() ? poly : nullptr;
}

// What `radsim view` shows of a file: a patches.vtp as it is; the sensor
// files `solve` writes (sensors_<set>.vts grids, .vtp point sets) as a
// rectangle per sensor point (sensor_cells.h).
// *grid_out (when given) gains a grid file's grid, for its isolux lines.
vtkSmartPointer<vtkPolyData> read_view_file(
    const std::string& path, std::string& why,
    vtkSmartPointer<vtkStructuredGrid>* grid_out = nullptr) {
    const bool grid = path.size() > 4 && path.compare(path.size() - 4, 4, ".vts") == 0;
    if (grid) {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) {
            why = std::filesystem::exists(path, ec) ? "not a regular file" : "no such file";
            return nullptr;
        }
        vtkSmartPointer<vtkStructuredGrid> g =
            read_xml<vtkXMLStructuredGridReader, vtkStructuredGrid>(path, "StructuredGrid (.vts)",
                                                                    why);
        if (grid_out) *grid_out = g;
        return g ? grid_sensor_cells(g, why) : nullptr;
    }
    vtkSmartPointer<vtkPolyData> poly = read_vtp(path, why);
    if (poly && poly->GetNumberOfPolys() == 0 && poly->GetNumberOfVerts() > 0)
        return point_sensor_cells(poly, why);
    return poly;
}

std::string array_names(vtkCellData* cd) {
    std::string names;
    for (int i = 0; i < cd->GetNumberOfArrays(); ++i) {
        const char* n = cd->GetArrayName(i);
        if (!n) continue;
        if (!names.empty()) names += ", ";
        names += n;
    }
    return names.empty() ? "none" : names;
}

// ---------------------------------------------------------------- display

// The same view, as a command that works without a screen.
std::string xvfb_hint(const ViewOptions& opt) {
    std::string cmd = "xvfb-run -a radsim view " + opt.file;
    if (opt.array != "lux") cmd += " --array " + opt.array;
    cmd += " --screenshot " + (opt.screenshot.empty() ? std::string("view.png") : opt.screenshot);
    return cmd;
}

// ---------------------------------------------------------------- colours

// Unit of a patches.vtp array (interface.md, "What solve writes").
std::string unit_of(const std::string& array) {
    if (array == "lux") return "lux";
    if (array == "radiosity" || array == "irradiance" || array == "emission") return "W/m²";
    if (array == "area") return "m²";
    return "";
}

// Scalar-bar title: the array and, on a second line to fit the bar's width,
// its unit; |name| for the magnitude of a vector.
std::string bar_title(const std::string& array, int components) {
    std::string t = components > 1 ? "|" + array + "|" : array;
    std::string unit = unit_of(array);
    if (unit.empty() || unit == array) return t;
    return t + "\n(" + unit + ")";
}

// The value a tuple is coloured by: itself, or the Euclidean magnitude of a
// vector (VTK's VectorModeToMagnitude).
double colour_value(vtkDataArray* a, vtkIdType i) {
    const int nc = a->GetNumberOfComponents();
    if (nc == 1) return a->GetComponent(i, 0);
    double s = 0;
    for (int c = 0; c < nc; ++c) s += a->GetComponent(i, c) * a->GetComponent(i, c);
    return std::sqrt(s);
}

// Google's Turbo colour map (Mikhailov 2019), by its published degree-5
// polynomial fit: a rainbow of even lightness steps, close to the false-colour
// scales lighting analysts know (Radiance's falsecolor).
void turbo(double x, double rgb[3]) {
    const double r =
        0.13572138 +
        x * (4.61539260 +
             x * (-42.66032258 + x * (132.13108234 + x * (-152.94239396 + x * 59.28637943))));
    const double g =
        0.09140261 + x * (2.19418839 + x * (4.84296658 + x * (-14.18503333 +
                                                              x * (4.27729857 + x * 2.82956604))));
    const double b =
        0.10667330 +
        x * (12.64194608 +
             x * (-60.58204836 + x * (110.36276771 + x * (-89.90310912 + x * 27.34824973))));
    rgb[0] = std::clamp(r, 0.0, 1.0);
    rgb[1] = std::clamp(g, 0.0, 1.0);
    rgb[2] = std::clamp(b, 0.0, 1.0);
}

// A lookup table over the range asked for, or the automatic one
// (colour_range.h: area-weighted percentiles of the cells, weighted by the
// cell array "area" where the file has one); log10 when asked and the data allow.
vtkSmartPointer<vtkLookupTable> make_lookup_table(vtkDataArray* a, vtkDataArray* area,
                                                  const ViewOptions& opt) {
    ColourRange range;
    if (opt.range.size() == 2) {
        range.lo = opt.range[0];
        range.hi = opt.range[1];
        range.log_scale = opt.log_scale;
        range.fixed = true;
    } else {
        std::vector<double> values(size_t(a->GetNumberOfTuples())), weights;
        for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
            values[size_t(i)] = colour_value(a, i);
        if (area && area->GetNumberOfTuples() == a->GetNumberOfTuples() &&
            area->GetNumberOfComponents() == 1)
            for (vtkIdType i = 0; i < area->GetNumberOfTuples(); ++i)
                weights.push_back(area->GetComponent(i, 0));
        range = automatic_colour_range(values, weights, opt.log_scale);
        if (opt.log_scale && !range.log_scale)
            std::fprintf(stderr, "radsim view: '%s' has no positive values; using a linear scale\n",
                         a->GetName());
    }
    const std::string unit = unit_of(opt.array);
    std::printf(
        "radsim view: colour range %.4g to %.4g%s%s (%s)\n", range.lo, range.hi,
        unit.empty() || unit == opt.array ? "" : " ",
        unit.empty() || unit == opt.array ? "" : unit.c_str(),
        range.fixed ? "--range" : "automatic: 1% to 99.5% of the area; --range MIN,MAX fixes it");
    const bool log_scale = range.log_scale;
    const double lo = range.lo, hi = range.hi;

    auto lut = vtkSmartPointer<vtkLookupTable>::New();
    const int n = 256;
    lut->SetNumberOfTableValues(n);
    for (int i = 0; i < n; ++i) {
        double c[3];
        turbo(double(i) / (n - 1), c);
        lut->SetTableValue(i, c[0], c[1], c[2], 1.0);
    }
    if (log_scale) lut->SetScaleToLog10();
    lut->SetTableRange(lo, hi);
    lut->SetNanColor(0.5, 0.5, 0.5, 1.0);
    if (a->GetNumberOfComponents() > 1) lut->SetVectorModeToMagnitude();
    return lut;
}

// ---------------------------------------------------------------- picking

// Ray–triangle intersection seen from the front only (Möller & Trumbore, "Fast,
// minimum storage ray-triangle intersection", JGT 1997, with culling), or from
// either side when `both_sides`: the ray parameter t of the hit, or -1. det > 0
// exactly when the ray meets the counter-clockwise (front) side.
double hit_front(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c,
                 bool both_sides = false) {
    const Vec3 e1 = b - a, e2 = c - a, p = cross(d, e2);
    const double det = dot(e1, p);
    if (!(both_sides ? det != 0 : det > 0) || !std::isfinite(det)) return -1;
    const Vec3 s = o - a, q = cross(s, e1);
    const double u = dot(s, p) / det, v = dot(d, q) / det;
    if (u < 0 || v < 0 || u + v > 1) return -1;
    return dot(e2, q) / det;
}

// The patch under display point (x, y), or -1: the nearest *front-facing*
// triangle on the eye ray (of either side where back faces are shown). Back
// faces are culled in the view (build_scene), so a plain vtkCellPicker would
// return the invisible wall in front of a room's interior; we test the
// locator's candidate cells along the ray ourselves.
vtkIdType pick_patch(vtkRenderer* ren, vtkStaticCellLocator* locator, vtkPolyData* poly, int x,
                     int y, double hit[3], bool both_sides) {
    double ray[2][3];
    for (int k = 0; k < 2; ++k) {  // display depth 0 = near plane, 1 = far plane
        ren->SetDisplayPoint(x, y, k);
        ren->DisplayToWorld();
        const double* w = ren->GetWorldPoint();
        for (int c = 0; c < 3; ++c) ray[k][c] = w[c] / w[3];
    }
    const Vec3 o{ray[0][0], ray[0][1], ray[0][2]};
    const Vec3 d = Vec3{ray[1][0], ray[1][1], ray[1][2]} - o;

    vtkNew<vtkIdList> cells;
    locator->FindCellsAlongLine(ray[0], ray[1], 0.0, cells);
    vtkIdType best = -1;
    double best_t = std::numeric_limits<double>::infinity();
    for (vtkIdType k = 0; k < cells->GetNumberOfIds(); ++k) {
        const vtkIdType cell = cells->GetId(k);
        vtkIdType npts = 0;
        const vtkIdType* ids = nullptr;
        poly->GetCellPoints(cell, npts, ids);
        if (npts != 3) continue;
        Vec3 v[3];
        for (int i = 0; i < 3; ++i) {
            double p[3];
            poly->GetPoint(ids[i], p);
            v[i] = {p[0], p[1], p[2]};
        }
        const double t = hit_front(o, d, v[0], v[1], v[2], both_sides);
        if (t >= 0 && t < best_t) {
            best_t = t;
            best = cell;
        }
    }
    if (best >= 0) {
        const Vec3 h = o + d * best_t;
        hit[0] = h.x, hit[1] = h.y, hit[2] = h.z;
    }
    return best;
}

// One line on stdout: the patch id, where it was hit, and every cell array's value.
void print_patch(vtkPolyData* poly, vtkIdType cell, const double hit[3]) {
    std::string line = "patch " + std::to_string(cell);
    char buf[160];
    std::snprintf(buf, sizeof buf, " at (%.4g, %.4g, %.4g):", hit[0], hit[1], hit[2]);
    line += buf;
    vtkCellData* cd = poly->GetCellData();
    for (int i = 0; i < cd->GetNumberOfArrays(); ++i) {
        vtkDataArray* a = cd->GetArray(i);
        if (!a || !a->GetName()) continue;
        line += std::string(i ? ", " : " ") + a->GetName() + " ";
        const int nc = a->GetNumberOfComponents();
        for (int c = 0; c < nc; ++c) {
            std::snprintf(buf, sizeof buf, "%s%.5g", c == 0 ? (nc > 1 ? "(" : "") : ", ",
                          a->GetComponent(cell, c));
            line += buf;
        }
        if (nc > 1) line += ")";
        const std::string unit = unit_of(a->GetName());
        if (!unit.empty() && unit != a->GetName()) line += " " + unit;
    }
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
}

// Left click (press and release without a drag, which the trackball style
// turns into a rotation) prints the patch under the cursor.
struct PickState {
    vtkRenderer* renderer = nullptr;
    vtkPolyData* poly = nullptr;
    vtkSmartPointer<vtkStaticCellLocator> locator;
    int press[2] = {0, 0};
    vtkActor* backs = nullptr;  // the back faces' actor (shown or not)
};

void on_left_button(vtkObject* caller, unsigned long event, void* client, void*) {
    auto* iren = static_cast<vtkRenderWindowInteractor*>(caller);
    auto* st = static_cast<PickState*>(client);
    const int* pos = iren->GetEventPosition();
    if (event == vtkCommand::LeftButtonPressEvent) {
        st->press[0] = pos[0];
        st->press[1] = pos[1];
        return;
    }
    if (std::abs(pos[0] - st->press[0]) > 3 || std::abs(pos[1] - st->press[1]) > 3) return;
    if (!st->renderer->IsInViewport(pos[0], pos[1])) return;  // a click on the colour bar
    if (!st->locator) {  // built on the first click, not at start-up
        st->locator = vtkSmartPointer<vtkStaticCellLocator>::New();
        st->locator->SetDataSet(st->poly);
        st->locator->BuildLocator();
    }
    double hit[3];
    const vtkIdType cell = pick_patch(st->renderer, st->locator, st->poly, pos[0], pos[1], hit,
                                      st->backs && st->backs->GetVisibility());
    if (cell >= 0) print_patch(st->poly, cell, hit);
}

// Key b shows or hides the back faces.
void on_key(vtkObject* caller, unsigned long, void* client, void*) {
    auto* iren = static_cast<vtkRenderWindowInteractor*>(caller);
    auto* st = static_cast<PickState*>(client);
    const char* key = iren->GetKeySym();
    if (!key || std::strcmp(key, "b") != 0 || !st->backs) return;
    st->backs->SetVisibility(!st->backs->GetVisibility());
    iren->GetRenderWindow()->Render();
}

// ---------------------------------------------------------------- scene

// The model's viewport and the colour bar's, side by side, so the bar never
// covers the model.
constexpr double kBarViewport = 0.86;

void set_background(vtkRenderer* ren) {
    ren->GradientBackgroundOn();
    ren->SetBackground(0.12, 0.12, 0.14);   // bottom
    ren->SetBackground2(0.30, 0.32, 0.38);  // top
}

// Fills `ren` with the coloured mesh and `bar_ren` with its colour bar;
// returns the actor of the back faces (visible under opt.backfaces).
vtkSmartPointer<vtkActor> build_scene(vtkRenderer* ren, vtkRenderer* bar_ren, vtkPolyData* poly,
                                      vtkDataArray* array, const ViewOptions& opt,
                                      double range[2]) {
    auto lut = make_lookup_table(array, poly->GetCellData()->GetArray("area"), opt);
    lut->GetTableRange(range);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(poly);
    mapper->SetScalarModeToUseCellFieldData();
    mapper->SelectColorArray(opt.array.c_str());
    mapper->SetColorModeToMapScalars();
    mapper->SetLookupTable(lut);
    mapper->UseLookupTableScalarRangeOn();
    mapper->ScalarVisibilityOn();
    // Behind the isolux lines that lie on it.
    mapper->SetResolveCoincidentTopologyToPolygonOffset();
    mapper->SetRelativeCoincidentTopologyPolygonOffsetParameters(1, 1);

    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    vtkProperty* prop = actor->GetProperty();
    // Unlit, so that a patch's colour is exactly its value on the colour bar.
    prop->LightingOff();
    // Patches reflect from the front only; culling the backs turns a closed
    // room seen from outside into a cut-away of its interior.
    prop->BackfaceCullingOn();
    if (opt.edges) {
        prop->EdgeVisibilityOn();
        prop->SetEdgeColor(0.1, 0.1, 0.1);
        prop->SetLineWidth(1.0);
    }
    ren->AddActor(actor);

    // The back faces, one flat colour, in an actor of their own that culls the
    // fronts (a backface property would take the scalars' colour too). Pushed
    // back in depth, so that a two-sided surface's front, which lies on its
    // twin's back, wins.
    vtkNew<vtkPolyDataMapper> back_mapper;
    back_mapper->SetInputData(poly);
    back_mapper->ScalarVisibilityOff();
    back_mapper->SetResolveCoincidentTopologyToPolygonOffset();
    back_mapper->SetRelativeCoincidentTopologyPolygonOffsetParameters(2, 2);
    auto backs = vtkSmartPointer<vtkActor>::New();
    backs->SetMapper(back_mapper);
    vtkProperty* back_prop = backs->GetProperty();
    back_prop->LightingOff();
    back_prop->FrontfaceCullingOn();
    back_prop->SetColor(kBackFaceColour[0], kBackFaceColour[1], kBackFaceColour[2]);
    if (opt.edges) {
        back_prop->EdgeVisibilityOn();
        back_prop->SetEdgeColor(0.1, 0.1, 0.1);
        back_prop->SetLineWidth(1.0);
    }
    backs->SetVisibility(opt.backfaces);
    ren->AddActor(backs);

    vtkNew<vtkScalarBarActor> bar;
    bar->SetLookupTable(lut);
    bar->SetTitle(bar_title(opt.array, array->GetNumberOfComponents()).c_str());
    bar->SetNumberOfLabels(opt.log_scale ? 7 : 6);
    bar->SetLabelFormat("%.4g");
    bar->SetMaximumNumberOfColors(256);
    bar->SetPosition(0.04, 0.06);  // in bar_ren's viewport
    bar->SetWidth(0.92);
    bar->SetHeight(0.86);
    bar->UnconstrainedFontSizeOn();
    bar->SetVerticalTitleSeparation(14);
    bar->GetTitleTextProperty()->SetFontSize(18);
    bar->GetTitleTextProperty()->BoldOff();
    bar->GetTitleTextProperty()->ItalicOff();
    bar->GetTitleTextProperty()->ShadowOff();
    bar->GetLabelTextProperty()->SetFontSize(14);
    bar->GetLabelTextProperty()->ItalicOff();
    bar->GetLabelTextProperty()->ShadowOff();
    bar_ren->AddActor2D(bar);

    ren->SetViewport(0, 0, kBarViewport, 1);
    bar_ren->SetViewport(kBarViewport, 0, 1, 1);
    bar_ren->InteractiveOff();  // the trackball moves the model's camera only
    set_background(ren);
    set_background(bar_ren);
    return backs;
}

// Isolux lines (issue 20): contours of the array at contour_levels across
// the colour range, black and labelled with their values. A sensor grid's
// come from its points' values (the grid the solve wrote); a patch mesh's
// from its cells' values averaged to the vertices.
void add_isolux(vtkRenderer* ren, vtkPolyData* poly, vtkStructuredGrid* grid,
                const ViewOptions& opt, const double range[2]) {
    const std::vector<double> levels =
        contour_levels(range[0], range[1], opt.log_scale && range[0] > 0);
    if (levels.empty()) return;
    vtkSmartPointer<vtkDataSet> source;
    if (grid && grid->GetPointData()->GetArray(opt.array.c_str())) {
        source = grid;
    } else {
        vtkNew<vtkCellDataToPointData> to_points;
        to_points->SetInputData(poly);
        to_points->Update();
        source = to_points->GetOutput();
    }
    vtkNew<vtkContourFilter> contours;
    contours->SetInputData(source);
    contours->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS,
                                     opt.array.c_str());
    contours->ComputeScalarsOn();
    for (size_t k = 0; k < levels.size(); ++k) contours->SetValue(int(k), levels[k]);
    vtkNew<vtkStripper> lines;  // polylines, which the labelled mapper wants
    lines->SetInputConnection(contours->GetOutputPort());
    lines->Update();
    if (lines->GetOutput()->GetNumberOfLines() == 0) return;
    vtkNew<vtkTextProperty> text;
    text->SetColor(0, 0, 0);
    text->SetFontSize(14);
    text->BoldOn();
    vtkNew<vtkLabeledContourMapper> mapper;
    mapper->SetInputConnection(lines->GetOutputPort());
    mapper->SetTextProperty(text);
    mapper->SetLabelVisibility(true);
    mapper->GetPolyDataMapper()->ScalarVisibilityOff();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(0, 0, 0);
    actor->GetProperty()->SetLineWidth(2);
    actor->GetProperty()->LightingOff();
    ren->AddActor(actor);
}

// The scene's camera `name` for the view (--scene, --camera): its eye,
// target, up and vertical field of view. False, with the message in `why`,
// when the scene or the camera is not there.
bool scene_camera(const ViewOptions& opt, vtkRenderer* ren, std::string& why) {
    try {
        const Scene scene = read_scene_file(opt.scene);
        std::string names;
        for (const Camera& c : scene.cameras) {
            if (c.name == opt.camera) {
                vtkCamera* cam = ren->GetActiveCamera();
                cam->SetPosition(c.eye.x, c.eye.y, c.eye.z);
                cam->SetFocalPoint(c.target.x, c.target.y, c.target.z);
                cam->SetViewUp(c.up.x, c.up.y, c.up.z);
                cam->SetViewAngle(c.fov_deg);
                cam->OrthogonalizeViewUp();
                ren->ResetCameraClippingRange();
                return true;
            }
            names += (names.empty() ? "" : ", ") + c.name;
        }
        why = opt.scene + ": cameras." + opt.camera +
              ": no such camera (the scene has: " + (names.empty() ? std::string("none") : names) +
              ")";
    } catch (const InputError& e) {
        why = e.what();
    }
    return false;
}

// A 3/4 view from above (z up, as in the scene file's cameras; y up under
// --up y, as many OBJ exports are): looking from the front-left, 30° above
// the horizon, framing the whole model.
void frame_model(vtkRenderer* ren, vtkPolyData* poly, bool y_up) {
    double b[6];
    poly->GetBounds(b);
    const double c[3] = {(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2};
    const double az = -35.0 * kPi / 180, el = 30.0 * kPi / 180;
    // The horizontal offsets (right, back) and the height, along the axes.
    const double h1 = std::sin(az) * std::cos(el), h2 = -std::cos(az) * std::cos(el),
                 up = std::sin(el);
    vtkCamera* cam = ren->GetActiveCamera();
    cam->SetFocalPoint(c);
    if (y_up) {
        // x right, y up, z towards the viewer (right-handed): the front is +z.
        cam->SetPosition(c[0] + h1, c[1] + up, c[2] - h2);
        cam->SetViewUp(0, 1, 0);
    } else {
        cam->SetPosition(c[0] + h1, c[1] + h2, c[2] + up);
        cam->SetViewUp(0, 0, 1);
    }
    ren->ResetCamera();  // keeps the direction, fits the bounding sphere
    ren->ResetCameraClippingRange();
}

int screenshot(vtkRenderWindow* win, const ViewOptions& opt) {
    win->SetOffScreenRendering(1);
    win->Render();
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(win);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    grab->Update();
    vtkImageData* img = grab->GetOutput();
    int dims[3];
    img->GetDimensions(dims);
    auto* px = vtkUnsignedCharArray::SafeDownCast(img->GetPointData()->GetScalars());
    if (!px || px->GetNumberOfComponents() != 3) {
        std::fprintf(stderr, "%s: cannot write the screenshot (no image from the renderer)\n",
                     opt.screenshot.c_str());
        return 1;
    }
    // vtkImageData is bottom-up; write_png wants row 0 at the top.
    const int w = dims[0], h = dims[1];
    const size_t row = size_t(w) * 3;
    std::vector<uint8_t> rgb(row * size_t(h));
    const uint8_t* src = px->GetPointer(0);
    for (int y = 0; y < h; ++y)
        std::memcpy(rgb.data() + size_t(y) * row, src + size_t(h - 1 - y) * row, row);
    write_png(opt.screenshot, w, h, rgb);  // through temp_path_for/commit_file
    return 0;
}

int run_view_unchecked(const ViewOptions& opt) {
    std::string why;
    vtkSmartPointer<vtkStructuredGrid> grid;
    vtkSmartPointer<vtkPolyData> poly = read_view_file(opt.file, why, &grid);
    if (!poly) {
        std::fprintf(stderr, "%s: cannot read the file: %s\n", opt.file.c_str(), why.c_str());
        return 2;
    }
    vtkDataArray* array = poly->GetCellData()->GetArray(opt.array.c_str());
    if (!array) {
        std::fprintf(stderr, "%s: no cell array '%s' (available: %s)\n", opt.file.c_str(),
                     opt.array.c_str(), array_names(poly->GetCellData()).c_str());
        return 2;
    }
    if (opt.range.size() == 2) {
        const std::string why = colour_range_problem(opt.range[0], opt.range[1], opt.log_scale);
        if (!why.empty()) {
            std::fprintf(stderr, "radsim view: --range %s\n", why.c_str());
            return 2;
        }
    } else if (!opt.range.empty()) {
        std::fprintf(stderr, "radsim view: --range takes two numbers MIN,MAX\n");
        return 2;
    }
    if (opt.up != "z" && opt.up != "y") {
        std::fprintf(stderr, "radsim view: --up %s: give z or y\n", opt.up.c_str());
        return 2;
    }
    if (opt.camera.empty() != opt.scene.empty()) {
        std::fprintf(stderr, "radsim view: --camera NAME takes the scene it is in: --scene FILE\n");
        return 2;
    }
    if (opt.width <= 0 || opt.height <= 0) {
        std::fprintf(stderr, "radsim view: window size %d x %d is not positive\n", opt.width,
                     opt.height);
        return 2;
    }
    // Without this check VTK would abort the process (no catchable error).
    // Declared before the window, so that it closes after the window is gone.
    const XConnection x;
    if (!x.problem().empty()) {
        std::fprintf(stderr, "radsim view: %s; run it under %s\n", x.problem().c_str(),
                     xvfb_hint(opt).c_str());
        return 2;
    }

    vtkNew<vtkRenderer> ren, bar_ren;
    double range[2];
    const vtkSmartPointer<vtkActor> backs = build_scene(ren, bar_ren, poly, array, opt, range);
    if (opt.isolux) add_isolux(ren, poly, grid, opt, range);
    frame_model(ren, poly, opt.up == "y");
    if (!opt.camera.empty() && !scene_camera(opt, ren, why)) {
        std::fprintf(stderr, "%s\n", why.c_str());
        return 2;
    }
    vtkNew<vtkRenderWindow> win;
    win->SetDisplayId(x.display());
    win->SetSize(opt.width, opt.height);
    win->StencilCapableOn();  // the isolux labels mask their lines with it
    win->AddRenderer(ren);
    win->AddRenderer(bar_ren);
    if (!opt.screenshot.empty()) return screenshot(win, opt);

    win->SetWindowName(("radsim view: " + opt.file).c_str());
    vtkNew<vtkRenderWindowInteractor> iren;
    iren->SetRenderWindow(win);
    vtkNew<vtkInteractorStyleTrackballCamera> style;
    iren->SetInteractorStyle(style);
    PickState pick;
    pick.renderer = ren;
    pick.poly = poly;
    pick.backs = backs;
    vtkNew<vtkCallbackCommand> on_click;
    on_click->SetCallback(on_left_button);
    on_click->SetClientData(&pick);
    // Passive: called even while the trackball style holds the mouse focus
    // (it grabs it on button-down, and would swallow the release).
    on_click->PassiveObserverOn();
    iren->AddObserver(vtkCommand::LeftButtonPressEvent, on_click);
    iren->AddObserver(vtkCommand::LeftButtonReleaseEvent, on_click);
    vtkNew<vtkCallbackCommand> on_b;
    on_b->SetCallback(on_key);
    on_b->SetClientData(&pick);
    iren->AddObserver(vtkCommand::KeyPressEvent, on_b);
    std::printf(
        "radsim view: drag to rotate, right-drag or wheel to zoom, click a patch to "
        "print its values, b to show back faces (magenta) or not, q to quit\n");
    std::fflush(stdout);
    iren->Initialize();
    win->Render();
    iren->Start();
    return 0;
}

}  // namespace

XConnection::XConnection() {
    const char* name = std::getenv("DISPLAY");
    if (!name || !*name) {
        problem_ = "no X display";
        return;
    }
    Display* dpy = nullptr;
    for (int attempt = 0; attempt < 40 && !dpy; ++attempt) {
        dpy = XOpenDisplay(nullptr);
        if (!dpy) ::usleep(50000);
    }
    if (!dpy) {
        problem_ = std::string("no X display (cannot open '") + name + "')";
        return;
    }
    int opcode = 0, event = 0, error = 0;
    if (!XQueryExtension(dpy, "GLX", &opcode, &event, &error)) {
        XCloseDisplay(dpy);
        problem_ = std::string("the X display '") + name + "' has no OpenGL (GLX)";
        return;
    }
    display_ = dpy;
}

XConnection::~XConnection() {
    if (display_) XCloseDisplay(static_cast<Display*>(display_));
}

int run_view(const ViewOptions& opt) {
    try {
        return run_view_unchecked(opt);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
}

}  // namespace radsim
