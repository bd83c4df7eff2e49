// The rooms the daylight and glazing tests light (tests/test_daylight.cpp,
// tests/test_glazing.cpp), as the "surfaces" items of a scene file, without
// the brackets: text to put between the other items.
#pragma once

namespace radsim::test {

// A 4 x 4 x 3 m room (materials "floor" and "grey") whose wall at y = 0 has
// a 2 x 1.2 m opening, x 1 to 3 and z 0.9 to 2.1.
inline constexpr const char* kWindowRoom = R"(
        {"polygon": [[0,0,0],[4,0,0],[4,4,0],[0,4,0]], "material": "floor"},
        {"polygon": [[0,0,3],[0,4,3],[4,4,3],[4,0,3]], "material": "grey"},
        {"polygon": [[0,4,0],[4,4,0],[4,4,3],[0,4,3]], "material": "grey"},
        {"polygon": [[0,0,0],[0,4,0],[0,4,3],[0,0,3]], "material": "grey"},
        {"polygon": [[4,0,0],[4,0,3],[4,4,3],[4,4,0]], "material": "grey"},
        {"polygon": [[0,0,0],[0,0,0.9],[4,0,0.9],[4,0,0]], "material": "grey"},
        {"polygon": [[0,0,2.1],[0,0,3],[4,0,3],[4,0,2.1]], "material": "grey"},
        {"polygon": [[0,0,0.9],[0,0,2.1],[1,0,2.1],[1,0,0.9]], "material": "grey"},
        {"polygon": [[3,0,0.9],[3,0,2.1],[4,0,2.1],[4,0,0.9]], "material": "grey"})";

// A black 4 x 4 x 3 m room (material "black") whose roof has a 1 x 1 m
// opening over its centre, x and y 1.5 to 2.5 (CIE 171:2006 5.9's setting).
inline constexpr const char* kRoofOpeningRoom = R"(
        {"polygon": [[0,0,0],[4,0,0],[4,4,0],[0,4,0]], "material": "black"},
        {"polygon": [[0,4,0],[4,4,0],[4,4,3],[0,4,3]], "material": "black"},
        {"polygon": [[0,0,0],[0,4,0],[0,4,3],[0,0,3]], "material": "black"},
        {"polygon": [[4,0,0],[4,0,3],[4,4,3],[4,4,0]], "material": "black"},
        {"polygon": [[0,0,0],[0,0,3],[4,0,3],[4,0,0]], "material": "black"},
        {"polygon": [[0,0,3],[0,1.5,3],[4,1.5,3],[4,0,3]], "material": "black"},
        {"polygon": [[0,2.5,3],[0,4,3],[4,4,3],[4,2.5,3]], "material": "black"},
        {"polygon": [[0,1.5,3],[0,2.5,3],[1.5,2.5,3],[1.5,1.5,3]], "material": "black"},
        {"polygon": [[2.5,1.5,3],[2.5,2.5,3],[4,2.5,3],[4,1.5,3]], "material": "black"})";

}  // namespace radsim::test
