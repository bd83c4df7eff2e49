// The reuse cache kept on disk (interface.md, "Additions", Reuse): a solve
// leaves DIR/reuse.radsim (DIR the output directory, or --cache DIR), and a
// later solve of a changed scene into the same DIR takes from it what still
// holds, as a radsim.Scene's next solve takes it in memory (reuse.h): the
// mesh while its key holds, the form factors while theirs does too. The
// answer is a fresh run's, byte for byte.
#pragma once
#include <cstdint>
#include <string>

#include "pipeline/reuse.h"

namespace radsim {

constexpr const char* kReuseFile = "reuse.radsim";
// Form factors above this size are not kept (the mesh still is): writing and
// reading a matrix of gigabytes costs more than it saves on most changes,
// and doubles the memory while the file is made.
constexpr double kReuseFormFactorBytes = 512e6;

// The file's bytes: r's mesh (as meshed; the materials are refreshed when it
// is read) under r.mesh_key, and its form factors under r.ff_key when there
// are any and they are below kReuseFormFactorBytes. Empty when r holds no
// reusable mesh (r.mesh_key 0: refined, hierarchical, resumed from a checkpoint).
std::string reuse_file_data(const RunResult& r);

// Fills `cache` (mesh, and form factors where kept) from the file at `path`
// when it holds `mesh_key`. False when there is no such file, it holds
// another mesh, or it is damaged (a checksum over its bytes, and every array
// checked): then `cache` is left empty and the caller meshes afresh.
bool read_reuse_file(const std::string& path, uint64_t mesh_key, ReuseCache& cache);

}  // namespace radsim
