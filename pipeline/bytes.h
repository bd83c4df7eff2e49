// Plain values as bytes, for the pipeline's binary files (the checkpoint,
// solution.radsim): native byte order, read back by the same build.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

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

}  // namespace radsim
