#include "pipeline/checkpoint.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/output_file.h"
#include "core/sampling.h"
#include "pipeline/bytes.h"

namespace radsim {

namespace {
const char kMagic[8] = {'R', 'S', 'C', 'K', 'P', 'T', '1', '\n'};

template <class T>
bool get(std::istream& in, T& v) {
    return bool(in.read(reinterpret_cast<char*>(&v), sizeof v));
}
}  // namespace

uint64_t checkpoint_fingerprint(const PatchMesh& m, const Settings& s) {
    uint64_t h = mix64(m.size() + 0x51ed27);
    for (size_t i = 0; i < m.size(); ++i) {
        h = mix64(h ^ double_bits(m.area[i]));
        h = mix64(h ^ double_bits(m.centroid[i].x) ^ (double_bits(m.centroid[i].y) << 1) ^
                  (double_bits(m.centroid[i].z) << 2));
        // The facing: a polygon wound the other way keeps area and centroid.
        h = mix64(h ^ double_bits(m.normal[i].x) ^ (double_bits(m.normal[i].y) << 1) ^
                  (double_bits(m.normal[i].z) << 2));
        // Each channel: a colour's channels swapped keep its sum.
        for (const Rgb& c : {m.reflectance[i], m.exitance[i]})
            h = mix64(h ^ double_bits(c.r) ^ (double_bits(c.g) << 1) ^ (double_bits(c.b) << 2));
        if (m.glazed()) {  // (nothing glazed: as before)
            const Rgb& t = m.transmittance[i];
            h = mix64(h ^ double_bits(t.r) ^ (double_bits(t.g) << 1) ^ (double_bits(t.b) << 2));
        }
        if (m.diffusing()) {
            const Rgb& t = m.diffuse_transmittance[i];
            h = mix64(h ^ double_bits(t.r) ^ (double_bits(t.g) << 1) ^ (double_bits(t.b) << 2));
        }
    }
    h = mix64(h ^ s.seed);
    h = mix64(h ^ uint64_t(s.rays_per_patch));
    return h;
}

void write_checkpoint(const std::string& path, uint64_t fp, const SolverState& st) {
    std::string out(kMagic, 8);
    put_bytes(out, fp);
    const std::string method =
        solver_name(st.method);  // by name: the file outlives the enum's order
    uint32_t ml = uint32_t(method.size());
    put_bytes(out, ml);
    out += method;
    put_bytes(out, int64_t(st.iterations));
    put_bytes(out, uint64_t(st.radiosity.size()));
    for (const Rgb& c : st.radiosity) put_bytes(out, c);
    put_bytes(out, uint64_t(st.unshot.size()));
    for (const Rgb& c : st.unshot) put_bytes(out, c);
    write_file_atomic(path, out);
}

std::optional<SolverState> read_checkpoint(const std::string& path, uint64_t fp) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    auto bad = [&](const std::string& why) {
        return InputError(path + ": not a usable checkpoint: " + why);
    };
    char magic[8];
    if (!in.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0)
        throw bad("not a radsim checkpoint file");
    uint64_t f;
    uint32_t ml;
    if (!get(in, f) || !get(in, ml) || ml > 64) throw bad("truncated header");
    if (f != fp)
        throw bad(
            "it belongs to another scene, mesh, seed or rays_per_patch (delete it to start "
            "afresh)");
    SolverState st;
    std::string method(ml, '\0');
    int64_t it;
    uint64_t n, u;
    if (!in.read(&method[0], ml) || !get(in, it) || !get(in, n) || n > (1ull << 32))
        throw bad("truncated header");
    if (!parse_solver(method, st.method)) throw bad("unknown solver '" + method + "'");
    st.iterations = long(it);
    st.radiosity.resize(n);
    for (auto& c : st.radiosity)
        if (!get(in, c)) throw bad("truncated");
    if (!get(in, u) || (u != 0 && u != n)) throw bad("truncated");
    st.unshot.resize(u);
    for (auto& c : st.unshot)
        if (!get(in, c)) throw bad("truncated");
    for (auto& c : st.radiosity)
        if (!std::isfinite(c.r + c.g + c.b)) throw bad("non-finite values");
    return st;
}

}  // namespace radsim
