// libFuzzer harness: the photometric readers on arbitrary bytes. An even
// first byte reads the rest as an IES LM-63 file, an odd one as EULUMDAT.
// A web that a reader accepts must give finite, non-negative intensities in
// every direction and a finite, non-negative flux; a rejected file must be
// one InputError line naming the file. Anything else (a crash, a hang,
// another exception, a NaN) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/photometric_reader.h"

namespace {

// 64 directions spread over the sphere (a Fibonacci lattice), poles included.
const std::vector<radsim::Vec3>& directions() {
    static const std::vector<radsim::Vec3> dirs = [] {
        std::vector<radsim::Vec3> d = {{0, 0, 1}, {0, 0, -1}};
        const int n = 62;
        const double golden = M_PI * (3 - std::sqrt(5.0));
        for (int i = 0; i < n; ++i) {
            const double z = 1 - (2 * i + 1) / double(n), r = std::sqrt(1 - z * z);
            d.push_back({r * std::cos(golden * i), r * std::sin(golden * i), z});
        }
        return d;
    }();
    return dirs;
}

void check(double v, const char* what) {
    if (std::isfinite(v) && v >= 0) return;
    std::fprintf(stderr, "fuzz_photometry: %s is %g\n", what, v);
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    const bool ldt = data[0] & 1;
    const std::string path = ldt ? "fuzz.ldt" : "fuzz.ies";
    radsim::PhotometricWeb web;
    try {
        web = ldt ? radsim::read_ldt_text(text, path) : radsim::read_ies_text(text, path);
    } catch (const radsim::InputError& e) {
        const std::string msg = e.what();
        if (msg.rfind(path + ":", 0) != 0 || msg.find('\n') != std::string::npos) {
            std::fprintf(stderr, "fuzz_photometry: not a one-line message naming %s: %s\n",
                         path.c_str(), msg.c_str());
            std::abort();
        }
        return 0;
    }
    check(web.flux(), "the flux");
    for (const radsim::Vec3& d : directions()) check(web.intensity(d), "an intensity");
    return 0;
}
