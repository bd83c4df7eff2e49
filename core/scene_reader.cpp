#include "core/scene_reader.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/obj_reader.h"
#include "core/photometric_reader.h"
#include "core/photometry.h"

namespace radsim {

using json = nlohmann::json;

namespace {

// A JSON value with the path that leads to it, for messages.
struct Node {
    const json& j;
    std::string path;
    const std::string& file;

    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(file + ": " + (path.empty() ? std::string("(top level)") : path) + ": " +
                         what);
    }
    Node operator[](const char* key) const {
        if (!j.is_object()) fail("must be an object, got " + describe());
        auto it = j.find(key);
        if (it == j.end()) fail(std::string("missing \"") + key + "\"");
        return {*it, path.empty() ? std::string(key) : path + "." + key, file};
    }
    Node at(size_t i) const {
        if (!j.is_array() || i >= j.size()) fail("has no element " + std::to_string(i));
        return {j[i], path + "[" + std::to_string(i) + "]", file};
    }
    bool has(const char* key) const { return j.is_object() && j.contains(key); }

    void expect_object(std::initializer_list<const char*> allowed) const {
        if (!j.is_object()) fail("must be an object, got " + describe());
        std::set<std::string> ok(allowed.begin(), allowed.end());
        for (auto it = j.begin(); it != j.end(); ++it)
            if (!ok.count(it.key())) {
                std::string list;
                for (auto& a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
                fail("unknown key \"" + it.key() + "\" (allowed: " + list + ")");
            }
    }
    std::string describe() const {
        std::string s = j.dump();
        if (s.size() > 40) s = s.substr(0, 37) + "...";
        return std::string(j.type_name()) + " " + s;
    }
    double number() const {
        if (!j.is_number()) fail("must be a number, got " + describe());
        double v = j.get<double>();
        if (!std::isfinite(v)) fail("must be a finite number");
        return v;
    }
    double number_in(double lo, double hi, bool hi_open, const char* allowed) const {
        double v = number();
        if (v < lo || v > hi || (hi_open && v >= hi))
            fail(fmt(v) + " is out of range (allowed: " + allowed + ")");
        return v;
    }
    double positive() const {
        double v = number();
        if (!(v > 0)) fail(fmt(v) + " must be greater than 0");
        return v;
    }
    long integer(long lo, long hi) const {
        double v = number();
        if (v != std::floor(v) || v < lo || v > hi)
            fail(fmt(v) + " must be a whole number from " + std::to_string(lo) + " to " +
                 std::to_string(hi));
        return long(v);
    }
    std::string string() const {
        if (!j.is_string()) fail("must be a string, got " + describe());
        return j.get<std::string>();
    }
    bool boolean() const {
        if (!j.is_boolean()) fail("must be true or false, got " + describe());
        return j.get<bool>();
    }
    Vec3 vec3() const {
        if (!j.is_array() || j.size() != 3)
            fail("must be an array of 3 numbers, got " + describe());
        return {at(0).number(), at(1).number(), at(2).number()};
    }
    static std::string fmt(double v) {
        std::ostringstream s;
        s << v;
        return s.str();
    }
};

// "site" (interface.md, "Daylight"): where the sun stands over the model.
Site read_site(const Node& n) {
    n.expect_object({"latitude", "longitude", "timezone", "north_deg"});
    Site s;
    if (n.has("latitude"))
        s.latitude = n["latitude"].number_in(-90, 90, false, "-90 to 90 degrees");
    if (n.has("longitude"))
        s.longitude = n["longitude"].number_in(-180, 180, false, "-180 to 180 degrees");
    if (n.has("timezone"))
        s.timezone = n["timezone"].number_in(-12, 14, false, "-12 to 14 hours from UTC");
    if (n.has("north_deg"))
        s.north_deg = n["north_deg"].number_in(-360, 360, false, "-360 to 360 degrees");
    return s;
}

// "YYYY-MM-DD" and "HH:MM" or "HH:MM:SS", strictly.
void read_date_time(const Node& date, const Node& time, LocalTime& t) {
    const std::string d = date.string(), h = time.string();
    int y, mo, dd, hh, mi, n = 0;
    double sec = 0;
    if (std::sscanf(d.c_str(), "%4d-%2d-%2d%n", &y, &mo, &dd, &n) != 3 || size_t(n) != d.size() ||
        d.size() != 10 || mo < 1 || mo > 12 || dd < 1 || dd > 31 || y < 1800 || y > 2200)
        date.fail("'" + d + "' is not a date YYYY-MM-DD (1800 to 2200)");
    static const int kDays[12] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    if (dd > kDays[mo - 1] || (mo == 2 && dd == 29 && !leap))
        date.fail("'" + d + "': that month has no day " + std::to_string(dd));
    n = 0;
    const int got = std::sscanf(h.c_str(), "%2d:%2d%n", &hh, &mi, &n);
    size_t used = size_t(n);
    if (got == 2 && used < h.size()) {
        int m2 = 0;
        if (std::sscanf(h.c_str() + used, ":%lf%n", &sec, &m2) == 1) used += size_t(m2);
    }
    if (got != 2 || used != h.size() || hh < 0 || hh > 23 || mi < 0 || mi > 59 || sec < 0 ||
        sec >= 60)
        time.fail("'" + h + "' is not a time HH:MM or HH:MM:SS");
    t = {y, mo, dd, hh, mi, sec};
}

// "sky" (interface.md, "Daylight"; core/sky.h): the CIE overcast sky, the
// clear sky and the 15 general types (the sun's position from the site,
// date and time where the type's indicatrix or the sun's beam needs it). The
// brightness is given, or modelled from the date and time for the overcast
// and the clear sky (model_sky_brightness; `turbidity` for the clear one).
SkySettings read_sky(const Node& n, const Site& site, bool has_site) {
    n.expect_object({"type", "date", "time", "diffuse_horizontal_lux", "direct_normal_lux",
                     "ground_reflectance", "turbidity"});
    SkySettings s;
    s.site = site;
    if (n.has("type")) {
        s.type = n["type"].string();
        int k = 0, used = 0;
        if (s.type == "cie-clear")
            s.general_type = 12;
        else if (s.type.rfind("cie-15:", 0) == 0 &&
                 std::sscanf(s.type.c_str() + 7, "%d%n", &k, &used) == 1 &&
                 size_t(used) + 7 == s.type.size() && k >= 1 && k <= 15 &&
                 s.type.find_first_of("+- ", 7) == std::string::npos)
            s.general_type = k;
        else if (s.type != "cie-overcast")
            n["type"].fail(
                "'" + s.type +
                "' is not a sky (cie-overcast, cie-clear, cie-15:N with N from 1 to 15)");
    }
    if (n.has("date") != n.has("time"))
        n.fail(std::string("\"") + (n.has("date") ? "date" : "time") + "\" without \"" +
               (n.has("date") ? "time" : "date") + "\"");
    LocalTime t;
    if (n.has("date")) read_date_time(n["date"], n["time"], t);
    // The sun's position, for `who` (the key that needs it) and `why`.
    auto place_sun = [&](const Node& who, const std::string& why) {
        if (!n.has("date") || !has_site)
            who.fail(why +
                     " needs the sun's position: give \"date\", \"time\" and a top-level "
                     "\"site\" (latitude, longitude, timezone)");
        s.sun = solar_position(site, t);
        s.has_sun = true;
        if (s.sun.altitude_deg <= 0)
            n["time"].fail("the sun is below the horizon then (altitude " +
                           Node::fmt(s.sun.altitude_deg) + " degrees at that site)");
    };
    if (s.general_type > 0 && general_sky_needs_sun(s.general_type))
        place_sun(n, "type '" + s.type + "'");
    if (n.has("diffuse_horizontal_lux")) {
        s.diffuse_horizontal_lux = n["diffuse_horizontal_lux"].positive();
        if (s.diffuse_horizontal_lux > 2e5)
            n["diffuse_horizontal_lux"].fail("is over 200000 lux (no sky is that bright)");
    }
    if (n.has("direct_normal_lux")) {
        // The solar constant's illuminance outside the atmosphere is about 133,000 lx.
        s.direct_normal_lux = n["direct_normal_lux"].number_in(
            0, 1.4e5, false, "0 to 140000 lux (the sun outside the atmosphere gives 133000)");
        if (s.direct_normal_lux > 0 && !s.has_sun)
            place_sun(n["direct_normal_lux"], "the sun's beam");
    }
    const bool modelled = !n.has("diffuse_horizontal_lux") && n.has("date");
    if (n.has("turbidity")) {
        if (!modelled || s.general_type != 12)
            n["turbidity"].fail(
                "sets the clear sky's brightness from its date and time: give it with type "
                "'cie-clear', \"date\" and \"time\", and without \"diffuse_horizontal_lux\"");
        // The zenith formula's turbidity factor 1.376 T - 1.81 stays positive.
        s.turbidity = n["turbidity"].number_in(1.5, 10, false, "1.5 to 10");
    }
    if (modelled) {
        if (!s.has_sun) place_sun(n, "the sky's brightness from its date and time");
        if (!model_sky_brightness(s, n.has("direct_normal_lux")))
            n.fail("type '" + s.type +
                   "' has no brightness model for its date and time (cie-overcast and "
                   "cie-clear have): give \"diffuse_horizontal_lux\"");
    }
    if (n.has("ground_reflectance"))
        s.ground_reflectance = n["ground_reflectance"].number_in(0, 1, true, "0 to below 1");
    return s;
}

std::string dir_of(const std::string& path) {
    size_t s = path.find_last_of('/');
    return s == std::string::npos ? std::string() : path.substr(0, s + 1);
}

// One number or three, each checked by `check`.
Rgb read_rgb(const Node& n, double lo, double hi, bool hi_open, const char* allowed) {
    if (n.j.is_number()) return Rgb(n.number_in(lo, hi, hi_open, allowed));
    if (!n.j.is_array() || n.j.size() != 3)
        n.fail("must be a number or an array of 3 numbers, got " + n.describe());
    return Rgb(n.at(0).number_in(lo, hi, hi_open, allowed),
               n.at(1).number_in(lo, hi, hi_open, allowed),
               n.at(2).number_in(lo, hi, hi_open, allowed));
}

// "transmittance" and "glazing" (interface.md, "Transmission"): clear glass
// of that normal transmittance, or a diffusing pane of that diffuse one.
void read_glazing(const Node& n, Material& m) {
    if (n.has("glazing")) {
        Node g = n["glazing"];
        if (!g.j.is_string() || (g.j != "clear" && g.j != "diffuse"))
            g.fail("must be \"clear\" or \"diffuse\", got " + g.describe());
        if (!n.has("transmittance")) g.fail("needs a transmittance");
    }
    if (!n.has("transmittance")) return;
    Node t = n["transmittance"];
    m.transmittance = read_rgb(t, 0, 1, true, "0 to below 1");
    static const char* const kChannel[3] = {"red", "green", "blue"};
    const bool grey = m.reflectance.r == m.reflectance.g && m.reflectance.g == m.reflectance.b &&
                      m.transmittance.r == m.transmittance.g &&
                      m.transmittance.g == m.transmittance.b;
    for (int c = 0; c < 3; ++c)
        if (!(m.reflectance[c] + m.transmittance[c] < 1))
            t.fail("reflectance + transmittance is " +
                   Node::fmt(m.reflectance[c] + m.transmittance[c]) +
                   (grey ? std::string() : std::string(" in ") + kChannel[c]) +
                   ", not below 1 (the pane would create light)");
    if (n.has("glazing") && n["glazing"].j == "diffuse")
        std::swap(m.transmittance, m.diffuse_transmittance);
    if (m.transmits() || m.diffuses()) m.two_sided = true;
}

Material read_material(const Node& n, const std::string& name) {
    n.expect_object(
        {"reflectance", "emission", "two_sided", "transmittance", "glazing", "comment"});
    Material m;
    m.name = name;
    if (n.has("reflectance")) {
        Node r = n["reflectance"];
        // A reflectance of 1 or more creates energy; give the precise reason.
        auto check = [&](const Node& c) {
            double v = c.number();
            if (v >= 1) c.fail(Node::fmt(v) + " is not below 1 (reflectance must be in [0, 1))");
            if (v < 0) c.fail(Node::fmt(v) + " is negative (reflectance must be in [0, 1))");
            return v;
        };
        if (r.j.is_number())
            m.reflectance = Rgb(check(r));
        else if (r.j.is_array() && r.j.size() == 3)
            m.reflectance = Rgb(check(r.at(0)), check(r.at(1)), check(r.at(2)));
        else
            r.fail("must be a number or an array of 3 numbers, got " + r.describe());
    }
    if (n.has("two_sided")) m.two_sided = n["two_sided"].boolean();
    read_glazing(n, m);
    if (n.has("emission")) {
        Node e = n["emission"];
        e.expect_object({"radiance", "exitance", "flux", "lumens", "per_surface"});
        int count = e.has("radiance") + e.has("exitance") + e.has("flux") + e.has("lumens");
        if (count != 1) e.fail("give exactly one of radiance, exitance, flux or lumens");
        const double inf = HUGE_VAL;
        if (e.has("radiance"))
            m.exitance = read_rgb(e["radiance"], 0, inf, false, "radiance >= 0 in W/(m²·sr)") * kPi;
        if (e.has("exitance"))
            m.exitance = read_rgb(e["exitance"], 0, inf, false, "exitance >= 0 in W/m²");
        if (e.has("flux")) m.flux = read_rgb(e["flux"], 0, inf, false, "flux >= 0 in W");
        // White light of that many lumens: a grey flux of lumens / 179 W
        // (interface.md, "Units": lm = 179 Y(W)).
        if (e.has("lumens"))
            m.flux = Rgb(e["lumens"].number_in(0, inf, false, "lumens >= 0") / kLuminousEfficacy);
        if (e.has("per_surface")) {
            if (!m.flux)
                e["per_surface"].fail("is for a flux or lumens, not a radiance or exitance");
            m.per_surface = e["per_surface"].boolean();
        }
    }
    return m;
}

// Rotation matrix R = Rz Ry Rx (rotations about x, then y, then z).
void rotation_matrix(const Vec3& deg, double r[9]) {
    double ax = deg.x * kPi / 180, ay = deg.y * kPi / 180, az = deg.z * kPi / 180;
    double cx = std::cos(ax), sx = std::sin(ax), cy = std::cos(ay), sy = std::sin(ay),
           cz = std::cos(az), sz = std::sin(az);
    double m[9] = {cz * cy,
                   cz * sy * sx - sz * cx,
                   cz * sy * cx + sz * sx,
                   sz * cy,
                   sz * sy * sx + cz * cx,
                   sz * sy * cx - cz * sx,
                   -sy,
                   cy * sx,
                   cy * cx};
    for (int i = 0; i < 9; ++i) r[i] = m[i];
}

struct Transform {
    double scale = 1, rot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    Vec3 translate;
    Vec3 apply(const Vec3& p) const {  // scale first, then rotate, then translate
        Vec3 s = p * scale;
        return Vec3(rot[0] * s.x + rot[1] * s.y + rot[2] * s.z,
                    rot[3] * s.x + rot[4] * s.y + rot[5] * s.z,
                    rot[6] * s.x + rot[7] * s.y + rot[8] * s.z) +
               translate;
    }
};

Transform read_transform(const Node& n, double unit) {
    n.expect_object({"translate", "rotate_deg", "scale"});
    Transform t;
    if (n.has("scale")) t.scale = n["scale"].positive();
    if (n.has("rotate_deg")) rotation_matrix(n["rotate_deg"].vec3(), t.rot);
    if (n.has("translate")) t.translate = n["translate"].vec3() * unit;
    return t;
}

// Geometry must fit Embree's single precision with room to spare: 10,000 km.
constexpr double kMaxCoordinate = 1e7;

// Checks what the spec asks of a polygon: three or more points, planar, not
// degenerate and simple (no edge crosses another).
void check_polygon(const Node& n, const std::vector<Vec3>& v) {
    if (v.size() < 3) n.fail("a polygon needs at least 3 points, got " + std::to_string(v.size()));
    if (v.size() > 4096)
        n.fail("a polygon may have at most 4096 points, got " + std::to_string(v.size()) +
               " (split it)");
    for (size_t i = 0; i < v.size(); ++i)
        if (!(std::fabs(v[i].x) <= kMaxCoordinate && std::fabs(v[i].y) <= kMaxCoordinate &&
              std::fabs(v[i].z) <= kMaxCoordinate))
            n.at(i).fail("coordinate beyond 1e7 m from the origin (after units and transform)");
    double size = 0;
    for (auto& p : v) size = std::fmax(size, length(p - v[0]));
    double area = polygon_area(v);
    if (!(area > 1e-12 * size * size) || size == 0) {
        // Zero area with points off the line through the first two far apart:
        // the edges cross and cancel (a bow-tie), which is not degenerate.
        size_t far = 0;
        for (size_t i = 1; i < v.size(); ++i)
            if (length(v[i] - v[0]) > length(v[far] - v[0])) far = i;
        double spread = 0;
        if (far > 0)
            for (const Vec3& p : v)
                spread = std::fmax(spread,
                                   length(cross(p - v[0], v[far] - v[0])) / length(v[far] - v[0]));
        if (spread > 1e-6 * size)
            n.fail("the polygon is not simple: its edges cross (a bow-tie), so its area cancels");
        n.fail("the polygon is degenerate (zero area)");
    }
    Vec3 nn = polygon_normal(v);
    for (size_t i = 0; i < v.size(); ++i)
        if (std::fabs(dot(v[i] - v[0], nn)) > 1e-6 * size)
            n.fail("the polygon is not planar (point " + std::to_string(i) + " is " +
                   Node::fmt(std::fabs(dot(v[i] - v[0], nn))) + " off its plane)");
    // Project to 2D and test every pair of non-adjacent edges for a crossing.
    Vec3 t, b;
    orthonormal_basis(nn, t, b);
    std::vector<Vec2> q;
    for (auto& p : v) q.push_back({dot(p - v[0], t), dot(p - v[0], b)});
    auto orient = [](Vec2 a, Vec2 b2, Vec2 c) {
        return (b2.x - a.x) * (c.y - a.y) - (b2.y - a.y) * (c.x - a.x);
    };
    size_t m = q.size();
    for (size_t i = 0; i < m; ++i)
        for (size_t j = i + 1; j < m; ++j) {
            if (j == i + 1 || (i == 0 && j == m - 1)) continue;
            Vec2 a = q[i], a2 = q[(i + 1) % m], c = q[j], c2 = q[(j + 1) % m];
            double d1 = orient(a, a2, c), d2 = orient(a, a2, c2), d3 = orient(c, c2, a),
                   d4 = orient(c, c2, a2);
            if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 &&
                d4 != 0)
                n.fail("the polygon is not simple: edge " + std::to_string(i) + " crosses edge " +
                       std::to_string(j));
        }
}

int material_ref(const Node& item, const Scene& scene, bool required) {
    if (!item.has("material")) {
        if (required) item.fail("needs a \"material\"");
        return -1;
    }
    Node m = item["material"];
    std::string name = m.string();
    int id = scene.find_material(name);
    if (id < 0) m.fail("unknown material '" + name + "' (not in \"materials\")");
    return id;
}

void read_surface(const Node& item, Scene& scene, double unit, const std::string& dir) {
    if (!item.j.is_object()) item.fail("must be an object, got " + item.describe());
    int kinds = item.has("obj") + item.has("polygon") + item.has("box");
    if (kinds != 1) item.fail("needs exactly one of \"obj\", \"polygon\" or \"box\"");
    Transform tf;
    if (item.has("transform")) tf = read_transform(item["transform"], unit);
    std::string origin = item.file + ": " + item.path;
    if (item.has("obj")) {
        item.expect_object({"obj", "material", "transform", "name", "comment"});
        int def = material_ref(item, scene, false);
        std::string rel = item["obj"].string();
        if (rel.empty()) item["obj"].fail("is empty");
        ObjOptions opt;
        opt.default_material = def;
        opt.scale = unit * tf.scale;
        for (int i = 0; i < 9; ++i) opt.rotation[i] = tf.rot[i];
        opt.translation = tf.translate;
        std::string full = rel[0] == '/' ? rel : dir + rel;
        struct stat st {};
        if (::stat(full.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
            item["obj"].fail("'" + full + "' is a directory, not an OBJ file");
        std::ifstream probe(full);
        if (!probe) item["obj"].fail("cannot open OBJ file '" + full + "'");
        read_obj(full, opt, scene);
    } else if (item.has("polygon")) {
        item.expect_object({"polygon", "material", "transform", "name", "comment"});
        int mat = material_ref(item, scene, true);
        Node pn = item["polygon"];
        if (!pn.j.is_array()) pn.fail("must be an array of points, got " + pn.describe());
        std::vector<Vec3> v;
        for (size_t i = 0; i < pn.j.size(); ++i) v.push_back(tf.apply(pn.at(i).vec3() * unit));
        check_polygon(pn, v);
        scene.add_polygon({std::move(v), mat, origin});
    } else {
        item.expect_object({"box", "material", "transform", "faces", "name", "comment"});
        int mat = material_ref(item, scene, true);
        Node bn = item["box"];
        bn.expect_object({"min", "max"});
        Vec3 lo = bn["min"].vec3() * unit, hi = bn["max"].vec3() * unit;
        for (int c = 0; c < 3; ++c)
            if (!(hi[c] > lo[c])) bn.fail("max must be greater than min in every coordinate");
        bool inward = false;
        if (item.has("faces")) {
            std::string f = item["faces"].string();
            if (f != "inward" && f != "outward")
                item["faces"].fail("'" + f + "' is not \"inward\" or \"outward\"");
            inward = f == "inward";
        }
        Scene tmp;
        tmp.add_box(lo, hi, mat, inward, origin);
        // The corners as placed (a rotation moves a corner up to sqrt(3) times
        // further out than its coordinates were).
        for (auto& p : tmp.polygons)
            for (auto& q : p.vertices) {
                q = tf.apply(q);
                if (!(std::fabs(q.x) <= kMaxCoordinate && std::fabs(q.y) <= kMaxCoordinate &&
                      std::fabs(q.z) <= kMaxCoordinate))
                    bn.fail("coordinate beyond 1e7 m from the origin (after units and transform)");
            }
        for (auto& p : tmp.polygons) scene.add_polygon(std::move(p));
    }
}

Vec3 unit_normal(const Node& n, const Vec3& v) {
    double l = length(v);
    if (!(l > 0)) n.fail("the normal must not be zero");
    return v / l;
}

void read_sensor_set(const Node& n, Scene& scene, double unit, size_t index) {
    n.expect_object({"name", "points", "grid", "comment"});
    SensorSet s;
    s.name = n.has("name") ? n["name"].string() : "sensors" + std::to_string(index);
    // The name goes into sensors.csv and into a file name (sensors_<name>.vts).
    bool bad = s.name.empty() || s.name == "." || s.name == ".." || s.name.size() > 128;
    for (char c : s.name)
        bad = bad || c == ',' || c == '"' || c == '/' || c == '\\' || (unsigned char)c < 0x20;
    const Node& where = n.has("name") ? n["name"] : n;
    if (bad)
        where.fail(
            "must be a name of 1 to 128 characters without commas, quotes, slashes or control "
            "characters");
    for (auto& other : scene.sensor_sets)
        if (other.name == s.name) where.fail("sensor set '" + s.name + "' is defined twice");
    if (n.has("points") == n.has("grid")) n.fail("needs exactly one of \"points\" or \"grid\"");
    if (n.has("points")) {
        Node pts = n["points"];
        if (!pts.j.is_array() || pts.j.empty())
            pts.fail("must be a non-empty array of [x, y, z, nx, ny, nz]");
        for (size_t i = 0; i < pts.j.size(); ++i) {
            Node p = pts.at(i);
            if (!p.j.is_array() || p.j.size() != 6)
                p.fail("must be [x, y, z, nx, ny, nz] (6 numbers), got " + p.describe());
            Vec3 pos(p.at(0).number(), p.at(1).number(), p.at(2).number());
            Vec3 nor(p.at(3).number(), p.at(4).number(), p.at(5).number());
            if (!(length(pos * unit) <= kMaxCoordinate))
                p.fail("point beyond 1e7 m from the origin");
            s.points.push_back({pos * unit, unit_normal(p, nor)});
        }
    } else {
        Node g = n["grid"];
        g.expect_object({"origin", "u", "v", "nu", "nv", "normal"});
        s.origin = g["origin"].vec3() * unit;
        if (!(length(s.origin) <= kMaxCoordinate)) g["origin"].fail("beyond 1e7 m from the origin");
        s.u = g["u"].vec3() * unit;
        s.v = g["v"].vec3() * unit;
        s.nu = int(g["nu"].integer(1, 100000));
        s.nv = int(g["nv"].integer(1, 100000));
        if (double(s.nu) * s.nv > 1e6)
            g.fail("more than a million sensor points (" + std::to_string(s.nu) + " x " +
                   std::to_string(s.nv) + ")");
        if (!(length(cross(s.u, s.v)) > 0))
            g.fail("u and v must span a plane (not parallel, not zero)");
        Vec3 nor = g.has("normal") ? unit_normal(g["normal"], g["normal"].vec3())
                                   : normalize(cross(s.u, s.v));
        for (int j = 0; j < s.nv; ++j)
            for (int i = 0; i < s.nu; ++i)
                s.points.push_back(
                    {s.origin + s.u * ((i + 0.5) / s.nu) + s.v * ((j + 0.5) / s.nv), nor});
    }
    scene.sensor_sets.push_back(std::move(s));
}

void read_camera(const Node& n, const std::string& name, Scene& scene, double unit) {
    n.expect_object({"eye", "target", "up", "fov_deg", "width", "height", "comment"});
    Camera c;
    c.name = name;
    c.eye = n["eye"].vec3() * unit;
    c.target = n["target"].vec3() * unit;
    if (n.has("up")) c.up = n["up"].vec3();
    if (n.has("fov_deg")) c.fov_deg = n["fov_deg"].number();
    if (!(c.fov_deg > 0 && c.fov_deg < 180))
        n["fov_deg"].fail(Node::fmt(c.fov_deg) + " is not between 0 and 180 degrees");
    if (n.has("width")) c.width = int(n["width"].integer(1, 16384));
    if (n.has("height")) c.height = int(n["height"].integer(1, 16384));
    Vec3 dir = c.target - c.eye;
    if (!(length(c.eye) <= kMaxCoordinate && length(c.target) <= kMaxCoordinate))
        n.fail("eye or target beyond 1e7 m from the origin");
    if (!(length(dir) > 0)) n.fail("eye and target are the same point");
    if (!(length(cross(dir, c.up)) > 1e-9 * length(dir) * length(c.up)))
        n.fail("up must not be zero or parallel to the view direction");
    scene.cameras.push_back(c);
}

// A luminaire (interface.md, "Additions: Luminaires"): a file, a point or a
// spot, placed and aimed; its candela scaled by dimming and the scene's
// maintenance factor.
void read_luminaire(const Node& n, Scene& scene, double unit, const std::string& dir, size_t index,
                    std::set<std::string>& names) {
    n.expect_object({"file", "point", "spot", "position", "aim", "rotate_deg", "c0", "dimming",
                     "name", "array", "comment"});
    const int kinds = n.has("file") + n.has("point") + n.has("spot");
    if (kinds != 1) n.fail("needs exactly one of \"file\", \"point\" or \"spot\"");
    Luminaire l;
    l.name = n.has("name") ? n["name"].string() : "L" + std::to_string(index + 1);
    if (l.name.empty() || l.name.find_first_of(",\"\n") != std::string::npos)
        n["name"].fail("must be a non-empty name without commas, quotes or newlines");

    l.origin = n.file + ": " + n.path;
    l.position = n["position"].vec3() * unit;
    if (!(length(l.position) <= kMaxCoordinate)) n["position"].fail("beyond 1e7 m from the origin");
    const Vec3 aim = n.has("aim") ? n["aim"].vec3() : Vec3(0, 0, -1);
    const Vec3 c0 = n.has("c0") ? n["c0"].vec3() : Vec3();
    if (n.has("c0") && length(c0) == 0) n["c0"].fail("must not be zero");
    if (n.has("c0") && n.has("rotate_deg")) n.fail("give rotate_deg or c0, not both");
    const double rot =
        n.has("rotate_deg") ? n["rotate_deg"].number_in(-360, 360, false, "-360 to 360") : 0;
    if (!luminaire_frame(aim, c0, rot, l))
        (length(aim) > 0 ? n["c0"] : n["aim"])
            .fail(length(aim) > 0 ? "lies along the aim" : "must not be zero");
    l.scale = n.has("dimming") ? n["dimming"].number_in(0, 1e6, false, "a factor >= 0") : 1.0;
    const double inf = HUGE_VAL;
    if (n.has("file")) {
        const std::string rel = n["file"].string();
        if (rel.empty()) n["file"].fail("is empty");
        const std::string full = rel[0] == '/' ? rel : dir + rel;
        try {
            l.web = std::make_shared<PhotometricWeb>(read_photometric_file(full));
        } catch (const InputError& e) {
            // The file's own message, and where the scene names it.
            throw InputError(std::string(e.what()) + " (" + n.file + ": " + n.path + ".file)");
        }
        // IES tilt data: the output's factor at the installed tilt, taken as the
        // aim's angle from straight down (the position the lamp was measured in
        // for every lamp-to-luminaire geometry), linear between its angles.
        const PhotometricWeb& w = *l.web;
        if (!w.tilt_angles.empty()) {
            const double tilt =
                std::acos(std::clamp(l.z.z, -1.0, 1.0)) * 180 / kPi;  // aim . (0, 0, -1) = z_z
            const std::vector<double>& a = w.tilt_angles;
            const std::vector<double>& f = w.tilt_factors;
            double factor = tilt <= a.front() ? f.front() : f.back();
            for (size_t k = 0; k + 1 < a.size(); ++k)
                if (tilt >= a[k] && tilt <= a[k + 1])
                    factor = f[k] + (f[k + 1] - f[k]) * (tilt - a[k]) / (a[k + 1] - a[k]);
            l.scale *= factor;
        }
    } else if (n.has("point")) {
        Node p = n["point"];
        p.expect_object({"lumens", "intensity_cd", "flux"});
        if (p.has("lumens") + p.has("intensity_cd") + p.has("flux") != 1)
            p.fail("give exactly one of lumens, intensity_cd or flux");
        double cd = 0;
        if (p.has("lumens")) cd = p["lumens"].number_in(0, inf, false, "lumens >= 0") / (4 * kPi);
        if (p.has("flux"))
            cd = p["flux"].number_in(0, inf, false, "flux >= 0 in W") * kLuminousEfficacy /
                 (4 * kPi);
        if (p.has("intensity_cd")) cd = p["intensity_cd"].number_in(0, inf, false, "cd >= 0");
        l.web = std::make_shared<PhotometricWeb>(isotropic_web(cd));
    } else {
        Node p = n["spot"];
        p.expect_object({"lumens", "intensity_cd", "cone_deg", "falloff_deg"});
        if (p.has("lumens") + p.has("intensity_cd") != 1)
            p.fail("give exactly one of lumens or intensity_cd");
        const double cone =
            p["cone_deg"].number_in(0, 360, false, "0 to 360 degrees, the full angle");
        if (!(cone > 0)) p["cone_deg"].fail("must be greater than 0");
        const double falloff = p.has("falloff_deg")
                                   ? p["falloff_deg"].number_in(0, 180, false, "0 to 180 degrees")
                                   : 0;
        PhotometricWeb w = spot_web(1, cone, falloff);
        const double cd = p.has("intensity_cd")
                              ? p["intensity_cd"].number_in(0, inf, false, "cd >= 0")
                              : p["lumens"].number_in(0, inf, false, "lumens >= 0") / w.flux();
        w = spot_web(cd, cone, falloff);
        l.web = std::make_shared<PhotometricWeb>(std::move(w));
    }
    // An array (radsim's addition): count [nu, nv] copies at position + i u + j v,
    // named NAME.1, NAME.2, ... (index j nu + i + 1).
    long nu = 1, nv = 1;
    Vec3 du, dv;
    if (n.has("array")) {
        Node a = n["array"];
        a.expect_object({"count", "u", "v"});
        Node c = a["count"];
        if (!c.j.is_array() || c.j.size() != 2) c.fail("must be [nu, nv], got " + c.describe());
        nu = c.at(0).integer(1, 100000);
        nv = c.at(1).integer(1, 100000);
        du = a.has("u") ? a["u"].vec3() * unit : Vec3();
        dv = a.has("v") ? a["v"].vec3() * unit : Vec3();
        if ((nu > 1 && !a.has("u")) || (nv > 1 && !a.has("v")))
            a.fail("needs the step \"u\" for a count above 1 along it, and \"v\" likewise");
        if (nu * nv + long(scene.luminaires.size()) > 100000)
            c.fail("more than 100000 luminaires in the scene");
    }
    for (long j = 0; j < nv; ++j)
        for (long i = 0; i < nu; ++i) {
            Luminaire copy = l;
            if (n.has("array")) {
                copy.name += "." + std::to_string(j * nu + i + 1);
                copy.position = l.position + du * double(i) + dv * double(j);
                if (!(length(copy.position) <= kMaxCoordinate))
                    n["array"].fail("a copy lies beyond 1e7 m from the origin");
            }
            if (!names.insert(copy.name).second)
                n.fail("luminaire '" + copy.name + "' is defined twice");
            scene.luminaires.push_back(std::move(copy));
        }
}

void read_settings(const Node& n, Settings& s) {
    n.expect_object({"max_patch_area", "solver", "tolerance", "seed", "threads", "rays_per_patch",
                     "sensor_rays", "max_iterations", "refine", "refine_threshold", "matrix_free",
                     "mesh", "fix_orientation", "error_estimate", "comment"});
    if (n.has("max_patch_area")) {
        s.max_patch_area = n["max_patch_area"].positive();
        s.max_patch_area_given = true;
    }
    if (n.has("tolerance")) s.tolerance_given = true;
    if (n.has("mesh")) {
        const std::string m = n["mesh"].string();
        if (m != "uniform" && m != "hierarchical")
            n["mesh"].fail("'" + m + "' is not a mesh method (uniform, hierarchical)");
        s.hierarchical = m == "hierarchical";
    }
    if (n.has("solver")) {
        const std::string name = n["solver"].string();
        if (!parse_solver(name, s.solver))
            n["solver"].fail("'" + name + "' is not a solver (" + solver_names() + ")");
    }
    if (n.has("tolerance")) {
        s.tolerance = n["tolerance"].number();
        if (!(s.tolerance > 0 && s.tolerance < 1)) n["tolerance"].fail("must be in (0, 1)");
    }
    if (n.has("seed")) s.seed = uint64_t(n["seed"].integer(0, (1L << 53)));
    if (n.has("threads")) s.threads = int(n["threads"].integer(0, 1024));
    if (n.has("rays_per_patch")) s.rays_per_patch = int(n["rays_per_patch"].integer(1, 1 << 24));
    if (n.has("sensor_rays")) s.sensor_rays = int(n["sensor_rays"].integer(1, 1 << 24));
    if (n.has("max_iterations")) s.max_iterations = int(n["max_iterations"].integer(1, 1L << 30));
    if (n.has("matrix_free")) s.matrix_free = n["matrix_free"].boolean();
    if (n.has("fix_orientation")) s.fix_orientation = n["fix_orientation"].boolean();
    if (n.has("error_estimate")) s.error_estimate = n["error_estimate"].boolean();
    if (n.has("refine")) s.refine_passes = int(n["refine"].integer(0, 8));
    if (n.has("refine_threshold"))
        s.refine_threshold = n["refine_threshold"].number_in(1e-3, 10, false, "1e-3 to 10");
}

// A scene without emitters is valid (it solves to zero), and a building a
// few centimetres across may be one drawn in metres with "units": "mm": both
// are said.
void scene_warnings(Scene& scene, const std::string& units) {
    bool emits = false;
    for (const auto& p : scene.polygons)
        emits = emits || !scene.materials[size_t(p.material)].exitance.is_zero();
    for (const Luminaire& l : scene.luminaires) emits = emits || l.lumens() > 0;
    emits = emits || scene.sky.has_value();
    if (!emits && !scene.polygons.empty())
        scene.warnings.push_back(scene.source +
                                 ": no surface emits light (no material has \"emission\") "
                                 "and no luminaire has output: every result is 0");
    Vec3 lo(HUGE_VAL, HUGE_VAL, HUGE_VAL), hi(-HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
    for (const auto& p : scene.polygons)
        for (const Vec3& v : p.vertices) {
            lo = vmin(lo, v);
            hi = vmax(hi, v);
        }
    const double size = scene.polygons.empty() ? 0 : length(hi - lo);
    char b[160];
    if (size > 0 && size < 0.1) {
        std::snprintf(
            b, sizeof b,
            ": the scene is %.3g mm across (units \"%s\"): if it is a room, are the units right?",
            size * 1e3, units.c_str());
        scene.warnings.push_back(scene.source + b);
    } else if (size > 2e4) {
        std::snprintf(b, sizeof b,
                      ": the scene is %.3g km across (units \"%s\"): are the units right?",
                      size * 1e-3, units.c_str());
        scene.warnings.push_back(scene.source + b);
    }
}

}  // namespace

// Nesting deeper than any scene needs would only exhaust the stack of the
// recursive printers; reject it before parsing. Returns the line, or 0.
size_t excessive_nesting(const std::string& text, int limit) {
    int depth = 0;
    bool in_string = false;
    size_t line = 1;
    for (size_t i = 0; i < text.size(); ++i) {
        char c = text[i];
        if (c == '\n') ++line;
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                in_string = false;
        } else if (c == '"')
            in_string = true;
        else if (c == '[' || c == '{') {
            if (++depth > limit) return line;
        } else if (c == ']' || c == '}')
            --depth;
    }
    return 0;
}

// A key that appears twice in one object: JSON parsers keep the last value
// without a word (RFC 8259 leaves it open), so a scene that says "reflectance"
// twice would silently lose one. Returns the second one's line (0: none).
size_t duplicate_key(const std::string& text, std::string& key) {
    struct Level {
        bool object;
        std::set<std::string> keys;
    };
    std::vector<Level> stack;
    size_t line = 1;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '\n') ++line;
        if (c == '{' || c == '[')
            stack.push_back({c == '{', {}});
        else if ((c == '}' || c == ']') && !stack.empty())
            stack.pop_back();
        else if (c == '"') {
            const size_t start = ++i, at = line;
            for (; i < text.size() && text[i] != '"'; ++i) {
                if (text[i] == '\\')
                    ++i;
                else if (text[i] == '\n')
                    ++line;
            }
            size_t j = i + 1;
            while (j < text.size() && std::isspace((unsigned char)text[j])) ++j;
            if (j < text.size() && text[j] == ':' && !stack.empty() && stack.back().object &&
                !stack.back().keys.insert(text.substr(start, i - start)).second) {
                key = text.substr(start, i - start);
                return at;
            }
        }
    }
    return 0;
}

Scene read_scene_text(const std::string& text, const std::string& file) {
    if (size_t line = excessive_nesting(text, 64))
        throw InputError(file + ":" + std::to_string(line) + ": JSON nested deeper than 64 levels");
    json root;
    try {
        root = json::parse(text);
    } catch (const json::parse_error& e) {
        // Turn the byte offset into a line and column.
        size_t line = 1, col = 1;
        for (size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
            if (text[i] == '\n') {
                ++line;
                col = 1;
            } else
                ++col;
        }
        std::string what = e.what();
        size_t p = what.find("syntax error");
        throw InputError(file + ":" + std::to_string(line) + ":" + std::to_string(col) +
                         ": invalid JSON: " + (p == std::string::npos ? what : what.substr(p)));
    } catch (const json::exception& e) {
        // e.g. out_of_range 406, a number such as 1e999 that overflows a double
        // Find the offending literal to name its line.
        size_t line = 1;
        for (size_t i = 0; i < text.size(); ++i) {
            if (text[i] == '\n') ++line;
            bool start =
                (text[i] == '-' || std::isdigit((unsigned char)text[i])) &&
                (i == 0 || !(std::isalnum((unsigned char)text[i - 1]) || text[i - 1] == '.'));
            if (!start) continue;
            size_t j = i + 1;
            while (j < text.size() &&
                   (std::isdigit((unsigned char)text[j]) || std::strchr(".eE+-", text[j])))
                ++j;
            std::string tok = text.substr(i, j - i);
            if (std::isinf(std::strtod(tok.c_str(), nullptr)))
                throw InputError(file + ":" + std::to_string(line) + ": number " +
                                 tok.substr(0, 24) + " is out of range (numbers must be finite)");
            i = j - 1;
        }
        std::string what = e.what();
        size_t p = what.find("] ");
        throw InputError(file +
                         ": invalid JSON: " + (p == std::string::npos ? what : what.substr(p + 2)));
    }
    {
        std::string key;
        if (size_t line = duplicate_key(text, key))
            throw InputError(file + ":" + std::to_string(line) + ": the key \"" +
                             key.substr(0, 64) +
                             "\" appears twice in one object (the first would be ignored)");
    }
    Node top{root, "", file};
    top.expect_object({"radsim", "name", "units", "materials", "surfaces", "sensors", "cameras",
                       "luminaires", "maintenance_factor", "site", "sky", "settings", "comment",
                       "description"});
    if (!top.has("radsim")) top.fail("missing \"radsim\": 1 (the format version)");
    if (top["radsim"].number() != 1)
        top["radsim"].fail("format version " + top["radsim"].describe() +
                           " is not supported (only 1)");

    Scene scene;
    scene.source = file;
    scene.name = "scene";
    {
        size_t s = file.find_last_of('/');
        std::string base = s == std::string::npos ? file : file.substr(s + 1);
        if (base.size() > 5 && base.substr(base.size() - 5) == ".json")
            base = base.substr(0, base.size() - 5);
        if (!base.empty()) scene.name = base;
    }
    if (top.has("name")) {
        scene.name = top["name"].string();
        if (scene.name.empty() || scene.name.find_first_of("/\\\"\n") != std::string::npos ||
            scene.name == "." || scene.name == "..")
            top["name"].fail("must be a non-empty name without slashes, quotes or newlines");
    }
    double unit = 1.0;
    if (top.has("units")) {
        std::string u = top["units"].string();
        if (!unit_scale(u, unit))
            top["units"].fail("'" + u + "' is not a unit (mm, cm, m, in, ft)");
    }
    if (top.has("materials")) {
        Node mats = top["materials"];
        if (!mats.j.is_object()) mats.fail("must be an object of name -> material");
        for (auto it = mats.j.begin(); it != mats.j.end(); ++it) {
            Node m{it.value(), "materials." + it.key(), file};
            scene.add_material(read_material(m, it.key()));
        }
    }
    if (!top.has("surfaces")) top.fail("missing \"surfaces\": the scene has no geometry");
    Node surf = top["surfaces"];
    if (!surf.j.is_array()) surf.fail("must be an array, got " + surf.describe());
    std::string dir = dir_of(file);
    for (size_t i = 0; i < surf.j.size(); ++i) read_surface(surf.at(i), scene, unit, dir);
    if (scene.polygons.empty()) surf.fail("the scene has no surfaces (nothing to light)");
    if (top.has("sensors")) {
        Node sn = top["sensors"];
        if (!sn.j.is_array()) sn.fail("must be an array of sensor sets");
        for (size_t i = 0; i < sn.j.size(); ++i) read_sensor_set(sn.at(i), scene, unit, i);
    }
    if (top.has("cameras")) {
        Node cn = top["cameras"];
        if (!cn.j.is_object()) cn.fail("must be an object of name -> camera");
        for (auto it = cn.j.begin(); it != cn.j.end(); ++it)
            read_camera(Node{it.value(), "cameras." + it.key(), file}, it.key(), scene, unit);
    }
    if (top.has("luminaires")) {
        Node ln = top["luminaires"];
        if (!ln.j.is_array()) ln.fail("must be an array of luminaires");
        if (ln.j.size() > 100000) ln.fail("more than 100000 luminaires");
        std::set<std::string> names;
        for (size_t i = 0; i < ln.j.size(); ++i)
            read_luminaire(ln.at(i), scene, unit, dir, i, names);
    }
    if (top.has("maintenance_factor")) {
        scene.maintenance_factor =
            top["maintenance_factor"].number_in(0, 1, false, "a factor in (0, 1]");
        if (!(scene.maintenance_factor > 0))
            top["maintenance_factor"].fail("must be greater than 0");
        for (Luminaire& l : scene.luminaires) l.scale *= scene.maintenance_factor;
    }
    const Site site = top.has("site") ? read_site(top["site"]) : Site{};
    if (top.has("sky")) scene.sky = read_sky(top["sky"], site, top.has("site"));
    if (top.has("settings")) read_settings(top["settings"], scene.settings);
    scene.resolve_emission();
    scene_warnings(scene, top.has("units") ? top["units"].string() : std::string("m"));
    return scene;
}

Scene read_scene_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the scene file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(path + ": cannot read the scene file");
    std::string text = ss.str();
    if (text.size() > (size_t(1) << 30))
        throw InputError(path + ": the scene file is larger than 1 GiB");
    return read_scene_text(text, path);
}

}  // namespace radsim
