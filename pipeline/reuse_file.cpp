#include "pipeline/reuse_file.h"

#include <fstream>
#include <functional>
#include <string_view>

#include "pipeline/bytes.h"
#include "pipeline/mesh_bytes.h"

namespace radsim {

namespace {

const char kMagic[8] = {'R', 'S', 'R', 'E', 'U', '3', '\n', '\0'};

// Every field of FormFactorStats (form_factors.h) and the matrix.
void put_form_factors(std::string& out, const FormFactors& ff) {
    put_vector(out, ff.escape);
    put_vector(out, ff.back);
    put_vector(out, ff.row_sum);
    put_vector(out, ff.through);
    put_vector(out, ff.back_start);
    put_vector(out, ff.back_hits);
    for (uint64_t v :
         {uint64_t(ff.rays), uint64_t(int64_t(ff.rays_per_patch)), uint64_t(ff.skipped_rows),
          uint64_t(ff.unlit_rows), uint64_t(ff.near_pairs), uint64_t(ff.emitter_patches),
          uint64_t(int64_t(ff.emitter_points)), uint64_t(ff.visibility_skipped),
          uint64_t(ff.shafts_tested), uint64_t(ff.shafts_clear), uint64_t(ff.shafts_blocked),
          uint64_t(int64_t(ff.balance_iterations)), uint64_t(ff.rows_over_one)})
        put_bytes(out, v);
    for (double v : {ff.balance_error, ff.balance_mean_error, ff.excess_area}) put_bytes(out, v);
    std::vector<int> excess_material;
    std::vector<double> excess_m2;
    for (const auto& [m, a] : ff.excess_by_material)
        excess_material.push_back(m), excess_m2.push_back(a);
    put_vector(out, excess_material);
    put_vector(out, excess_m2);
    const auto& G = ff.G;  // compressed, row-major
    put_bytes(out, int64_t(G.rows()));
    put_bytes(out, int64_t(G.cols()));
    put_vector(out, std::vector<int>(G.outerIndexPtr(), G.outerIndexPtr() + G.outerSize() + 1));
    put_vector(out, std::vector<int>(G.innerIndexPtr(), G.innerIndexPtr() + G.nonZeros()));
    put_vector(out, std::vector<float>(G.valuePtr(), G.valuePtr() + G.nonZeros()));
}

bool get_form_factors(ByteReader& rd, size_t patches, FormFactors& ff) {
    rd.get_vector(ff.escape);
    rd.get_vector(ff.back);
    rd.get_vector(ff.row_sum);
    rd.get_vector(ff.through);
    rd.get_vector(ff.back_start);
    rd.get_vector(ff.back_hits);
    uint64_t u[13];
    for (uint64_t& v : u) rd.get(v);
    ff.rays = size_t(u[0]);
    ff.rays_per_patch = int(int64_t(u[1]));
    ff.skipped_rows = size_t(u[2]);
    ff.unlit_rows = size_t(u[3]);
    ff.near_pairs = size_t(u[4]);
    ff.emitter_patches = size_t(u[5]);
    ff.emitter_points = int(int64_t(u[6]));
    ff.visibility_skipped = u[7] != 0;
    ff.shafts_tested = size_t(u[8]);
    ff.shafts_clear = size_t(u[9]);
    ff.shafts_blocked = size_t(u[10]);
    ff.balance_iterations = int(int64_t(u[11]));
    ff.rows_over_one = size_t(u[12]);
    rd.get(ff.balance_error);
    rd.get(ff.balance_mean_error);
    rd.get(ff.excess_area);
    std::vector<int> excess_material;
    std::vector<double> excess_m2;
    rd.get_vector(excess_material);
    rd.get_vector(excess_m2);
    int64_t rows = 0, cols = 0;
    rd.get(rows);
    rd.get(cols);
    std::vector<int> outer, inner;
    std::vector<float> values;
    rd.get_vector(outer);
    rd.get_vector(inner);
    rd.get_vector(values);
    const size_t n = patches;
    if (!rd.ok || ff.escape.size() != n || ff.back.size() != n || ff.row_sum.size() != n ||
        (!ff.through.empty() && ff.through.size() != n) ||
        (!ff.back_start.empty() && ff.back_start.size() != n + 1) ||
        excess_material.size() != excess_m2.size() || rows != int64_t(n) || cols != int64_t(n) ||
        outer.size() != n + 1 || inner.size() != values.size() || outer.front() != 0 ||
        size_t(outer.back()) != inner.size())
        return false;
    if (!ff.back_start.empty() && ff.back_start.back() != ff.back_hits.size()) return false;
    for (size_t i = 0; i < n; ++i)
        if (outer[i] > outer[i + 1]) return false;
    for (int c : inner)
        if (c < 0 || c >= int(n)) return false;
    for (const auto& h : ff.back_hits)
        if (h.patch < 0 || h.patch >= int(n)) return false;
    for (size_t k = 0; k < excess_material.size(); ++k)
        ff.excess_by_material.push_back({excess_material[k], excess_m2[k]});
    ff.G = Eigen::Map<const Eigen::SparseMatrix<float, Eigen::RowMajor, int>>(
        Eigen::Index(n), Eigen::Index(n), Eigen::Index(values.size()), outer.data(), inner.data(),
        values.data());
    return true;
}

uint64_t checksum(std::string_view bytes) { return std::hash<std::string_view>{}(bytes); }

}  // namespace

std::string reuse_file_data(const RunResult& r) {
    if (r.mesh_key == 0) return "";
    const bool with_ff = r.ff_key != 0 && r.ff.G.rows() == Eigen::Index(r.mesh.size()) &&
                         double(r.ff.G.nonZeros()) * 8 <= kReuseFormFactorBytes;
    std::string out(kMagic, 8);
    put_bytes(out, r.mesh_key);
    put_bytes(out, uint64_t(0));  // the checksum, filled in below
    // Field by field where a struct has padding (its bytes are not the same
    // from run to run); MeshingStats has none.
    static_assert(sizeof(MeshingStats) == 9 * sizeof(size_t) + 8 * sizeof(double),
                  "MeshingStats changed: check it has no padding, or write it field by field");
    put_bytes(out, r.mesh_stats);
    put_bytes(out, r.patch_size.area);
    put_bytes(out, r.patch_size.mean_free_path);
    put_bytes(out, uint8_t(uint8_t(r.patch_size.from_scene) | uint8_t(r.patch_size.budget) << 1));
    put_bytes(out, uint64_t(r.mesh_warnings.size()));
    for (const std::string& w : r.mesh_warnings) {
        put_bytes(out, uint64_t(w.size()));
        out += w;
    }
    put_mesh(out, r.mesh);
    put_bytes(out, with_ff ? r.ff_key : uint64_t(0));
    if (with_ff) put_form_factors(out, r.ff);
    const uint64_t sum = checksum(std::string_view(out).substr(24));
    std::memcpy(out.data() + 16, &sum, 8);
    return out;
}

bool read_reuse_file(const std::string& path, uint64_t mesh_key, ReuseCache& cache) {
    {
        ReuseCache empty;
        empty.keep = cache.keep;
        cache = std::move(empty);
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    // The key first: a file of another mesh is not read further.
    char head[16];
    if (!in.read(head, 16) || std::memcmp(head, kMagic, 8) != 0) return false;
    uint64_t stored_key = 0;
    std::memcpy(&stored_key, head + 8, 8);
    if (stored_key != mesh_key) return false;
    // Read whole into one buffer (a stream's copy would double the peak).
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (!(size >= 24)) return false;
    std::string bytes(size_t(size), '\0');
    in.seekg(0);
    if (!in.read(bytes.data(), size)) return false;
    uint64_t sum = 0;
    std::memcpy(&sum, bytes.data() + 16, 8);
    if (sum != checksum(std::string_view(bytes).substr(24))) return false;
    ByteReader rd{bytes, 24};
    ReuseCache c;
    c.keep = cache.keep;
    rd.get(c.mesh_stats);
    rd.get(c.patch_size.area);
    rd.get(c.patch_size.mean_free_path);
    uint8_t flags = 0;
    rd.get(flags);
    c.patch_size.from_scene = flags & 1;
    c.patch_size.budget = flags & 2;
    uint64_t warnings = 0;
    rd.get(warnings);
    if (!rd.ok || warnings > bytes.size()) return false;
    for (uint64_t k = 0; k < warnings; ++k) {
        uint64_t len = 0;
        rd.get(len);
        if (!rd.ok || len > bytes.size() - rd.at) return false;
        c.mesh_warnings.emplace_back(bytes.data() + rd.at, size_t(len));
        rd.at += size_t(len);
    }
    if (!get_mesh(rd, c.mesh)) return false;
    uint64_t ff_key = 0;
    rd.get(ff_key);
    if (!rd.ok) return false;
    if (ff_key != 0 && !get_form_factors(rd, c.mesh.size(), c.ff)) return false;
    if (rd.at != bytes.size()) return false;
    c.mesh_key = mesh_key;
    c.ff_key = ff_key;
    cache = std::move(c);
    return true;
}

}  // namespace radsim
