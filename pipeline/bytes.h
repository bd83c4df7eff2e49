// Plain values as bytes, for the pipeline's binary files (the checkpoint,
// solution.radsim, reuse.radsim): native byte order, read back by the same build.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace radsim {

inline uint64_t double_bits(double v) {
    uint64_t b;
    std::memcpy(&b, &v, 8);
    return b;
}

template <class T>
void put_bytes(std::string& out, const T& v) {
    static_assert(std::is_trivially_copyable<T>::value, "plain data only");
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// A vector as its length, then its elements' bytes.
template <class T>
void put_vector(std::string& out, const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable<T>::value, "plain data only");
    put_bytes(out, uint64_t(v.size()));
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// Reads what put_bytes and put_vector wrote from a whole file's bytes, every
// length checked against what is left; `ok` turns false at the first that
// does not fit (and stays so: the caller checks it once at the end).
struct ByteReader {
    const std::string& s;
    size_t at = 0;
    bool ok = true;
    template <class T>
    void get(T& v) {
        static_assert(std::is_trivially_copyable<T>::value, "plain data only");
        if (!ok || s.size() - at < sizeof v) {
            ok = false;
            return;
        }
        std::memcpy(&v, s.data() + at, sizeof v);
        at += sizeof v;
    }
    template <class T>
    void get_vector(std::vector<T>& v) {
        uint64_t n = 0;
        get(n);
        if (!ok || n > (s.size() - at) / sizeof(T)) {
            ok = false;
            return;
        }
        v.resize(size_t(n));
        if (n) std::memcpy(v.data(), s.data() + at, size_t(n) * sizeof(T));
        at += size_t(n) * sizeof(T);
    }
};

}  // namespace radsim
