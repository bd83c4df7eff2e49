// The scene model: materials, planar input polygons, sensors, cameras and
// settings, in metres. Built by the scene-file reader or directly in code.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/luminaire.h"
#include "core/sky.h"
#include "core/solver_method.h"
#include "core/vec.h"

namespace radsim {

struct Material {
    std::string name;
    Rgb reflectance;  // diffuse, each channel in [0, 1)
    Rgb exitance;     // emitted exitance M = pi L in W/m², resolved from radiance/exitance/flux
    std::optional<Rgb>
        flux;  // emission given as total flux (W) over all surfaces using the material
    // The flux is each surface's, not the total (interface.md "per_surface"):
    // every scene surface item or OBJ group, or OBJ face outside a group.
    bool per_surface = false;
    bool two_sided = false;
    // Clear glazing (core/glazing.h): the normal transmittance, each channel
    // with reflectance + transmittance < 1; zero: opaque. Light crosses it
    // straight on, by the pane's angular transmittance; a transmitting
    // material is two-sided.
    Rgb transmittance;
    bool transmits() const { return !transmittance.is_zero(); }
    // Diffusing glazing ("glazing": "diffuse"): the pane's diffuse
    // transmittance. The irradiance on either face leaves the other face as
    // Lambertian radiosity, times this (B = E + rho H + tau H_other side);
    // rays never cross it. Two-sided. Zero: none (transmittance holds clear glass).
    Rgb diffuse_transmittance;
    bool diffuses() const { return !diffuse_transmittance.is_zero(); }
    bool emits() const { return !exitance.is_zero() || (flux && !flux->is_zero()); }
};

// A planar polygon of the input, front side by the right-hand rule.
struct InputPolygon {
    std::vector<Vec3> vertices;
    int material = -1;
    std::string
        origin;  // where it came from, for messages: "scene.json: surfaces[2]" or "room.obj:14"
    // The surface it is part of, for per-surface flux: its OBJ group
    // ("room.obj: g lamp"); empty: its origin (a scene item, an OBJ face).
    std::string surface = {};  // (initialised: three-field aggregates stay warning-free)
};

struct SensorPoint {
    Vec3 position, normal;  // normal is unit length
};

struct SensorSet {
    std::string name;
    std::vector<SensorPoint> points;
    int nu = 0, nv = 0;  // grid shape, or 0 for a point list
    Vec3 origin, u, v;   // grid frame
};

struct Camera {
    std::string name;
    Vec3 eye, target, up{0, 0, 1};
    double fov_deg = 50;
    int width = 640, height = 480;
};

// Options that the scene's "settings" and the command line share.
struct Settings {
    double max_patch_area = 0.05;       // m²
    bool max_patch_area_given = false;  // by the scene or the command line
    // How the surfaces become patches: a uniform mesh of max_patch_area with a
    // stored form-factor matrix, or a hierarchy refined where the light needs
    // it (solvers/hierarchical/), max_patch_area only capping its input elements.
    bool hierarchical = false;
    SolverMethod solver = SolverMethod::Shooting;
    // The answer's target relative error (pipeline/effort.h: the solver's
    // residual, the rays and, with the error estimate, the patches follow).
    double tolerance = 1e-2;
    bool tolerance_given = false;
    uint64_t seed = 1;
    int threads = 0;  // 0: all cores
    int rays_per_patch =
        0;  // hemisphere rays for form factors; 0: chosen from the tolerance and patch count
    int sensor_rays =
        0;  // gather rays per sensor point; 0: chosen from the tolerance (solvers/effort.h)
    int max_iterations = 100000;
    bool matrix_free =
        false;              // never store the form factors (chosen anyway when they would not fit)
    int refine_passes = 0;  // adaptive subdivision passes where the radiosity varies
    double refine_threshold = 0.2;  // relative luminance step between neighbours that splits them
    // Reverse the input polygons that face away from the light before meshing
    // (meshing/orientation_repair.h).
    bool fix_orientation = false;
    // Estimate the sensors' error by a second solve on coarser patches
    // (pipeline/error_estimate.h): report.json and sensors.csv's lux_error.
    bool error_estimate = true;
};

class Scene {
  public:
    std::string name = "scene";
    std::string source;  // the scene file, or "" when built in code
    // What is wrong with the input but not fatal (one line each, "file: place: what"),
    // printed by the command line and listed in report.json.
    std::vector<std::string> warnings;

    int add_material(Material m);
    int find_material(const std::string& name) const;  // -1 when absent
    void add_polygon(InputPolygon p) { polygons.push_back(std::move(p)); }
    // Six rectangles of an axis-aligned box; inward faces make a room.
    void add_box(const Vec3& lo, const Vec3& hi, int material, bool inward,
                 const std::string& origin);

    // Turns flux emission into exitance by the total area of the polygons that use it.
    void resolve_emission();
    double total_area() const;
    bool glazed() const;     // some material transmits (clear glazing)
    bool diffusing() const;  // some material is diffusing glazing

    std::vector<Material> materials;
    std::vector<InputPolygon> polygons;
    std::vector<SensorSet> sensor_sets;
    std::vector<Camera> cameras;
    std::vector<Luminaire> luminaires;
    double maintenance_factor = 1;   // already in each luminaire's scale; reported
    std::optional<SkySettings> sky;  // daylight (core/sky.h)
    Settings settings;
};

double polygon_area(const std::vector<Vec3>& v);
Vec3 polygon_normal(
    const std::vector<Vec3>& v);  // Newell's method, unit length (zero if degenerate)

}  // namespace radsim
