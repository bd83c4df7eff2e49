// Checkpoint files for long solves (--checkpoint FILE): the solver state at an
// iteration boundary, tagged with a fingerprint of the mesh and the settings
// that determine the form factors, so a resumed run repeats the uninterrupted
// one exactly (the form factors are recomputed deterministically).
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "core/patches.h"
#include "core/scene.h"
#include "solvers/radiosity/radiosity_solver.h"

namespace radsim {

uint64_t checkpoint_fingerprint(const PatchMesh& mesh, const Settings& s);
void write_checkpoint(const std::string& path, uint64_t fingerprint, const SolverState& st);
// Empty when the file does not exist; InputError when it is not a checkpoint of this mesh and
// settings.
std::optional<SolverState> read_checkpoint(const std::string& path, uint64_t fingerprint);

}  // namespace radsim
