// Plane polygons given as rings of 2D points (outer boundaries and holes,
// any orientation), the shared test of whether a point lies inside them.
#pragma once
#include <vector>

#include "core/vec.h"

namespace radsim {

// Even-odd crossing number over every ring: inside the region the rings bound.
inline bool inside_rings(const std::vector<std::vector<Vec2>>& rings, const Vec2& p) {
    bool in = false;
    for (const auto& r : rings)
        for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++)
            if ((r[i].y > p.y) != (r[j].y > p.y) &&
                p.x < r[j].x + (p.y - r[j].y) * (r[i].x - r[j].x) / (r[i].y - r[j].y))
                in = !in;
    return in;
}

}  // namespace radsim
