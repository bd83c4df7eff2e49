// The photometric reader chosen by the file's extension.
#include "core/photometric_reader.h"

#include <algorithm>
#include <cctype>

#include "core/error.h"

namespace radsim {

PhotometricWeb read_photometric_file(const std::string& path) {
    std::string ext = path.substr(std::min(path.size(), path.find_last_of('.')));
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".ies") return read_ies(path);
    if (ext == ".ldt") return read_ldt(path);
    throw InputError(path + ": not a photometric file (.ies for IES LM-63, .ldt for EULUMDAT)");
}

}  // namespace radsim
