#include "core/radiance_export.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/box_tree.h"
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

// The sky (core/sky.h) as a brightfunc of the ray's direction, of real
// arguments (arg(n): rayinit.cal names only A1 to A10) 1 the general type
// (0: the overcast formula), 2..6 its (a, b, c, d, e), 7..9 the sun's
// direction, 10 f(Z_s) phi(0), 11 L_z and 12 the ground's luminance, both
// W/(m² sr).
constexpr const char* kSkyCal = R"({ radsim: the sky, core/sky.h }
radsim_cos = Dx*arg(7) + Dy*arg(8) + Dz*arg(9);
radsim_chi = acos(if(radsim_cos - 1, 1, if(-1 - radsim_cos, -1, radsim_cos)));
radsim_grad = 1 + arg(2)*exp(arg(3)/Dz);
radsim_ind = 1 + arg(4)*(exp(arg(5)*radsim_chi) - exp(arg(5)*PI/2)) + arg(6)*cos(radsim_chi)^2;
radsim_rel = if(arg(1) - .5, radsim_ind*radsim_grad/arg(10), (1 + 2*Dz)/3);
radsim_skybr = if(Dz, arg(11)*radsim_rel, arg(12));
)";

// A luminaire's intensity (cd) tabulated over the emitted direction, -D:
// theta from +z, phi from +x towards +y, in degrees.
constexpr const char* kLuminaireCal = R"({ radsim: luminaires, core/luminaire.h }
radsim_theta = acos(if(-Dz - 1, 1, if(-1 + Dz, -1, -Dz)))*180/PI;
radsim_phi0 = atan2(-Dy, -Dx)*180/PI;
radsim_phi = if(radsim_phi0, radsim_phi0, radsim_phi0 + 360);
radsim_cd(v) = v;
)";

// Writes `text` to the absolute path of `rad` with its extension replaced
// by `ext`; returns that path.
std::string write_beside(const std::string& rad, const std::string& ext, const std::string& text) {
    std::filesystem::path p = std::filesystem::absolute(rad);
    p.replace_extension(ext);
    std::ofstream f = open_out(p.string());
    f << text;
    if (!f.flush()) throw std::runtime_error(p.string() + ": write failed");
    return p.string();
}

// The sky, its ground and its sun (Radiance's glow sources and a light of
// the solar disc, as gensky writes them; the distribution is radsim's own).
void write_sky(std::ofstream& f, const SkySettings& settings, const std::string& rad) {
    const Sky sky(settings);
    const std::string cal = write_beside(rad, ".sky.cal", kSkyCal);
    const GeneralSkyParameters& p = sky.parameters();
    const Vec3& sun = sky.sun_direction();
    f << "void brightfunc radsim_skyfunc\n2 radsim_skybr " << cal << "\n0\n12 "
      << settings.general_type << " " << p.a << " " << p.b << " " << p.c << " " << p.d << " " << p.e
      << " " << sun.x << " " << sun.y << " " << sun.z << " "
      << (settings.general_type > 0 ? sky.normalisation() : 1.0) << " "
      << sky.zenith_cd_m2() / kLuminousEfficacy << " " << sky.ground_cd_m2() / kLuminousEfficacy
      << "\n\n";
    f << "radsim_skyfunc glow radsim_sky_glow\n0\n0\n4 1 1 1 0\n\n";
    f << "radsim_sky_glow source radsim_sky\n0\n0\n4 0 0 1 180\n\n";
    f << "radsim_sky_glow source radsim_ground\n0\n0\n4 0 0 -1 180\n\n";
    if (sky.has_beam()) {
        // The beam E_dn spread over the 0.533 degree disc.
        const double disc = 2 * M_PI * (1 - std::cos(0.533 / 2 * M_PI / 180));
        const double L = settings.direct_normal_lux / kLuminousEfficacy / disc;
        f << "void light radsim_solar\n0\n0\n3 " << L << " " << L << " " << L << "\n\n";
        f << "radsim_solar source radsim_sun\n0\n0\n4 " << sun.x << " " << sun.y << " " << sun.z
          << " 0.533\n\n";
    }
}

// Each luminaire as a small sphere of `light` (radius r) whose radiance
// towards -D is I(-D) / (pi r²), its intensity tabulated on a 1 degree grid
// (Radiance's brightdata); luminaires of one web, frame and scale share a
// table.
void write_luminaires(std::ofstream& f, const std::vector<Luminaire>& lums, double r,
                      const std::string& rad) {
    if (lums.empty()) return;
    const std::string cal = write_beside(rad, ".lum.cal", kLuminaireCal);
    std::vector<size_t> table(lums.size());
    std::vector<size_t> first;  // the luminaire whose table each table is
    for (size_t i = 0; i < lums.size(); ++i) {
        const Luminaire& l = lums[i];
        size_t t = 0;
        while (t < first.size()) {
            const Luminaire& o = lums[first[t]];
            if (o.web == l.web && o.scale == l.scale && o.x == l.x && o.y == l.y && o.z == l.z)
                break;
            ++t;
        }
        if (t == first.size()) {
            first.push_back(i);
            std::ostringstream d;
            d << std::setprecision(7) << "2\n0 180 181\n0 360 361\n";
            for (int th = 0; th <= 180; ++th) {
                const double st = std::sin(th * M_PI / 180), ct = std::cos(th * M_PI / 180);
                for (int ph = 0; ph <= 360; ++ph) {
                    const double a = ph * M_PI / 180;
                    d << l.candela({st * std::cos(a), st * std::sin(a), ct})
                      << (ph == 360 ? '\n' : ' ');
                }
            }
            const std::string dat = write_beside(rad, ".lum" + std::to_string(t) + ".dat", d.str());
            f << "void brightdata radsim_lumdist" << t << "\n5 radsim_cd " << dat << " " << cal
              << " radsim_theta radsim_phi\n0\n0\n\n";
            const double k = 1 / (kLuminousEfficacy * M_PI * r * r);
            f << "radsim_lumdist" << t << " light radsim_lum" << t << "\n0\n0\n3 " << k << " " << k
              << " " << k << "\n\n";
        }
        table[i] = t;
    }
    for (size_t i = 0; i < lums.size(); ++i) {
        const Vec3& c = lums[i].position;
        f << "radsim_lum" << table[i] << " sphere luminaire" << i << "\n0\n0\n4 " << c.x << " "
          << c.y << " " << c.z << " " << r << "\n\n";
    }
}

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
            cal = write_beside(path, ".glazing.cal", kGlazingCal);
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
    if (scene.sky) write_sky(f, *scene.sky, path);
    // The spheres: a thousandth of the scene's size (a point to its sensors).
    Box3 box;
    for (const InputPolygon& p : scene.polygons)
        for (const Vec3& v : p.vertices) box.extend(v);
    write_luminaires(f, scene.luminaires, box.empty() ? 1e-3 : 1e-3 * length(box.hi - box.lo),
                     path);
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
