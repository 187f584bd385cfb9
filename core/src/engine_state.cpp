// Checkpoint state of the engine: Engine::save_state and Engine::load_state (the file around it
// is written by checkpoint.cpp).
#include <cstring>
#include <string>

#include "engine_internal.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"

namespace seisph {

// ---------------------------------------------------------------- checkpoint state

namespace {
constexpr std::uint32_t kEngineStateVersion = 1;
}  // namespace

void Engine::save_state(std::vector<std::uint8_t>& out) const {
    StateWriter w{out};
    w.put(kEngineStateVersion);
    w.put(static_cast<std::uint64_t>(ps_.size()));
    w.put_vector(ps_.kind), w.put_vector(ps_.material), w.put_vector(ps_.group),
        w.put_vector(ps_.id);
    w.put(static_cast<std::uint32_t>(ps_.field_count()));
    for (FieldId f = 0; f < ps_.field_count(); ++f) {
        w.put_string(ps_.name(f));
        w.put(static_cast<std::uint32_t>(ps_.components(f)));
        for (int k = 0; k < ps_.components(f); ++k) {
            const auto* p = reinterpret_cast<const std::uint8_t*>(ps_.data(f, k));
            out.insert(out.end(), p, p + ps_.size() * sizeof(double));
        }
    }
    w.put(t_), w.put(dt_), w.put(static_cast<std::int32_t>(stage_)), w.put(vmax_), w.put(amax_);
    const double wall =
        run_wall0_ == detail::Clock::time_point{}
            ? wall_before_
            : wall_before_ +
                  std::chrono::duration<double>(detail::Clock::now() - run_wall0_).count();
    w.put(static_cast<std::uint64_t>(stats_.steps)), w.put(stats_.sim_time), w.put(wall);
    w.put(static_cast<std::uint64_t>(stats_.neighbour_rebuilds)), w.put(stats_.min_dt),
        w.put(stats_.max_dt);
    w.put(stats_.timers.seconds);
    w.put(next_monitor_), w.put(next_snapshot_), w.put(next_checkpoint_), w.put(stage_start_);
    w.put(static_cast<std::uint8_t>(stage_done_)), w.put(ke_peak_), w.put(rest_since_);
    w.put(static_cast<std::uint64_t>(rest_steps_));
    w.put(static_cast<std::uint64_t>(stage_reports_.size()));
    for (const auto& r : stage_reports_) {
        w.put_string(r.name);
        w.put(r.t_start), w.put(r.t_end), w.put(static_cast<std::uint8_t>(r.stopped_at_rest));
        w.put(r.peak_kinetic_energy), w.put(r.end_kinetic_energy);
    }
    // The lists and the rebuild test depend on where the particles were at the last rebuild.
    // (Across ranks, in the global view: every particle's, in one process's order.)
    w.put_vector(dist_ && dist_->viewing ? dist_->view_built : search_->positions_at_build());
    // Plugin state, each blob length-prefixed, in a fixed order: models, boundaries, motions.
    std::vector<std::uint8_t> blob;
    auto put_blob = [&](auto const& impl) {
        blob.clear();
        impl.save_state(blob);
        w.put_vector(blob);
    };
    for (const auto& mm : models_)
        for (const auto& m : mm) put_blob(*m.impl);
    for (const auto& b : boundaries_) put_blob(*b.impl);
    for (const auto& g : motions_) put_blob(*g);
}

void Engine::load_state(std::span<const std::uint8_t> in) {
    StateReader r{in};
    auto mismatch = [](const std::string& what) {
        throw InputError("checkpoint does not fit this case: " + what);
    };
    try {
        if (r.get<std::uint32_t>() != kEngineStateVersion) mismatch("engine state version differs");
        const auto n = r.get<std::uint64_t>();
        if (n != ps_.size())
            mismatch(std::to_string(n) + " particles in the checkpoint, " +
                     std::to_string(ps_.size()) + " from the case");
        auto kind = r.get_vector<Kind>();
        auto material = r.get_vector<std::uint8_t>();
        auto group = r.get_vector<std::uint16_t>();
        auto id = r.get_vector<std::uint32_t>();
        if (kind.size() != n || material.size() != n || group.size() != n || id.size() != n)
            mismatch("particle attributes have the wrong length");
        // The same particles as the case generates: ids a permutation, and each particle of the
        // kind, material and body (group) that the case gives the particle with its id.
        {
            std::vector<std::uint32_t> where(n, 0);
            for (std::size_t i = 0; i < n; ++i) where[ps_.id[i]] = static_cast<std::uint32_t>(i);
            std::vector<std::uint8_t> seen(n, 0);
            for (std::size_t k = 0; k < n; ++k) {
                if (id[k] >= n || seen[id[k]]++) mismatch("particle ids are not a permutation");
                const std::uint32_t i = where[id[k]];
                if (kind[k] != ps_.kind[i] || material[k] != ps_.material[i] ||
                    group[k] != ps_.group[i])
                    mismatch("particle " + std::to_string(id[k]) +
                             " differs from the case's (kind, material or body)");
            }
        }
        const auto nf = r.get<std::uint32_t>();
        if (nf != static_cast<std::uint32_t>(ps_.field_count()))
            mismatch(std::to_string(nf) + " particle fields in the checkpoint, " +
                     std::to_string(ps_.field_count()) + " in this case");
        for (FieldId f = 0; f < ps_.field_count(); ++f) {
            const std::string name = r.get_string();
            const auto comps = r.get<std::uint32_t>();
            if (name != ps_.name(f) || comps != static_cast<std::uint32_t>(ps_.components(f)))
                mismatch("particle field '" + name + "' where this case has '" + ps_.name(f) + "'");
            for (int k = 0; k < ps_.components(f); ++k) {
                r.need(n * sizeof(double));
                std::memcpy(ps_.data(f, k), in.data() + r.at, n * sizeof(double));
                r.at += n * sizeof(double);
            }
        }
        ps_.kind = std::move(kind), ps_.material = std::move(material),
        ps_.group = std::move(group);
        ps_.id = std::move(id);
        t_ = r.get<double>(), dt_ = r.get<double>(), stage_ = r.get<std::int32_t>();
        if (stage_ < 0 || stage_ >= static_cast<int>(case_.stages.size()))
            mismatch("stage out of range");
        vmax_ = r.get<double>(), amax_ = r.get<double>();
        stats_.steps = r.get<std::uint64_t>(), stats_.sim_time = r.get<double>();
        wall_before_ = r.get<double>();
        const auto rebuilds = static_cast<long long>(r.get<std::uint64_t>());
        stats_.min_dt = r.get<double>(), stats_.max_dt = r.get<double>();
        stats_.timers.seconds = r.get<decltype(stats_.timers.seconds)>();
        next_monitor_ = r.get<double>(), next_snapshot_ = r.get<double>(),
        next_checkpoint_ = r.get<double>();
        stage_start_ = r.get<double>();
        stage_done_ = r.get<std::uint8_t>() != 0, ke_peak_ = r.get<double>(),
        rest_since_ = r.get<double>();
        rest_steps_ = r.get<std::uint64_t>();
        const auto nr = r.get<std::uint64_t>();
        if (nr > case_.stages.size()) mismatch("more stage reports than stages");
        stage_reports_.clear();
        for (std::uint64_t k = 0; k < nr; ++k) {
            StageReport sr;
            sr.name = r.get_string();
            sr.t_start = r.get<double>(), sr.t_end = r.get<double>();
            sr.stopped_at_rest = r.get<std::uint8_t>() != 0;
            sr.peak_kinetic_energy = r.get<double>(), sr.end_kinetic_energy = r.get<double>();
            stage_reports_.push_back(std::move(sr));
        }
        std::vector<double> built = r.get_vector<double>();
        if (built.size() != kDim * n)
            mismatch("neighbour reference positions have the wrong length");
        for (auto& mm : models_)
            for (auto& m : mm) m.impl->load_state(r.get_vector<std::uint8_t>());
        for (auto& b : boundaries_) b.impl->load_state(r.get_vector<std::uint8_t>());
        for (auto& g : motions_) g->load_state(r.get_vector<std::uint8_t>());
        if (!r.done()) mismatch("unexpected bytes after the engine state");

        // The neighbour lists of the interrupted run were built from the positions at its last
        // rebuild; rebuilding from those same positions (the store is in the order that rebuild
        // left) gives the same lists and the identity order. Then the current positions return.
        std::vector<double> now(kDim * n);
        for (int d = 0; d < kDim; ++d)
            for (std::size_t i = 0; i < n; ++i) {
                now[kDim * i + d] = ps_.data(f_pos_, d)[i];
                ps_.data(f_pos_, d)[i] = built[kDim * i + d];
            }
        const std::vector<std::uint32_t> before_ids = ps_.id;
        rebuild_neighbours();
        if (ps_.id != before_ids)
            throw std::runtime_error(
                "the checkpoint's particle order is not the neighbour search's");
        for (int d = 0; d < kDim; ++d)
            for (std::size_t i = 0; i < n; ++i) ps_.data(f_pos_, d)[i] = now[kDim * i + d];
        rebuild_offset_ = rebuilds - static_cast<long long>(search_->rebuilds());
        stats_.neighbour_rebuilds = static_cast<std::size_t>(rebuilds);
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(std::string("checkpoint does not fit this case: ").append(e.what()));
    }
    resumed_ = true;
}

}  // namespace seisph
