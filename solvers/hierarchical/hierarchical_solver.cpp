#include "solvers/hierarchical/hierarchical_solver.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "core/check.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/sampling.h"
#include "solvers/hierarchical/hierarchy.h"
#include "solvers/hierarchical/link_estimate.h"
#include "solvers/lights/sky_light.h"

namespace radsim {

namespace {
double grey(const Rgb& c) { return c.sum() / 3; }

// What the oracle decided for a link (held in Link::checked until the round ends).
enum Decision : uint8_t {
    kUnchecked = 0,
    kKeep = 1,
    kSplitReceiver = 2,
    kSplitSource = 3,
    kDrop = 4
};

// A node's direct light from the luminaires and the sky (their first shot):
// its front's mean irradiance, that mean's standard error (grey), and the
// luminaires' part, the luminaires' light on its back (one-sided surfaces,
// absorbed there) and the sun's part (grey W/m²).
struct Direct {
    Rgb h;
    float sigma = 0, lum = 0, lum_back = 0, sun = 0;
    float glazed = 0, sky_glazed = 0;  // of h, what crossed clear glass (grey; the sky's part)
};

class HierarchicalSolver {
  public:
    HierarchicalSolver(const SceneGeometry& geo, const HierarchicalOptions& opt)
        : geo_(geo), h_(geo.mesh()), opt_(opt) {
        eps_ = opt.tolerance;
        min_area_ = opt.min_area > 0 ? opt.min_area : 1e-12 * geo.diagonal() * geo.diagonal();
        solve_tolerance_ = opt.solve_tolerance > 0 ? opt.solve_tolerance : opt.tolerance / 20;
        if (geo.rooms().size() > 0) {
            std::vector<int> room(h_.input_elements());
            for (size_t e = 0; e < room.size(); ++e) room[e] = geo.rooms().room_of(e);
            h_.set_rooms(room);
        }
    }
    HierarchicalResult run();

  private:
    size_t roots() const { return h_.input_elements(); }
    template <class F>
    void for_children(uint32_t n, F&& f) const {
        const HNode& k = h_.nodes[n];
        if (k.cluster && k.children == 0)
            for (uint32_t i = k.first; i < k.last; ++i) f(uint32_t(h_.order[i]));
        else
            for (uint32_t c = k.child; c < k.child + k.children; ++c) f(c);
    }
    void grow();
    // What a surface node sends on of the irradiance it takes: its
    // reflectance, and a diffusing pane's transmittance (out of its twin).
    double sends(uint32_t n) const {
        const size_t root = size_t(h_.nodes[n].root);
        const PatchMesh& c = h_.coarse();
        return grey(c.reflectance[root]) +
               (c.diffuses(root) ? grey(c.diffuse_transmittance[root]) : 0.0);
    }
    bool lit() const { return opt_.lights || opt_.sky; }
    bool diffusing() const { return h_.coarse().diffusing(); }
    void diffuse_through();
    Direct direct_on(const Vec3 tri[3], int root, int side, uint64_t key) const;
    void light_new(size_t first);
    size_t refine_direct();
    uint8_t decide(uint32_t p, const Link& l) const;
    size_t refine();
    double sweep();
    bool solve(double& change);
    Rgb push_pull(uint32_t n, const Rgb& above, double& change);
    void pull_clusters();
    void update_floor();
    double probe_escape();
    void export_leaves(HierarchicalResult& out);
    void shot_totals(HierarchicalResult& out);
    std::vector<double> leaf_row_sums(std::vector<double>* errors = nullptr) const;
    void row_sums();
    void measure_coverage();
    void check_memory();

    const SceneGeometry& geo_;
    Hierarchy h_;
    HierarchicalOptions opt_;
    // The oracle's constants (measured on the closed box and the Cornell box;
    // docs/accuracy.md): links below a 16th of the receiver's radiosity share
    // an absolute bound, the kernel's variation across a receiver may be 4x
    // the tolerance, and receivers below a 64th of their input element carry
    // errors in proportion to their area.
    double small_share_ = 1.0 / 16, across_factor_ = 4, small_area_ = 1.0 / 64;
    double eps_ = 1e-2, min_area_ = 0, solve_tolerance_ = 1e-3, floor_ = 0, emitted_ = 0;
    std::vector<Rgb> B_, own_, leaf_irradiance_;
    std::vector<float> bmax_, bmin_;
    std::vector<float> row_error_;       // per node: a leaf's measured row sum over its links' sum
    std::vector<float> row_scale_;       // the same where normalise_rows (empty: 1)
    std::vector<float> missed_, backs_;  // per node: a leaf's rays that left, that hit a back
    // Per node: a leaf's rays that crossed clear glass, and that landed on a
    // surface's front beyond it (x the panes' transmittance).
    std::vector<float> crossed_, landed_;
    std::vector<Rgb> through_;  // per node: what a diffusing leaf sends on from its twin's side
    std::vector<uint32_t> leaf_nodes_;   // per exported patch: its node
    std::vector<Direct> direct_;         // per surface node, with luminaires or a sky
    std::vector<uint8_t> direct_state_;  // 0: to be lit; 1: lit; 2: lit, its variation checked
    mutable std::atomic<uint64_t> direct_rays_{0};
    HierarchicalStats stats_;
    std::vector<double> history_;
};

// New nodes (from splits) start from their parent's radiosity, and the new
// surface nodes are lit (light_new).
void HierarchicalSolver::grow() {
    const size_t old = B_.size(), n = h_.nodes.size();
    if (lit()) {
        direct_.resize(n);
        direct_state_.resize(n, 0);
    }
    B_.resize(n);
    if (diffusing()) through_.resize(n);
    own_.resize(n);
    leaf_irradiance_.resize(n);
    bmax_.resize(n);
    bmin_.resize(n);
    for (size_t i = old; i < n; ++i) {
        const uint32_t parent = h_.nodes[i].parent;
        if (parent == kNoNode || i < roots()) continue;
        B_[i] = B_[parent];
        leaf_irradiance_[i] = leaf_irradiance_[parent];
        bmax_[i] = bmax_[parent];
        bmin_[i] = bmin_[parent];
    }
    light_new(old);
}

// The node's key: (its parent, which child) below an input element, (none,
// the element) for one, so a child's light can be estimated before it exists.
uint64_t direct_key(uint64_t seed, uint32_t parent, uint64_t which) {
    return stream_key(seed, Stream::HierarchyDirect, parent, which);
}

Direct HierarchicalSolver::direct_on(const Vec3 tri[3], int root, int side, uint64_t key) const {
    Direct d;
    size_t rays = 0;
    double var = 0;
    const Vec3 centre = (tri[0] + tri[1] + tri[2]) / 3.0;
    const double area = 0.5 * length(cross(tri[1] - tri[0], tri[2] - tri[0]));
    if (opt_.lights && side == 0) {
        for (size_t l = 0; l < opt_.lights->size(); ++l) {
            const PointLights::TriangleLight t =
                opt_.lights->on_triangle(l, tri, centre, area, root, derive_key(key, l), &rays);
            d.h += Rgb(t.front);
            d.lum += float(t.front);
            d.lum_back += float(t.back);
            d.glazed += float(t.glazed);
            var += t.sigma * t.sigma;
        }
    }
    if (opt_.sky) {
        // Scratch space of the thread's own, kept from node to node.
        thread_local std::vector<Ray> r;
        thread_local std::vector<Hit> h;
        const uint64_t k = derive_key(key, uint64_t(-1) - uint64_t(side));
        const SkyOnTriangle t =
            sky_on_triangle(geo_, *opt_.sky, tri, root, side,
                            {derive_key(k, 0), derive_key(k, 1), derive_key(k, 2)}, 64, rays, r, h);
        d.h += t.irradiance;
        d.sun = float(t.sun);
        d.glazed += float(t.through);
        d.sky_glazed = float(t.through);
        var += t.sigma * t.sigma;
    }
    d.sigma = float(std::sqrt(var));
    direct_rays_ += rays;
    return d;
}

// Lights the surface nodes from `first` on that are not lit yet.
void HierarchicalSolver::light_new(size_t first) {
    if (!lit()) return;
    const size_t n = h_.nodes.size();
    tbb::parallel_for(tbb::blocked_range<size_t>(first, n, 16), [&](const auto& range) {
        for (size_t i = range.begin(); i < range.end(); ++i) {
            const HNode& k = h_.nodes[i];
            if (k.cluster || direct_state_[i] != 0) continue;
            const uint64_t key =
                k.parent == kNoNode ? direct_key(opt_.seed, kNoNode, i)
                                    : direct_key(opt_.seed, k.parent, i - h_.nodes[k.parent].child);
            direct_[i] = direct_on(k.v, k.root, 0, key);
            direct_state_[i] = 1;
        }
    });
}

// Refinement for the direct light (the luminaires' and the sky's first
// shot, which no link carries): a leaf whose four children's direct light
// differs from their mean by more than its noise allows (twice the
// estimates' standard errors) and, reflected, by more than the links'
// bound on the variation across a receiver (across_factor x tolerance of
// its radiosity + the floor) is split, and its children checked in turn,
// down to the resolution area. The children are then lit afresh: kept, the
// estimates it was decided by would be biased (chosen for their spread).
// Returns the number of leaves split.
size_t HierarchicalSolver::refine_direct() {
    if (!lit()) return 0;
    size_t total = 0;
    for (;;) {
        check_stop();
        std::vector<uint32_t> check;
        for (size_t p = 0; p < h_.nodes.size(); ++p) {
            const HNode& k = h_.nodes[p];
            if (k.cluster || k.children != 0 || direct_state_[p] == 2) continue;
            direct_state_[p] = 2;
            const bool resolved = k.area <= opt_.resolution_area;
            if (resolved || k.level >= opt_.max_level || k.area * 0.25 < min_area_) continue;
            if (direct_[p].h.is_zero() || sends(uint32_t(p)) <= 0) continue;
            check.push_back(uint32_t(p));
        }
        if (check.empty()) break;
        std::vector<uint8_t> split(check.size(), 0);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, check.size(), 4), [&](const auto& range) {
            for (size_t i = range.begin(); i < range.end(); ++i) {
                const uint32_t p = check[i];
                const HNode& k = h_.nodes[p];
                const Vec3 a = k.v[0], b = k.v[1], c = k.v[2];
                const Vec3 ab = (a + b) * 0.5, bc = (b + c) * 0.5, ca = (c + a) * 0.5;
                const Vec3 tris[4][3] = {{a, ab, ca}, {ab, b, bc}, {ca, bc, c}, {ab, bc, ca}};
                std::array<Direct, 4> est;
                double mean = 0;
                for (int j = 0; j < 4; ++j) {
                    est[size_t(j)] =
                        direct_on(tris[j], k.root, 0, direct_key(opt_.seed, p, 8 + uint64_t(j)));
                    mean += grey(est[size_t(j)].h) / 4;
                }
                double err = 0;
                for (const Direct& d : est)
                    err = std::max(err, std::fabs(grey(d.h) - mean) - 2.0 * double(d.sigma));
                const double small = h_.nodes[size_t(k.root)].area * small_area_;
                const double tol =
                    across_factor_ * eps_ * (grey(B_[p]) + floor_) * std::max(1.0, small / k.area);
                split[i] = sends(p) * err > tol;
            }
        });
        for (size_t i = 0; i < check.size(); ++i)
            if (split[i]) h_.split(check[i]), ++total;
        grow();
        check_memory();
    }
    stats_.direct_refinements += total;
    return total;
}

uint8_t HierarchicalSolver::decide(uint32_t p, const Link& l) const {
    const HNode& r = h_.nodes[p];
    const HNode& q = h_.nodes[l.src];
    if (q.cluster && h_.holds(l.src, r.root)) return kSplitSource;
    if (l.F == 0 && l.err == 0) return kDrop;
    // rho: what the receiver sends on (a diffusing pane's transmittance too).
    // A black receiver's radiosity does not depend on its links, but what it
    // absorbs does, and the energy balance counts that: its links are held
    // to the tolerance of the irradiance they carry (rho taken as 1, its own
    // radiosity, an emitter's exitance, as 0).
    const double rho_p = sends(p);
    const bool black = rho_p <= 0;
    const double rho = black ? 1.0 : rho_p, b_p = black ? 0.0 : grey(B_[p]);
    // The error the link puts into B_p, against its share: relative to its
    // own contribution rho F B_q (so that the receiver's errors sum to at
    // most eps of what it reflects), or, for links too small to matter, a
    // small share of eps (B_p + floor). The kernel's variation across the
    // receiver is held to a looser bound: pushed down as one mean, it errs
    // both ways over the receiver and averages out in what sees it.
    const double hi = bmax_[l.src], lo = bmin_[l.src];
    const double across = double(l.err_receiver), rest = double(l.err) - across;
    const double share =
        std::max(rho * double(l.F_decide) * grey(B_[l.src]), (b_p + floor_) * small_share_);
    const double error_mean = rho * (rest * hi + double(l.F_decide) * (hi - lo));
    const double error_across = rho * across * hi;
    // Below a 64th of its input element, a receiver's share of what any
    // sensor or image sees shrinks with its area (Hanrahan et al.'s BFA
    // criterion), and so the error it may carry grows: refinement by a
    // shared edge, where the kernel stays steep at every scale, ends.
    const double small = h_.nodes[size_t(r.root)].area * small_area_;
    const double tol = eps_ * share * std::max(1.0, small / r.area);
    // At the resolution area a receiver is split no further (for the kernel's
    // variation across it, a shadow's edge, or anything else): the source is
    // split instead, or the link kept. Its one value is then what a uniform
    // mesh's patch of that size would hold, and the sensors' gather (with its
    // near field) reads the leaves as it reads such patches.
    const bool resolved = r.area <= opt_.resolution_area;
    const bool split_receiver = !resolved && r.level < opt_.max_level && r.area * 0.25 >= min_area_;
    const bool split_source = q.cluster || (q.level < opt_.max_level && q.area * 0.25 >= min_area_);
    // What a black receiver absorbs is its links' mean: neither how it
    // spreads across the receiver nor a shadow's edge on it is seen by
    // anything, so only the mean's error splits (the source first, which
    // takes the error of the mean off the link without splitting a surface
    // nothing sees).
    if (black) {
        if (error_mean <= tol) return kKeep;
        return split_source ? kSplitSource : split_receiver ? kSplitReceiver : kKeep;
    }
    // A lamp's link that no shaft proves unoccluded (link_estimate.cpp) goes
    // down to the resolution area whatever its error: kept above it, push-pull
    // would spread a sliver of the lamp seen past a blocker over a shadow.
    if (l.partial == 2 && split_receiver) return kSplitReceiver;
    if (error_mean <= tol && (resolved || error_across <= across_factor_ * tol)) return kKeep;
    // Split the side whose variation dominates the error: the kernel's across
    // the receiver (the receiver), else the source's own (the source; for a
    // partly visible pair, the larger of the two).
    const double size_r = std::sqrt(r.area), size_q = q.cluster ? 2 * q.radius : std::sqrt(q.area);
    bool receiver_first = !resolved && error_across / across_factor_ > error_mean;
    if (l.partial == 1 && across <= rest) receiver_first = size_r > size_q;
    if (receiver_first && split_receiver) return kSplitReceiver;
    // A partly visible pair whose receiver is resolved: splitting a source
    // already no larger than it does not take the shadow's edge off the
    // receiver (a box standing on a floor hides part of every resolved
    // floor leaf along its foot, from every source), so the link is kept.
    // Split down to the receiver's size the source still finds a shadow
    // cast across it.
    if (l.partial == 1 && resolved && !q.cluster && size_q <= size_r) return kKeep;
    if (split_source) return kSplitSource;
    if (split_receiver) return kSplitReceiver;
    return kKeep;
}

size_t HierarchicalSolver::refine() {
    size_t changed = 0;
    tbb::enumerable_thread_specific<LinkCounters> counters;
    for (;;) {
        check_stop();
        // 1. The oracle on every link not yet accepted (parallel over receivers).
        const size_t n = h_.nodes.size();
        std::vector<uint8_t> busy(n, 0);
        tbb::enumerable_thread_specific<std::vector<uint32_t>> to_split;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const auto& range) {
            check_stop();  // a stop request ends the run within a second
            auto& split = to_split.local();
            for (size_t p = range.begin(); p < range.end(); ++p) {
                for (Link& l : h_.nodes[p].links) {
                    if (l.checked != kUnchecked) continue;
                    l.checked = decide(uint32_t(p), l);
                    if (l.checked == kKeep) continue;
                    busy[p] = 1;
                    if (l.checked == kSplitReceiver) split.push_back(uint32_t(p));
                    if (l.checked == kSplitSource && !h_.nodes[l.src].cluster)
                        split.push_back(l.src);
                }
            }
        });
        std::vector<uint32_t> work;
        for (size_t p = 0; p < n; ++p)
            if (busy[p]) work.push_back(uint32_t(p));
        if (work.empty()) break;
        // 2. Split what the links need, in a fixed order.
        std::vector<uint32_t> split;
        for (auto& s : to_split) split.insert(split.end(), s.begin(), s.end());
        std::sort(split.begin(), split.end());
        split.erase(std::unique(split.begin(), split.end()), split.end());
        for (uint32_t id : split) h_.split(id);
        grow();
        // 3. Replace each refined link by the links of its children (parallel
        // over receivers). Links moved to a receiver's children are appended
        // afterwards, sorted, so the result is the same for any thread count.
        struct Moved {
            uint32_t target;
            Link link;
        };
        tbb::enumerable_thread_specific<std::vector<Moved>> moved;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, work.size(), 16), [&](const auto& range) {
            check_stop();
            auto& out = moved.local();
            LinkCounters& count = counters.local();
            for (size_t w = range.begin(); w < range.end(); ++w) {
                const uint32_t p = work[w];
                std::vector<Link> kept, added;
                for (const Link& l : h_.nodes[p].links) {
                    if (l.checked == kKeep) {
                        kept.push_back(l);
                        continue;
                    }
                    if (l.checked == kDrop) continue;
                    count.shadow_splits += l.partial != 0;
                    if (l.checked == kSplitReceiver) {
                        const HNode& r = h_.nodes[p];
                        for (uint32_t c = r.child; c < r.child + r.children; ++c)
                            out.push_back({c, estimate_link(h_, geo_, c, l.src, opt_.seed, count)});
                    } else {
                        for_children(l.src, [&](uint32_t s) {
                            added.push_back(estimate_link(h_, geo_, p, s, opt_.seed, count));
                        });
                    }
                }
                for (const Link& l : added)
                    if (l.F != 0 || l.err != 0) kept.push_back(l);
                h_.nodes[p].links = std::move(kept);
            }
        });
        std::vector<Moved> all;
        for (auto& m : moved) all.insert(all.end(), m.begin(), m.end());
        std::sort(all.begin(), all.end(), [](const Moved& a, const Moved& b) {
            return a.target < b.target || (a.target == b.target && a.link.src < b.link.src);
        });
        for (const Moved& m : all)
            if (m.link.F != 0 || m.link.err != 0) h_.nodes[m.target].links.push_back(m.link);
        changed += work.size();
        progress_add(work.size());
        check_memory();
    }
    for (const LinkCounters& c : counters) {
        stats_.rays += c.rays;
        stats_.links_estimated += c.links;
        stats_.shadow_refinements += c.shadow_splits;
        stats_.culled_links += c.culled;
    }
    return changed;
}

// The irradiance gathered by n and its ancestors (`above`) goes down to the
// leaves, B = E + rho H there, and area-weighted means come back up
// (Hanrahan et al. 1991, PushPullRad). Returns n's radiosity; `change` gets
// the leaves' sum of A |B_new - B_old|.
Rgb HierarchicalSolver::push_pull(uint32_t n, const Rgb& above, double& change) {
    const HNode& k = h_.nodes[n];
    const Rgb H = above + own_[n];
    Rgb b;
    if (k.children == 0) {
        const Rgb Hs = row_scale_.empty() ? H : H * double(row_scale_[n]);
        b = h_.exitance(n) + h_.reflectance(n) * (direct_.empty() ? Hs : Hs + direct_[n].h);
        if (!through_.empty()) b += through_[n];
        leaf_irradiance_[n] = Hs;
        change += k.area * grey(Rgb(std::fabs(b.r - B_[n].r), std::fabs(b.g - B_[n].g),
                                    std::fabs(b.b - B_[n].b)));
        bmax_[n] = bmin_[n] = float(grey(b));
    } else {
        float hi = 0, lo = HUGE_VALF;
        for (uint32_t c = k.child; c < k.child + k.children; ++c) {
            b += push_pull(c, H, change) * (h_.nodes[c].area / k.area);
            hi = std::max(hi, bmax_[c]);
            lo = std::min(lo, bmin_[c]);
        }
        bmax_[n] = hi;
        bmin_[n] = lo;
    }
    RADSIM_DCHECK(std::isfinite(b.r) && std::isfinite(b.g) && std::isfinite(b.b),
                  "a hierarchy node's radiosity is finite");
    B_[n] = b;
    return b;
}

// Diffusing glazing (B_i = E_i + rho_i H_i + tau_twin H_twin): each
// diffusing leaf's twin sends on tau times what reached the leaf in the
// last sweep, its links' light and its direct light (a twin's leaves split
// with it, so twins are leaves together). Taken before the push-pull, so
// that the sweep reads one state whatever the thread order.
void HierarchicalSolver::diffuse_through() {
    if (through_.empty()) return;
    const PatchMesh& c = h_.coarse();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, h_.nodes.size(), 512), [&](const auto& range) {
        for (size_t n = range.begin(); n < range.end(); ++n) {
            const HNode& k = h_.nodes[n];
            through_[n] = Rgb(0.0);
            if (k.cluster || k.children != 0 || k.twin == kNoNode) continue;
            const size_t from = size_t(h_.nodes[k.twin].root);
            if (!c.diffuses(from)) continue;
            Rgb H = leaf_irradiance_[k.twin];
            if (!direct_.empty()) H += direct_[k.twin].h;
            through_[n] = c.diffuse_transmittance[from] * H;
        }
    });
}

// Clusters: area-weighted means of their children, children first.
void HierarchicalSolver::pull_clusters() {
    for (uint32_t c = uint32_t(roots() + h_.clusters()); c-- > uint32_t(roots());) {
        const HNode& k = h_.nodes[c];
        Rgb b;
        float hi = 0, lo = HUGE_VALF;
        for_children(c, [&](uint32_t s) {
            b += B_[s] * h_.nodes[s].area;
            hi = std::max(hi, bmax_[s]);
            lo = std::min(lo, bmin_[s]);
        });
        B_[c] = k.area > 0 ? b / k.area : Rgb(0.0);
        bmax_[c] = hi;
        bmin_[c] = lo;
    }
}

// One Jacobi sweep on the links: every node gathers from the current
// radiosities, then push-pull. Returns the relative change, sum A |dB| over
// the emitted power.
double HierarchicalSolver::sweep() {
    const size_t n = h_.nodes.size();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 512), [&](const auto& range) {
        for (size_t p = range.begin(); p < range.end(); ++p) {
            Rgb s;
            for (const Link& l : h_.nodes[p].links) s += B_[l.src] * double(l.F);
            own_[p] = s;
        }
    });
    diffuse_through();
    std::vector<double> change(roots(), 0.0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, roots(), 64), [&](const auto& range) {
        for (size_t r = range.begin(); r < range.end(); ++r)
            push_pull(uint32_t(r), Rgb(0.0), change[r]);
    });
    pull_clusters();
    double total = 0;
    for (double c : change) total += c;
    return total / emitted_;
}

// Solve on the links: Jacobi sweeps with push-pull, from the current answer.
bool HierarchicalSolver::solve(double& change) {
    const auto t0 = std::chrono::steady_clock::now();
    bool converged = false;
    for (int s = 0; s < opt_.max_sweeps && !converged; ++s) {
        check_stop();
        change = sweep();
        history_.push_back(change);
        ++stats_.sweeps;
        progress_residual(change, solve_tolerance_);
        converged = change <= solve_tolerance_;
    }
    stats_.solve_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return converged;
}

void HierarchicalSolver::update_floor() {
    double ab = 0, a = 0;
    for (size_t r = 0; r < roots(); ++r) {
        ab += h_.nodes[r].area * grey(B_[r]);
        a += h_.nodes[r].area;
    }
    floor_ = a > 0 ? opt_.floor_fraction * ab / a : 0;
}

// Independent of the links: the share of each input element's light that
// leaves the scene, by 16 cosine-distributed rays from it.
double HierarchicalSolver::probe_escape() {
    constexpr int kRays = 16;
    std::vector<double> escaped(roots(), 0.0);
    tbb::enumerable_thread_specific<uint64_t> rays(0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, roots(), 64), [&](const auto& range) {
        for (size_t r = range.begin(); r < range.end(); ++r) {
            const double power = h_.nodes[r].area * grey(B_[r]);
            if (!(power > 0)) continue;
            const uint64_t key = stream_key(opt_.seed, Stream::HierarchyProbe, r);
            const Scramble2 s = scrambles(key);
            Rng rng = stream_rng(derive_key(key, 1));  // independent directions (measure_coverage)
            const Vec3 n = h_.coarse().normal[r];
            int miss = 0;
            for (int k = 0; k < kRays; ++k) {
                double u1, u2;
                sample_02(uint32_t(k), s, u1, u2);
                const Vec3 x = geo_.sample_point(int(r), u1, u2);
                const double w1 = rng.uniform(), w2 = rng.uniform();
                const Ray ray{geo_.offset(x, int(r)),
                              to_world(sample_cosine_hemisphere(w1, w2), n)};
                miss += geo_.trace(ray) == SceneGeometry::kMiss;
            }
            rays.local() += kRays;
            escaped[r] = power * miss / kRays;
        }
    });
    for (uint64_t k : rays) stats_.rays += k;
    double total = 0;
    for (double e : escaped) total += e;
    return total;
}

// Nodes and their state, and the links: stop before the machine would.
void HierarchicalSolver::check_memory() {
    if (!(opt_.memory_limit > 0)) return;
    size_t links = 0;
    for (const HNode& k : h_.nodes) links += k.links.capacity();
    const size_t per_node = sizeof(HNode) + 3 * sizeof(Rgb) + 8 + (lit() ? sizeof(Direct) + 1 : 0);
    const double bytes =
        double(h_.nodes.size()) * double(per_node) + double(links) * double(sizeof(Link));
    if (bytes > opt_.memory_limit)
        throw LimitError("the hierarchy's " + std::to_string(h_.nodes.size()) + " elements and " +
                         std::to_string(links) + " links need about " +
                         std::to_string(int64_t(bytes / 1e6)) + " MB, over the memory limit of " +
                         std::to_string(int64_t(opt_.memory_limit / 1e6)) +
                         " MB: raise --tolerance or --memory-limit");
}

// Per node: the factors its links and its ancestors' sum to (a leaf's row
// sum), and, if `errors`, the sum of their error bounds.
std::vector<double> HierarchicalSolver::leaf_row_sums(std::vector<double>* errors) const {
    std::vector<double> sums(h_.nodes.size(), 0.0);
    if (errors) errors->assign(h_.nodes.size(), 0.0);
    struct Item {
        uint32_t n;
        double f, e;
    };
    std::vector<Item> stack;
    for (size_t r = 0; r < roots(); ++r) {
        stack.push_back({uint32_t(r), 0.0, 0.0});
        while (!stack.empty()) {
            auto [n, f, e] = stack.back();
            stack.pop_back();
            const HNode& k = h_.nodes[n];
            for (const Link& l : k.links) {
                f += double(l.F);
                e += double(l.err);
            }
            sums[n] = f;
            if (errors) (*errors)[n] = e;
            for (uint32_t c = k.child; c < k.child + k.children; ++c) stack.push_back({c, f, e});
        }
    }
    return sums;
}

// Conservation. The links are estimated one by one, each to its own
// tolerance, so a leaf's factors need not sum to what its hemisphere sees:
// where many links meet (corners, the foot of a block, a cluster close by)
// the sum strays by several percent. The truth of the sum is cheap to
// measure: the share T of cosine-
// distributed rays from the leaf that reach a surface's front (1 in a
// closed room, whatever the geometry). The two estimates of the row sum,
// S from the links (error bound e, the sum of theirs) and the rays' T
// (binomial variance T (1 - T) / rays), are combined with inverse-variance
// weights (e read as two standard deviations): where the hemisphere is all
// surfaces T is exact and decides; where it is partly open, as between two
// plates in free space, the rays are noisy and the links decide. The ratio
// of the combined sum to S is reported; with normalise_rows each leaf's
// gathered irradiance is scaled by it (row normalisation, as the uniform
// mesh's row balance does to its rows), so that the light it gathers is what
// its hemisphere sees, distributed over the sources as the links say. The
// same rays' misses give the energy balance its escape.
void HierarchicalSolver::measure_coverage() {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<double> E;
    const std::vector<double> S = leaf_row_sums(&E);
    const size_t n = h_.nodes.size();
    row_error_.assign(n, 1.0f);
    missed_.assign(n, 0.0f);
    backs_.assign(n, 0.0f);
    if (geo_.glazed()) {
        crossed_.assign(n, 0.0f);
        landed_.assign(n, 0.0f);
    }
    const int rays = opt_.coverage_rays;
    tbb::enumerable_thread_specific<uint64_t> traced(0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const auto& range) {
        check_stop();
        for (size_t k = range.begin(); k < range.end(); ++k) {
            const HNode& node = h_.nodes[k];
            if (node.cluster || node.children != 0) continue;  // (S = 0: the escape only)
            // Stratified points, independent directions: two digitally shifted
            // (0,2)-sequences at the same index differ by a constant XOR, which
            // would tie each direction to its point (an error of the leaf's
            // share that no number of rays removes).
            const uint64_t key = stream_key(opt_.seed, Stream::HierarchyCoverage, k);
            const Scramble2 s = scrambles(key);
            Rng rng = stream_rng(derive_key(key, 1));
            const Vec3& normal = h_.normal(uint32_t(k));
            // Through a clear pane a ray counts the pane (its links hold
            // all the light that reaches it) and, by the panes'
            // transmittance, what it meets beyond (the links through them).
            double seen = 0, missed = 0, back = 0, crossed = 0, landed = 0;
            for (int j = 0; j < rays; ++j) {
                double u1, u2;
                sample_02(uint32_t(j), s, u1, u2);
                const double w1 = rng.uniform(), w2 = rng.uniform();
                const Vec3 x = triangle_point(node.v[0], node.v[1], node.v[2], u1, u2);
                const Ray ray{x + normal * geo_.epsilon(),
                              to_world(sample_cosine_hemisphere(w1, w2), normal)};
                const int hit = geo_.trace(ray);
                seen += hit >= 0;  // a front face
                missed += hit == SceneGeometry::kMiss;
                back += hit == SceneGeometry::kBack;
                if (hit >= 0 && geo_.mesh().clear(size_t(hit))) {
                    Rgb w(1.0);
                    const int beyond =
                        geo_.trace_glazed(ray, nullptr, w, [](int, const Hit&, const Rgb&) {});
                    const double t = w.sum() / 3;
                    seen += beyond >= 0 ? t : 0;
                    landed += beyond >= 0 ? t : 0;
                    missed += beyond == SceneGeometry::kMiss ? t : 0;
                    back += beyond == SceneGeometry::kBack ? t : 0;
                    crossed += t;
                }
            }
            traced.local() += uint64_t(rays);
            // The binomial variance p (1 - p) / rays at the links' S, not at the
            // rays' own T: weights that grow as T falls by chance pull the mix
            // low (a floor in the open around a lamp over it read 0.3%
            // dark on average, single leaves 12%: tests/test_error_estimate.cpp),
            // and at T = 0 a leaf whose rays all missed a small lamp would
            // have its row scaled to 0 (a floor 0.5 m under a 0.2 m lamp
            // gathered 45% too little, tests/test_hierarchical.cpp). S is at
            // least one ray's share. Where every ray met a surface, T = 1
            // decides: in a closed room it is exact.
            const double T = seen / rays;
            const double p = seen >= rays ? 1.0 : std::clamp(S[k], 1.0 / rays, 1.0 - 1.0 / rays);
            const double var_T = p * (1 - p) / rays;
            const double var_S = 0.25 * E[k] * E[k];
            const double sum = var_T + var_S > 0 ? (T * var_S + S[k] * var_T) / (var_T + var_S) : T;
            row_error_[k] = S[k] > 0 ? float(sum / S[k]) : 1.0f;
            missed_[k] = float(missed / rays);
            backs_[k] = float(back / rays);
            if (!crossed_.empty()) {
                crossed_[k] = float(crossed / rays);
                landed_[k] = float(landed / rays);
            }
        }
    });
    for (uint64_t t : traced) stats_.rays += t;
    if (opt_.normalise_rows) row_scale_ = row_error_;
    // The scale factors' area-weighted 1st and 99th percentiles.
    std::vector<std::pair<float, double>> scaled;
    double kept = 0, area = 0;
    for (size_t k = 0; k < n; ++k) {
        const HNode& node = h_.nodes[k];
        if (node.cluster || node.children != 0 || !(S[k] > 0)) continue;
        scaled.push_back({row_error_[k], node.area});
        kept += std::fabs(row_error_[k] - 1) <= 0.02 ? node.area : 0;
        area += node.area;
    }
    std::sort(scaled.begin(), scaled.end());
    double below = 0;
    for (const auto& [scale, a] : scaled) {
        if (below <= 0.01 * area) stats_.row_scale_p01 = scale;
        below += a;
        if (below <= 0.99 * area) stats_.row_scale_p99 = scale;
    }
    stats_.rows_conserved_share = area > 0 ? kept / area : 1;
    stats_.coverage_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void HierarchicalSolver::row_sums() {
    double lo = HUGE_VAL, hi = 0, sum = 0, area = 0;
    size_t over = 0;
    const std::vector<double> f = leaf_row_sums();
    for (size_t n = 0; n < h_.nodes.size(); ++n) {
        const HNode& k = h_.nodes[n];
        if (k.cluster || k.children != 0) continue;
        lo = std::min(lo, f[n]);
        hi = std::max(hi, f[n]);
        sum += k.area * f[n];
        area += k.area;
        over += f[n] > 1 + opt_.tolerance;
    }
    stats_.row_sum_min = area > 0 ? lo : 0;
    stats_.row_sum_max = hi;
    stats_.row_sum_mean = area > 0 ? sum / area : 0;
    stats_.rows_over_one = over;
}

void HierarchicalSolver::export_leaves(HierarchicalResult& out) {
    const PatchMesh& c = h_.coarse();
    PatchMesh& m = out.leaves;
    std::vector<uint32_t> patch_of(h_.nodes.size(), kNoNode);
    std::vector<uint32_t> leaves;
    std::vector<uint32_t> stack;
    for (size_t r = 0; r < roots(); ++r) {
        stack.push_back(uint32_t(r));
        while (!stack.empty()) {
            const uint32_t n = stack.back();
            stack.pop_back();
            const HNode& k = h_.nodes[n];
            if (k.children == 0) {
                patch_of[n] = uint32_t(leaves.size());
                leaves.push_back(n);
                continue;
            }
            for (uint32_t ch = k.child + k.children; ch-- > k.child;) stack.push_back(ch);
        }
    }
    // Vertices shared within a region and side (exact midpoints meet bit for bit).
    struct Key {
        int region;
        uint8_t twin;
        double x, y, z;
        bool operator==(const Key& o) const {
            return region == o.region && twin == o.twin && x == o.x && y == o.y && z == o.z;
        }
    };
    struct KeyHash {
        size_t operator()(const Key& k) const {
            uint64_t h = mix64(uint64_t(k.region) * 2 + k.twin);
            for (double v : {k.x, k.y, k.z}) {
                uint64_t bits;
                std::memcpy(&bits, &v, sizeof bits);
                h = mix64(h ^ bits);
            }
            return size_t(h);
        }
    };
    std::unordered_map<Key, uint32_t, KeyHash> vertex_of;
    const size_t nl = leaves.size();
    m.tri.reserve(3 * nl);
    for (uint32_t n : leaves) {
        const HNode& k = h_.nodes[n];
        const size_t r = size_t(k.root);
        for (int j = 0; j < 3; ++j) {
            const Key key{c.region[r], c.is_twin[r], k.v[j].x, k.v[j].y, k.v[j].z};
            auto [it, fresh] = vertex_of.emplace(key, uint32_t(m.positions.size()));
            if (fresh) m.positions.push_back(k.v[j]);
            m.tri.push_back(it->second);
        }
        m.centroid.push_back(k.centre);
        m.normal.push_back(c.normal[r]);
        m.area.push_back(k.area);
        m.reflectance.push_back(c.reflectance[r]);
        m.exitance.push_back(c.exitance[r]);
        if (c.glazed()) m.transmittance.push_back(c.transmittance[r]);
        if (c.diffusing()) m.diffuse_transmittance.push_back(c.diffuse_transmittance[r]);
        m.material.push_back(c.material[r]);
        m.region.push_back(c.region[r]);
        m.is_twin.push_back(c.is_twin[r]);
        m.twin.push_back(k.twin != kNoNode ? int(patch_of[k.twin]) : -1);
    }
    for (size_t p = 0; p < nl; ++p)
        if (!m.is_twin[p]) m.geom_patch.push_back(uint32_t(p));
    m.region_rings = c.region_rings;
    m.build_vertex_adjacency();

    RadiositySolution& s = out.solution;
    s.radiosity.resize(nl);
    s.irradiance.resize(nl);
    for (size_t p = 0; p < nl; ++p) {
        s.radiosity[p] = B_[leaves[p]];
        s.irradiance[p] = leaf_irradiance_[leaves[p]];
    }
    leaf_nodes_ = std::move(leaves);
}

// The first shot's totals over the leaves, and their direct light. The
// backs of one-sided leaves take the sky's light there (absorbed), measured
// here, leaf by leaf.
void HierarchicalSolver::shot_totals(HierarchicalResult& out) {
    const PatchMesh& m = out.leaves;
    const size_t nl = m.size();
    LuminaireShot& lum = out.luminaires;
    LuminaireShot& sky = out.sky;
    lum.irradiance.resize(nl);
    std::vector<double> sky_back(nl, 0.0), sky_sun_back(nl, 0.0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nl, 64), [&](const auto& range) {
        for (size_t p = range.begin(); p < range.end(); ++p) {
            const uint32_t n = leaf_nodes_[p];
            lum.irradiance[p] = direct_[n].h;
            if (!opt_.sky || m.twin[p] >= 0) continue;
            const HNode& k = h_.nodes[n];
            const Direct d = direct_on(k.v, k.root, 1, direct_key(opt_.seed, n, 4));
            sky_back[p] = grey(d.h);
            sky_sun_back[p] = double(d.sun);
        }
    });
    for (size_t p = 0; p < nl; ++p) {
        const Direct& d = direct_[leaf_nodes_[p]];
        const double a = m.area[p];
        lum.front += a * double(d.lum);
        lum.back += a * double(d.lum_back);
        sky.front += a * (grey(d.h) - double(d.lum));
        sky.back += a * sky_back[p];
        sky.sun += a * (double(d.sun) + sky_sun_back[p]);
        lum.transmitted += a * double(d.glazed);
        sky.transmitted += a * double(d.sky_glazed);
    }
    // What the sky puts into the scene: what crossed a pane landed on it first.
    sky.emitted = sky.front + sky.back - sky.transmitted;
    // The luminaires and the sky together, as the uniform mesh's first shot holds them.
    lum.front += sky.front;
    lum.back += sky.back;
    lum.sun = sky.sun;
}

HierarchicalResult HierarchicalSolver::run() {
    HierarchicalResult out;
    stats_.input_elements = roots();
    stats_.clusters = h_.clusters();
    stats_.resolution_area = opt_.resolution_area;
    grow();  // (lights the input elements)
    for (size_t r = 0; r < roots(); ++r) {
        B_[r] = h_.exitance(uint32_t(r));
        if (lit()) B_[r] += h_.reflectance(uint32_t(r)) * direct_[r].h;
        bmax_[r] = bmin_[r] = float(grey(B_[r]));
        emitted_ += h_.nodes[r].area * grey(B_[r]);
    }
    pull_clusters();
    // Every input element first gathers from everything: the root cluster.
    // (The root cluster holds every element, so the oracle splits it at once.)
    if (emitted_ > 0 && opt_.clustering)
        for (size_t r = 0; r < roots(); ++r) h_.nodes[r].links.push_back(Link{h_.top()});
    if (emitted_ > 0 && !opt_.clustering) {
        tbb::enumerable_thread_specific<LinkCounters> counters;
        tbb::parallel_for(size_t(0), roots(), [&](size_t r) {
            for (size_t q = 0; q < roots(); ++q) {
                if (q == r) continue;
                Link l =
                    estimate_link(h_, geo_, uint32_t(r), uint32_t(q), opt_.seed, counters.local());
                if (l.F != 0 || l.err != 0) h_.nodes[r].links.push_back(l);
            }
        });
        for (const LinkCounters& c : counters) stats_.rays += c.rays;
    }
    out.solution.method = SolverMethod::Jacobi;
    bool converged = emitted_ <= 0;
    double change = 0;
    progress_begin("hierarchy", 0, "links refined");
    for (int pass = 0; emitted_ > 0 && pass < opt_.max_passes; ++pass) {
        auto t0 = std::chrono::steady_clock::now();
        // The direct light's own refinement once the first solve has put
        // the indirect light into the receivers' radiosities.
        size_t changed = refine();
        if (pass > 0) changed += refine_direct();
        stats_.link_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ++stats_.passes;
        if (pass > 0 && changed == 0) break;
        stats_.refinement_done = pass + 1 < opt_.max_passes;
        converged = solve(change);
        update_floor();
        for (HNode& k : h_.nodes)
            for (Link& l : k.links) l.checked = kUnchecked;
    }
    // Row normalisation (measure_coverage), then the sweeps once more from
    // the last answer.
    if (emitted_ > 0 && opt_.coverage_rays > 0) {
        measure_coverage();
        if (opt_.normalise_rows) converged = solve(change);
    }
    // Statistics.
    stats_.nodes = h_.nodes.size();
    for (const HNode& k : h_.nodes) {
        if (!k.cluster && k.children == 0) ++stats_.leaves;
        stats_.links += k.links.size();
        stats_.link_bytes += double(k.links.capacity() * sizeof(Link));
        for (const Link& l : k.links) {
            stats_.cluster_links += h_.nodes[l.src].cluster;
            stats_.partial_links += l.partial != 0;
        }
    }
    row_sums();
    export_leaves(out);
    RadiositySolution& s = out.solution;
    s.iterations = stats_.sweeps;
    s.residual = change;
    s.residual_history = history_;
    s.converged = converged;

    // Energy: absorbed at the leaves, against an escape measured by rays.
    // The emission is the leaves' own with their direct light sent on
    // (reflected, and through diffusing glazing).
    const PatchMesh& m = out.leaves;
    EnergyBalance& e = out.energy;
    e.emitted = emitted_;
    if (lit()) {
        e.emitted = 0;
        for (size_t p = 0; p < m.size(); ++p) {
            const Rgb sent =
                m.diffuses(p) ? m.reflectance[p] + m.diffuse_transmittance[p] : m.reflectance[p];
            e.emitted += m.area[p] * grey(m.exitance[p] + sent * direct_[leaf_nodes_[p]].h);
        }
        shot_totals(out);
    }
    // A diffusing pane sends tau H on from its other face: not absorbed.
    for (size_t p = 0; p < m.size(); ++p) {
        Rgb kept = Rgb(1.0) - m.reflectance[p];
        if (m.diffuses(p)) {
            kept = kept - m.diffuse_transmittance[p];
            e.diffused += m.area[p] * grey(m.diffuse_transmittance[p] * s.irradiance[p]);
        }
        e.absorbed += m.area[p] * grey(kept * s.irradiance[p]);
    }
    // What crossed clear glass reached the pane too, whose H holds it: it
    // is not the pane's to absorb. Measured by the coverage rays through
    // the panes: what landed beyond (transmitted), escaped or met a back.
    if (!crossed_.empty() && !missed_.empty())
        for (size_t p = 0; p < m.size(); ++p) {
            const double power = m.area[p] * grey(s.radiosity[p]);
            e.absorbed -= power * double(crossed_[leaf_nodes_[p]]);
            e.transmitted += power * double(landed_[leaf_nodes_[p]]);
        }
    // The escape by rays: the leaves' own coverage rays where they were
    // traced (64 per leaf), else 16 per input element. Light into backs is
    // absorbed there, outside the leaves' balance.
    double backs = 0;
    if (!missed_.empty()) {
        for (size_t p = 0; p < out.leaves.size(); ++p) {
            const double power = out.leaves.area[p] * grey(s.radiosity[p]);
            e.escaped_rays += power * double(missed_[leaf_nodes_[p]]);
            backs += power * double(backs_[leaf_nodes_[p]]);
        }
    } else {
        e.escaped_rays = emitted_ > 0 ? probe_escape() : 0;
    }
    stats_.back_W = backs;
    e.escaped = std::max(0.0, e.emitted - e.absorbed);
    e.excess = std::max(0.0, e.absorbed - e.emitted);
    e.rel_error =
        emitted_ > 0 ? std::fabs(e.emitted - e.absorbed - e.escaped_rays - backs) / e.emitted : 0.0;
    stats_.rays += direct_rays_;
    out.stats = stats_;
    return out;
}
}  // namespace

HierarchicalResult solve_hierarchical(const SceneGeometry& coarse, const HierarchicalOptions& opt) {
    HierarchicalSolver solver(coarse, opt);
    return solver.run();
}

}  // namespace radsim
