// The parsed case's own helpers (the SDK library: the engine reads a Case; parsing one from
// TOML, config.cpp, is the application's).
#include "seisph/case.hpp"

namespace seisph {

int Case::material_index(const std::string& n) const {
    for (std::size_t i = 0; i < materials.size(); ++i)
        if (materials[i].name == n) return static_cast<int>(i);
    return -1;
}

}  // namespace seisph
