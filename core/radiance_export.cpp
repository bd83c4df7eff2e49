#include "core/radiance_export.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <stdexcept>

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

}  // namespace

void write_radiance_scene(const Scene& scene, const std::string& path) {
    std::ofstream f = open_out(path);
    f << "# " << scene.name << ", written by radsim for Radiance (oconv, rtrace -I)\n";
    // Black: the back of one-sided surfaces, and faces without a material.
    f << "void plastic radsim_black\n0\n0\n5 0 0 0 0 0\n\n";
    std::vector<std::string> names;
    for (size_t m = 0; m < scene.materials.size(); ++m) {
        const Material& mat = scene.materials[m];
        names.push_back(rad_name(mat.name, m));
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
