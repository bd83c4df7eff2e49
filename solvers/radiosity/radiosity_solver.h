// Solvers for the radiosity system B_i = E_i + rho_i sum_j F_ij B_j (the
// chapter's Eq. 16.4 discretised; Cohen & Wallace ch. 5), on the symmetric
// G_ij = A_i F_ij of form_factors.h. Every solver stops on the true relative
// residual and never reports convergence it has not reached.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "core/patches.h"
#include "core/solver_method.h"
#include "solvers/radiosity/form_factors.h"

namespace radsim {

// What an iterative solver needs to go on where it stopped; taken only at
// iteration boundaries, so a resumed solve repeats the uninterrupted one exactly.
struct SolverState {
    SolverMethod method = SolverMethod::Shooting;
    long iterations = 0;  // sweeps, or shots for shooting
    std::vector<Rgb> radiosity;
    std::vector<Rgb> unshot;  // shooting only
};

struct SolveOptions {
    SolverMethod method = SolverMethod::Shooting;
    double tolerance = 1e-4;  // relative residual: sum_i A_i |E + rho H - B|_1 / emitted power
    double balance_tolerance = 1e-6;  // and |emitted - absorbed - escaped| / emitted
    int max_iterations = 100000;  // sweeps (jacobi, gauss-seidel, bicgstab) or shots / N (shooting)
    const SolverState* resume = nullptr;  // start from this state (same method and mesh)
    std::function<void(const SolverState&)>
        checkpoint;  // called every checkpoint_interval_s, on a stop request, and at the end
    double checkpoint_interval_s = 30;
};

struct RadiositySolution {
    std::vector<Rgb> radiosity;   // B, W/m²
    std::vector<Rgb> irradiance;  // H = sum_j F_ij B_j, W/m²
    SolverMethod method = SolverMethod::Shooting;
    int iterations = 0;   // sweeps, or shots for shooting
    double residual = 0;  // true relative residual of the returned B
    std::vector<double> residual_history;
    bool converged = false;
};

// W, grey-equivalent (the mean of the channels). emitted = absorbed + escaped
// closes to rel_error; escaped is what the factors let leave the scene
// (1 - row - back of each patch's light, never negative), escaped_rays what
// its rays measured leaving; excess is light that rows summing past 1 would
// create (0 once the rows are bounded, row_balance.cpp).
struct EnergyBalance {
    double emitted = 0, absorbed = 0, escaped = 0, rel_error = 0;
    double escaped_rays = 0, excess = 0;
    double transmitted = 0;  // crossed clear glass (absorbed beyond it, not by the pane)
    double diffused = 0;     // sent on through diffusing glazing (from the pane's other face)
};

RadiositySolution solve_radiosity(const PatchMesh& mesh, const FormFactors& ff,
                                  const SolveOptions& opt);

// Irradiance H = G B / A for given radiosities.
std::vector<Rgb> gather_irradiance(const PatchMesh& mesh, const FormFactors& ff,
                                   const std::vector<Rgb>& B);
// Relative residual of B (see SolveOptions::tolerance).
double relative_residual(const PatchMesh& mesh, const FormFactors& ff, const std::vector<Rgb>& B);
// emitted = sum A E; absorbed = sum A (1 - rho) H + light absorbed by backs; escaped through
// openings.
EnergyBalance energy_balance(const PatchMesh& mesh, const FormFactors& ff,
                             const std::vector<Rgb>& B, const std::vector<Rgb>& H);

}  // namespace radsim
