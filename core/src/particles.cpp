#include "seisph/particles.hpp"

#include <algorithm>
#include <stdexcept>

#include "seisph/errors.hpp"

namespace seisph {

InputError::~InputError() = default;
NumericalError::~NumericalError() = default;
DomainExitError::~DomainExitError() = default;
PluginError::~PluginError() = default;
DimensionError::~DimensionError() = default;

const char* kind_name(Kind k) {
    switch (k) {
        case Kind::soil:
            return "soil";
        case Kind::wall:
            return "wall";
        case Kind::fixity:
            return "fixity";
        case Kind::free_field:
            return "free_field";
    }
    return "unknown";
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

FieldId ParticleStore::add_field(const std::string& name, int components, double initial) {
    if (FieldId f = find(name); f >= 0) {
        if (this->components(f) != components)
            throw std::logic_error("field '" + name + "' registered with " +
                                   std::to_string(this->components(f)) + " components, asked for " +
                                   std::to_string(components));
        return f;
    }
    Field fld{name, initial, std::vector<std::vector<double>>(components)};
    for (auto& c : fld.data) c.assign(size(), initial);
    fields_.push_back(std::move(fld));
    return static_cast<FieldId>(fields_.size() - 1);
}

FieldId ParticleStore::find(std::string_view name) const {
    for (std::size_t f = 0; f < fields_.size(); ++f)
        if (fields_[f].name == name) return static_cast<FieldId>(f);
    return -1;
}

FieldId ParticleStore::require(std::string_view name) const {
    const FieldId f = find(name);
    if (f < 0) throw std::logic_error("field '" + std::string(name) + "' is not registered");
    return f;
}

void ParticleStore::reserve(std::size_t n) {
    kind.reserve(n), material.reserve(n), group.reserve(n), id.reserve(n);
    for (auto& f : fields_)
        for (auto& c : f.data) c.reserve(n);
}

std::size_t ParticleStore::append(Kind k, std::uint8_t mat, std::uint16_t grp) {
    const std::size_t i = size();
    kind.push_back(k);
    material.push_back(mat);
    group.push_back(grp);
    id.push_back(static_cast<std::uint32_t>(i));
    for (auto& f : fields_)
        for (auto& c : f.data) c.push_back(f.initial);
    n_owned_ = size();
    return i;
}

namespace {
template <class T>
void apply_order(std::vector<T>& v, std::span<const std::uint32_t> order, std::vector<T>& tmp) {
    tmp.resize(v.size());
    const std::size_t n = v.size();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) tmp[i] = v[order[i]];
    v.swap(tmp);
}
}  // namespace

void ParticleStore::permute(std::span<const std::uint32_t> order) {
    if (order.size() != size()) throw std::logic_error("permutation of the wrong size");
    for (auto& f : fields_)
        for (auto& c : f.data) apply_order(c, order, scratch_);
    std::vector<Kind> tk;
    apply_order(kind, order, tk);
    std::vector<std::uint8_t> tm;
    apply_order(material, order, tm);
    std::vector<std::uint16_t> tg;
    apply_order(group, order, tg);
    std::vector<std::uint32_t> ti;
    apply_order(id, order, ti);
    // Reorders are rare (Verlet skin): one allocation each costs less than keeping a spare
    // column of n doubles (8 bytes per particle) for the whole run.
    scratch_.clear();
    scratch_.shrink_to_fit();
}

void ParticleStore::resize(std::size_t n) {
    kind.resize(n, Kind::soil), material.resize(n, 0), group.resize(n, 0), id.resize(n, 0);
    for (auto& f : fields_)
        for (auto& c : f.data) c.resize(n, f.initial);
    n_owned_ = std::min(n_owned_, n);
}

void ParticleStore::set_owned(std::size_t n) {
    if (n > size()) throw std::logic_error("ParticleStore::set_owned: more owned than particles");
    n_owned_ = n;
}

void ParticleStore::shrink_to_fit() {
    kind.shrink_to_fit(), material.shrink_to_fit(), group.shrink_to_fit(), id.shrink_to_fit();
    scratch_.clear(), scratch_.shrink_to_fit();
    for (auto& f : fields_)
        for (auto& c : f.data) c.shrink_to_fit();
}

std::size_t ParticleStore::bytes() const {
    std::size_t b = kind.capacity() * sizeof(Kind) + material.capacity() + group.capacity() * 2 +
                    id.capacity() * 4 + scratch_.capacity() * sizeof(double);
    for (const auto& f : fields_)
        for (const auto& c : f.data) b += c.capacity() * sizeof(double);
    return b;
}

}  // namespace seisph
