// Photometric files into a PhotometricWeb. Strict, like the scene and OBJ
// readers: every malformed file is an InputError naming "file:LINE" and what
// is wrong (interface.md, "Failure").
#pragma once
#include <string>

#include "core/photometric_web.h"

namespace radsim {

// IES LM-63: the 1986 and 1991 forms (no first line), LM-63-1995
// ("IESNA:LM-63-1995"), -2002 ("IESNA:LM-63-2002") and -2019 ("IES:LM-63-2019").
PhotometricWeb read_ies(const std::string& path);
PhotometricWeb read_ies_text(const std::string& text, const std::string& path);
// EULUMDAT (.ldt).
PhotometricWeb read_ldt(const std::string& path);
PhotometricWeb read_ldt_text(const std::string& text, const std::string& path);
// By the file's extension, .ies or .ldt (either case); anything else is an InputError.
PhotometricWeb read_photometric_file(const std::string& path);

}  // namespace radsim
