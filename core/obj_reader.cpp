#include "core/obj_reader.h"

#include <sys/stat.h>
#include <tiny_obj_loader.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"

namespace radsim {

namespace {

std::string dir_of(const std::string& path) {
    size_t s = path.find_last_of('/');
    return s == std::string::npos ? std::string() : path.substr(0, s + 1);
}

// Parses a double that must be finite; false on any junk.
bool parse_number(const std::string& tok, double& out) {
    if (tok.empty()) return false;
    const char* s = tok.c_str();
    char* end = nullptr;
    errno = 0;
    out = std::strtod(s, &end);
    return end == s + tok.size() && std::isfinite(out);
}

struct ObjParser {
    const std::string& path;
    const ObjOptions& opt;
    Scene& scene;
    ObjStats stats;
    std::vector<Vec3> verts;
    std::map<std::string, int> mtl_materials;  // MTL name -> scene material id
    int current_material;
    std::string current_name;  // usemtl name not yet resolved ("" = none)
    int usemtl_line = 0;
    std::string group;
    size_t line_no = 0;

    ObjParser(const std::string& p, const ObjOptions& o, Scene& s)
        : path(p), opt(o), scene(s), current_material(o.default_material) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(path + ":" + std::to_string(line_no) + ": " + what);
    }

    void load_mtl(const std::string& file) {
        std::string full = dir_of(path) + file;
        std::ifstream in(full);
        if (!in) fail("mtllib '" + file + "': cannot open " + full);
        std::map<std::string, int> names;
        std::vector<tinyobj::material_t> mats;
        std::string warn, err;
        tinyobj::LoadMtl(&names, &mats, &in, &warn, &err);
        if (!err.empty()) fail("mtllib '" + file + "': " + err.substr(0, err.find('\n')));
        for (const auto& m : mats) {
            if (scene.find_material(m.name) >= 0 || mtl_materials.count(m.name)) continue;
            Material mat;
            mat.name = m.name;
            mat.reflectance = Rgb(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
            for (int c = 0; c < 3; ++c) {
                if (!(mat.reflectance[c] >= 0 && mat.reflectance[c] < 1))
                    fail("mtllib '" + file + "': material '" + m.name + "': Kd " +
                         to_string(mat.reflectance) + " is not in [0, 1)");
                if (!(m.emission[c] >= 0 && std::isfinite(m.emission[c])))
                    fail("mtllib '" + file + "': material '" + m.name +
                         "': Ke must be finite and not negative");
            }
            // Ke is emitted radiance; store exitance M = pi L.
            mat.exitance = Rgb(m.emission[0], m.emission[1], m.emission[2]) * M_PI;
            mtl_materials[m.name] = scene.add_material(mat);
        }
    }

    int resolve_index(const std::string& tok) {
        std::string idx = tok.substr(0, tok.find('/'));
        char* end = nullptr;
        errno = 0;
        long v = std::strtol(idx.c_str(), &end, 10);
        if (idx.empty() || *end != '\0' || errno == ERANGE)
            fail("face vertex '" + tok + "' is not an index");
        long n = long(verts.size());
        if (v == 0) fail("face vertex index 0 is not allowed (indices start at 1)");
        long i = v > 0 ? v - 1 : n + v;
        if (i < 0 || i >= n)
            fail("face vertex index " + std::to_string(v) + " is out of range (" +
                 std::to_string(n) + " vertices so far)");
        return int(i);
    }

    int face_material() {
        if (!current_name.empty()) {
            int m = scene.find_material(current_name);
            if (m < 0) {
                auto it = mtl_materials.find(current_name);
                if (it == mtl_materials.end())
                    fail("face uses material '" + current_name + "' (usemtl on line " +
                         std::to_string(usemtl_line) +
                         "), which is neither in the scene's materials nor in the OBJ's MTL files");
                m = it->second;
            }
            current_material = m;
            current_name.clear();
        }
        if (current_material < 0)
            fail("face has no material: no usemtl, and the surface gives no \"material\"");
        return current_material;
    }

    Vec3 transform(const Vec3& p) const {
        Vec3 s = p * opt.scale;
        const double* r = opt.rotation;
        return Vec3(r[0] * s.x + r[1] * s.y + r[2] * s.z, r[3] * s.x + r[4] * s.y + r[5] * s.z,
                    r[6] * s.x + r[7] * s.y + r[8] * s.z) +
               opt.translation;
    }

    void emit_polygon(std::vector<Vec3> pts, int material) {
        stats.faces++;
        if (polygon_area(pts) <= 1e-14) {  // real exports carry zero-area faces: skip them
            stats.degenerate_faces++;
            return;
        }
        Vec3 n = polygon_normal(pts);
        double size = 0;
        for (auto& p : pts) size = std::fmax(size, length(p - pts[0]));
        // The tolerance of a polygon in the scene file (scene_reader.cpp, check_polygon).
        double warp = 0;
        for (auto& p : pts) warp = std::fmax(warp, std::fabs(dot(p - pts[0], n)));
        const bool planar = warp <= 1e-6 * std::fmax(size, 1e-3);
        std::string origin = path + ":" + std::to_string(line_no);
        const std::string surface = group.empty() ? std::string() : path + ": g " + group;
        if (planar || pts.size() == 3) {
            scene.add_polygon({std::move(pts), material, origin, surface});
            return;
        }
        if (stats.warped_faces++ == 0) stats.first_warped_line = line_no;
        stats.worst_warp = std::fmax(stats.worst_warp, warp);
        for (size_t k = 1; k + 1 < pts.size(); ++k) {  // a warped face: fan into triangles
            std::vector<Vec3> t{pts[0], pts[k], pts[k + 1]};
            if (polygon_area(t) > 1e-14)
                scene.add_polygon({std::move(t), material, origin, surface});
        }
    }

    void run(std::istream& in) {
        std::string line;
        while (std::getline(in, line)) {
            ++line_no;
            check_stop();
            if (!line.empty() && line.back() == '\r') line.pop_back();
            std::istringstream ss(line);
            std::string key;
            if (!(ss >> key) || key[0] == '#') continue;
            std::vector<std::string> tok;
            for (std::string t; ss >> t;) tok.push_back(t);
            if (key == "v") {
                if (tok.size() < 3 || tok.size() > 7)
                    fail("'v' needs 3 coordinates, got " + std::to_string(tok.size()));
                Vec3 p;
                for (int c = 0; c < 3; ++c)
                    if (!parse_number(tok[c], p[c]))
                        fail("vertex coordinate '" + tok[c] + "' is not a finite number");
                Vec3 q = transform(p);
                if (!(std::fabs(q.x) <= 1e7 && std::fabs(q.y) <= 1e7 && std::fabs(q.z) <= 1e7))
                    fail("vertex beyond 1e7 m from the origin (after units and transform)");
                verts.push_back(q);
            } else if (key == "f") {
                if (tok.size() < 3)
                    fail("a face needs at least 3 vertices, got " + std::to_string(tok.size()));
                std::vector<Vec3> pts;
                for (auto& t : tok) pts.push_back(verts[resolve_index(t)]);
                emit_polygon(std::move(pts), face_material());
            } else if (key == "usemtl") {
                if (tok.empty()) fail("usemtl needs a material name");
                current_name = tok[0];
                usemtl_line = int(line_no);
            } else if (key == "mtllib") {
                if (tok.empty()) fail("mtllib needs a file name");
                for (auto& t : tok) load_mtl(t);
            } else if (key == "o" || key == "g") {
                group = tok.empty() ? std::string() : tok[0];
            } else if (key == "vn" || key == "vt" || key == "vp" || key == "s" || key == "l" ||
                       key == "p" || key == "cstype" || key == "deg" || key == "curv" ||
                       key == "end" || key == "mg") {
                // normals, texture coordinates, smoothing groups, lines, points: not needed
            } else {
                fail("unknown OBJ statement '" + key.substr(0, 32) + "'");
            }
        }
        if (in.bad()) throw InputError(path + ": read error");
    }
};

}  // namespace

namespace {

// Warped faces are not an error in an export, but the user is told.
void warn_warped(const std::string& path, const ObjStats& st, Scene& scene) {
    if (st.warped_faces == 0) return;
    char b[64];
    std::snprintf(b, sizeof b, "%.3g", st.worst_warp);
    scene.warnings.push_back(path + ":" + std::to_string(st.first_warped_line) + ": " +
                             std::to_string(st.warped_faces) + " faces are not planar (up to " + b +
                             " m off their plane; the first here): each was split into triangles");
}

}  // namespace

ObjStats read_obj(const std::string& path, const ObjOptions& opt, Scene& scene) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
        throw InputError(path + ": is a directory, not an OBJ file");
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open the OBJ file");
    ObjParser p(path, opt, scene);
    p.run(in);
    warn_warped(path, p.stats, scene);
    return p.stats;
}

ObjStats read_obj_text(const std::string& text, const std::string& path, const ObjOptions& opt,
                       Scene& scene) {
    std::istringstream in(text);
    ObjParser p(path, opt, scene);
    p.run(in);
    warn_warped(path, p.stats, scene);
    return p.stats;
}

}  // namespace radsim
