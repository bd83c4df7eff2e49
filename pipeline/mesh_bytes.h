// A patch mesh as bytes, for the files that keep one (solution.radsim,
// reuse.radsim): every array, then the regions' boundary rings.
#pragma once
#include <string>

#include "core/patches.h"
#include "pipeline/bytes.h"

namespace radsim {

void put_mesh(std::string& out, const PatchMesh& m);

// Reads what put_mesh wrote into m. False when the bytes run out or the
// arrays do not make a mesh (lengths that disagree with the patch count,
// indices out of range): a damaged file, or one written by another build.
bool get_mesh(ByteReader& rd, PatchMesh& m);

}  // namespace radsim
