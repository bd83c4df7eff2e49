// Random numbers and the sampling routines shared by the radiosity solver,
// the sensors and the path tracer (one copy of each).
#pragma once
#include <cmath>
#include <cstdint>

#include "core/photometry.h"
#include "core/vec.h"

namespace radsim {

// PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient
// Statistically Good Algorithms for Random Number Generation").
class Rng {
  public:
    explicit Rng(uint64_t seed = 1, uint64_t stream = 0) { reset(seed, stream); }
    void reset(uint64_t seed, uint64_t stream) {
        state_ = 0;
        inc_ = (stream << 1u) | 1u;
        next();
        state_ += seed;
        next();
    }
    uint32_t next() {
        uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + inc_;
        uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
        uint32_t rot = uint32_t(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
    }
    // Uniform in [0, 1).
    double uniform() {
        uint64_t a = next() >> 5, b = next() >> 6;
        return (double(a) * 67108864.0 + double(b)) * (1.0 / 9007199254740992.0);
    }

  private:
    uint64_t state_, inc_;
};

inline uint32_t reverse_bits32(uint32_t i) {
    i = (i << 16) | (i >> 16);
    i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
    i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
    i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
    return ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
}
// The (0,2)-sequence's two dimensions as 32-bit fractions: the radical
// inverse in base 2 and Sobol's second dimension.
inline uint32_t van_der_corput_bits(uint32_t i) { return reverse_bits32(i); }
inline uint32_t sobol2_bits(uint32_t i) {
    uint32_t r = 0;
    for (uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
        if (i & 1) r ^= v;
    return r;
}
// With a random digital shift (Kollig & Keller 2002: the bits XOR a
// scramble), the pair stratifies 2D points.
inline double van_der_corput(uint32_t i, uint32_t scramble) {
    return double(van_der_corput_bits(i) ^ scramble) * (1.0 / 4294967296.0);
}
inline double sobol2(uint32_t i, uint32_t scramble) {
    return double(sobol2_bits(i) ^ scramble) * (1.0 / 4294967296.0);
}
// Nested uniform scrambling (Owen 1995) of a 32-bit fraction by a hash
// (Laine & Karras 2011, as improved by Burley 2020, "Practical Hash-based
// Owen Scrambling", JCGT 9(4)): on the reversed bits, each product with an
// even constant flips a bit by the bits below it, that is by the digits
// above it in the fraction: every subinterval's halves are swapped or not
// by a hash of the interval. A digital shift moves every point alike within
// its stratum, so that its copies can agree where an edge runs along the
// strata; nested scrambling permutes each interval on its own, and its
// variance for an integrand with an edge falls as n^-3/2 (Owen 1997): the
// spread of a few independently scrambled copies is their error's measure
// (VisibilityReplicates).
inline uint32_t owen_scramble(uint32_t x, uint32_t seed) {
    x = reverse_bits32(x);
    x ^= x * 0x3d20adeau;
    x += seed;
    x *= (seed >> 16) | 1u;
    x ^= x * 0x05526c56u;
    x ^= x * 0x53a22864u;
    return reverse_bits32(x);
}

// Cosine-weighted direction about +z (Malley's method): pdf = cos(theta)/pi.
inline Vec3 sample_cosine_hemisphere(double u1, double u2) {
    // Concentric disk mapping (Shirley & Chiu 1997) keeps strata compact.
    double a = 2 * u1 - 1, b = 2 * u2 - 1, r, phi;
    if (a == 0 && b == 0) return {0, 0, 1};
    if (a * a > b * b) {
        r = a;
        phi = (kPi / 4) * (b / a);
    } else {
        r = b;
        phi = kPi / 2 - (kPi / 4) * (a / b);
    }
    double x = r * std::cos(phi), y = r * std::sin(phi);
    return {x, y, std::sqrt(std::fmax(0.0, 1 - x * x - y * y))};
}
inline double cosine_hemisphere_pdf(double cos_theta) {
    return cos_theta > 0 ? cos_theta * kInvPi : 0;
}

// Uniform point on a triangle (Heitz 2019, "A Low-Distortion Map Between
// Triangle and Square"): barycentrics (b0, b1), pdf = 1/area.
inline void sample_triangle(double u1, double u2, double& b0, double& b1) {
    if (u2 > u1) {
        b0 = u1 / 2;
        b1 = u2 - b0;
    } else {
        b1 = u2 / 2;
        b0 = u1 - b1;
    }
}
inline Vec3 triangle_point(const Vec3& a, const Vec3& b, const Vec3& c, double u1, double u2) {
    double b0, b1;
    sample_triangle(u1, u2, b0, b1);
    return a * b0 + b * b1 + c * (1 - b0 - b1);
}

// Local frame -> world for a direction about unit normal n.
inline Vec3 to_world(const Vec3& local, const Vec3& n) {
    Vec3 t, b;
    orthonormal_basis(n, t, b);
    return t * local.x + b * local.y + n * local.z;
}

// Hash for decorrelating per-patch / per-pixel streams (SplitMix64's finaliser,
// Steele, Lea & Flood 2014).
inline uint64_t mix64(uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

// Named random streams. Every random decision draws from a key made of the
// run's --seed, the name of the use below and the indices of what it decides
// for (patch, point, luminaire, sweep), so that no two uses share numbers and
// every one of them changes with the seed.
enum class Stream : uint64_t {
    HemisphereRow = 1,   // form-factor rays of a patch (patch)
    UnlitProbe,          // probe rays of a patch no wave reached (patch)
    ReceiverPoints,      // direct pass: stratified points on a receiver (patch)
    ReceiverVisibility,  // direct pass: shadow rays of a receiver (patch)
    NearPair,            // near-pair kernel: points and shadow rays (smaller patch, other patch)
    MatrixFreeShot,      // matrix-free shooting: rays of a shooter (sweep, patch)
    SensorPoint,         // sensors: direct light and gather at a point (set, point)
    CameraSample,        // views: one camera sample (pixel, sample)
    PointSample,         // path-traced irradiance at a point (sample)
    HierarchyLink,       // hierarchical radiosity: a link's visibility rays (receiver, source)
    HierarchyProbe,      // hierarchical radiosity: escape probe rays of an input element
    HierarchyCoverage,   // hierarchical radiosity: a leaf's coverage rays (row normalisation)
    OrientationRepair,   // --fix-orientation: points and rays of a component (component, pass)
    MeanFreePath,        // hierarchical radiosity: rays that measure the coarse mesh's scale
    LuminaireShot,    // luminaires: points of a receiver and their shadow rays (luminaire, patch)
    LuminaireFate,    // luminaires: rays over the sphere that find where the flux goes (luminaire)
    SkyShot,          // daylight: points and rays of a patch that look for the sky (patch, side)
    SunBeam,          // daylight: points of a patch and their shadow rays to the sun (patch, side)
    LightPath,        // views: one light-tracing path (path)
    BidirPath,        // views: the light subpath of one bidirectional sample (pixel, sample)
    PhotonPath,       // views: one photon path of the photon map (path)
    HierarchyDirect,  // hierarchical radiosity: a node's first shot (parent, child)
};

// A key derived from `key` for the index-th thing it decides for.
inline uint64_t derive_key(uint64_t key, uint64_t index) {
    return mix64(key ^ mix64(index + 0x9e3779b97f4a7c15ULL));
}
inline uint64_t stream_key(uint64_t seed, Stream s, uint64_t a = 0, uint64_t b = 0) {
    return derive_key(derive_key(derive_key(seed, uint64_t(s)), a), b);
}
// A PCG32 generator on its own sequence for a key.
inline Rng stream_rng(uint64_t key) { return Rng(key, mix64(key ^ 0x5851f42d4c957f2dULL)); }

// Two independent 32-bit scrambles for the two dimensions of a (0,2)-sequence
// (van_der_corput, sobol2): the halves of one hash, each of all 32 bits.
struct Scramble2 {
    uint32_t first, second;
};
inline Scramble2 scrambles(uint64_t key) {
    const uint64_t h = mix64(key);
    return {uint32_t(h), uint32_t(h >> 32)};
}
// Point k of the scrambled (0,2)-sequence in [0,1)².
inline void sample_02(uint32_t k, const Scramble2& s, double& u1, double& u2) {
    u1 = van_der_corput(k, s.first);
    u2 = sobol2(k, s.second);
}
// Point k of the Owen-scrambled (0,2)-sequence in [0,1)².
inline void sample_02_owen(uint32_t k, const Scramble2& s, double& u1, double& u2) {
    u1 = double(owen_scramble(van_der_corput_bits(k), s.first)) * (1.0 / 4294967296.0);
    u2 = double(owen_scramble(sobol2_bits(k), s.second)) * (1.0 / 4294967296.0);
}

}  // namespace radsim
