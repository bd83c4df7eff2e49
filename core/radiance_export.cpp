#include "core/radiance_export.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/glazing.h"

namespace radsim {

namespace {

// Radiance identifiers may not contain white space.
std::string rad_name(const std::string& s, size_t index) {
    std::string out = "m" + std::to_string(index) + "_";
    for (char c : s)
        out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
    return out;
}

std::ofstream open_out(const std::string& path) {
    std::ofstream f(path);
    if (!f) throw std::runtime_error(path + ": cannot write");
    f << std::setprecision(9);
    return f;
}

// The calcomp file of clear glazing: core/glazing.h's transmittance of a
// pane of index 1.52 at the ray's incidence (Rdot, either side), for the
// slab's constants a_0 and scale.
constexpr const char* kGlazingCal = R"({ radsim: clear glazing, core/glazing.h }
radsim_c = abs(Rdot);
radsim_ct = sqrt(1 - (1 - radsim_c*radsim_c)/(1.52*1.52));
radsim_s = (radsim_c - 1.52*radsim_ct)/(radsim_c + 1.52*radsim_ct);
radsim_p = (radsim_ct - 1.52*radsim_c)/(radsim_ct + 1.52*radsim_c);
radsim_slab(r, a) = (1 - r)*(1 - r)*a/(1 - r*r*a*a);
radsim_pane(a, k) = k*0.5*(radsim_slab(radsim_s*radsim_s, a) + radsim_slab(radsim_p*radsim_p, a));
radsim_tau(a0, k) = if(radsim_c - 1e-9, radsim_pane(a0^(1/radsim_ct), k), 0);
)";

std::string tau_expression(double tau_n) {
    if (!(tau_n > 0)) return "0";
    const GlassSlab g = clear_glass_slab(tau_n);
    std::ostringstream e;
    e << std::setprecision(12) << "radsim_tau(" << g.a0 << "," << g.scale << ")";
    return e.str();
}

}  // namespace

void write_radiance_scene(const Scene& scene, const std::string& path) {
    std::ofstream f = open_out(path);
    f << "# " << scene.name << ", written by radsim for Radiance (oconv, rtrace -I)\n";
    // Black: the back of one-sided surfaces, and faces without a material.
    f << "void plastic radsim_black\n0\n0\n5 0 0 0 0 0\n\n";
    // Clear glazing's transmittance as a function of incidence, in a .cal
    // file beside the .rad, named by its absolute path (rtrace reads it).
    std::string cal;
    for (const Material& mat : scene.materials)
        if (mat.transmits() && cal.empty()) {
            std::filesystem::path p = std::filesystem::absolute(path);
            p.replace_extension(".cal");
            cal = p.string();
            std::ofstream c = open_out(cal);
            c << kGlazingCal;
            if (!c.flush()) throw std::runtime_error(cal + ": write failed");
        }
    std::vector<std::string> names;
    for (size_t m = 0; m < scene.materials.size(); ++m) {
        const Material& mat = scene.materials[m];
        names.push_back(rad_name(mat.name, m));
        if (mat.transmits() || mat.diffuses()) {
            // Glazing (two-sided): Radiance's BRTDfunc with the diffuse
            // reflectance on both faces and either the clear pane's specular
            // transmittance (the .cal) or the diffusing pane's diffuse one.
            const Rgb& r = mat.reflectance;
            const Rgb& td = mat.diffuse_transmittance;
            f << "void BRTDfunc " << names.back() << "\n10 0 0 0 "
              << tau_expression(mat.transmittance.r) << " " << tau_expression(mat.transmittance.g)
              << " " << tau_expression(mat.transmittance.b) << " 0 0 0 "
              << (cal.empty() ? std::string(".") : cal) << "\n0\n9 " << r.r << " " << r.g << " "
              << r.b << " " << r.r << " " << r.g << " " << r.b << " " << td.r << " " << td.g << " "
              << td.b << "\n\n";
            continue;
        }
        if (mat.emits()) {
            // Radiance's light is one-sided (black from behind), as radsim's emitters.
            Rgb L = mat.exitance / M_PI;
            f << "void light " << names.back() << "\n0\n0\n3 " << L.r << " " << L.g << " " << L.b
              << "\n\n";
            continue;
        }
        const Rgb& r = mat.reflectance;
        const std::string front = mat.two_sided ? names.back() : names.back() + "_front";
        f << "void plastic " << front << "\n0\n0\n5 " << r.r << " " << r.g << " " << r.b
          << " 0 0\n\n";
        // One-sided: the plastic where the ray meets the front (Rdot > 0), black
        // behind, through Radiance's mixfunc on the ray's cosine.
        if (!mat.two_sided)
            f << "void mixfunc " << names.back() << "\n4 " << front
              << " radsim_black if(Rdot,1,0) .\n0\n0\n\n";
    }
    size_t k = 0;
    for (const InputPolygon& p : scene.polygons) {
        const std::string& mat = p.material >= 0 ? names[p.material] : std::string("radsim_black");
        f << mat << " polygon p" << k++ << "\n0\n0\n" << 3 * p.vertices.size() << "\n";
        for (const Vec3& v : p.vertices) f << "  " << v.x << " " << v.y << " " << v.z << "\n";
        f << "\n";
    }
    if (!f.flush()) throw std::runtime_error(path + ": write failed");
}

void write_radiance_sensors(const Scene& scene, const std::string& path) {
    std::ofstream f = open_out(path);
    for (const SensorSet& set : scene.sensor_sets)
        for (const SensorPoint& p : set.points)
            f << p.position.x << " " << p.position.y << " " << p.position.z << " " << p.normal.x
              << " " << p.normal.y << " " << p.normal.z << "\n";
    if (!f.flush()) throw std::runtime_error(path + ": write failed");
}

}  // namespace radsim
