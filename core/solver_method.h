// The radiosity solvers by name (interface.md, `--solver` and the scene's
// "solver"): one list, one parser, one printer.
#pragma once
#include <string>

namespace radsim {

enum class SolverMethod {
    Jacobi,       // Jacobi iteration on power
    GaussSeidel,  // Gauss-Seidel sweeps
    Shooting,     // progressive shooting of unshot power, Southwell's order
    BiCGSTAB,     // Eigen's BiCGSTAB on (I - rho F)
};

inline const char* solver_name(SolverMethod m) {
    switch (m) {
        case SolverMethod::Jacobi:
            return "jacobi";
        case SolverMethod::GaussSeidel:
            return "gauss-seidel";
        case SolverMethod::Shooting:
            return "shooting";
        case SolverMethod::BiCGSTAB:
            return "bicgstab";
    }
    return "?";
}

constexpr SolverMethod kSolverMethods[] = {SolverMethod::Jacobi, SolverMethod::GaussSeidel,
                                           SolverMethod::Shooting, SolverMethod::BiCGSTAB};

// "jacobi, gauss-seidel, shooting, bicgstab", for messages.
inline std::string solver_names() {
    std::string s;
    for (SolverMethod m : kSolverMethods)
        s += (s.empty() ? "" : ", ") + std::string(solver_name(m));
    return s;
}

// The method named `name`; false when there is none.
inline bool parse_solver(const std::string& name, SolverMethod& out) {
    for (SolverMethod m : kSolverMethods)
        if (name == solver_name(m)) {
            out = m;
            return true;
        }
    return false;
}

}  // namespace radsim
