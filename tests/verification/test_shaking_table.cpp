// The paper's shaking-table validation (issue 5 item 7),
// configs/validation/shaking_table_slope.toml run coarse (dx = 0.025 m, 0.5 s geostatic, 1.5 s of
// the 0.5 g, 5 Hz motion). The experiment's numbers are not in the paper, so these are checks that
// must hold without them: the slope (Bishop FS 1.74) stands under gravity, slides toward its toe
// when shaken above its yield coefficient (k_y = 0.40 < 0.5 g), and no field goes NaN.
#include <algorithm>
#include <cmath>
#include <map>

#include "run_case.hpp"
#include "seisph/post.hpp"

using namespace seisph;

namespace {

constexpr double kHeight = 0.5;  // slope height of the config (m)
const char* const kConfig = "configs/validation/shaking_table_slope.toml";

struct Run {
    Json summary;
    std::vector<MonitorSeries> monitors;
    PostParticles particles;
};

Run run(const std::vector<Override>& overrides, const std::string& tag) {
    Registry r;
    test::use_build_plugins(r);
    const Case c = load_case(test::source_dir() / kConfig, overrides, r);
    Engine e(c, r);
    RunWriter w(test::temp_dir(tag), false, true);
    e.run(w);
    Run out;
    out.summary = w.finish(e, "ok", "");
    out.monitors = w.monitors();
    out.particles = post_particles(e);
    return out;
}

double metric(const Json& summary, const std::string& key) {
    const Json* j = summary.find(key);
    REQUIRE(j != nullptr);
    return j->number();
}

const MonitorSeries& monitor(const Run& r, const std::string& name) {
    const auto it = std::find_if(r.monitors.begin(), r.monitors.end(),
                                 [&](const MonitorSeries& m) { return m.name == name; });
    REQUIRE(it != r.monitors.end());
    REQUIRE(!it->ux.empty());
    return *it;
}

// Every soil particle's position, displacement, velocity and stress is finite.
bool all_finite(const PostParticles& p) {
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.kind[i] != Kind::soil) continue;
        for (int d = 0; d < kDim; ++d)
            if (!std::isfinite(p.pos[d][i]) || !std::isfinite(p.u[d][i]) ||
                !std::isfinite(p.vel[d][i]))
                return false;
        for (const auto& s : p.stress)
            if (!std::isfinite(s[i])) return false;
    }
    return true;
}

const std::vector<Override> kCoarse = {{"discretisation.spacing", "0.025"},
                                       {"stages[0].duration", "0.5"},
                                       {"ground_motions.table.start_time", "0.5"}};

}  // namespace

TEST_CASE("shaking-table slope (coarse): stands under gravity, below 1 % of H") {
    // Displacement from t = 0 (no reset at the end of the geostatic stage), then 0.3 s more
    // without shaking and without damping: the elastic settlement alone is about
    // rho g H'^2 / 2M = 0.4 mm for the 0.6 m column behind the crest.
    auto o = kCoarse;
    o.insert(o.end(), {{"stages[0].reset_displacement", "false"},
                       {"stages[1].ground_motion", "\"\""},
                       {"stages[1].duration", "0.3"},
                       {"stages[2].duration", "0.01"}});
    const Run r = run(o, "shaking-table-stand");
    const double fs = metric(r.summary, "fs_static");
    const double umax = metric(r.summary, "max_displacement_m");
    const double vmax = metric(r.summary, "max_velocity_m_s");
    MESSAGE("Bishop FS " << fs << "; after gravity + 0.3 s: max displacement " << umax
                         << " m (limit " << 0.01 * kHeight << "), max velocity " << vmax << " m/s");
    CHECK(fs > 1.0);
    CHECK(all_finite(r.particles));
    CHECK(umax < 0.01 * kHeight);
    CHECK(vmax < 0.01);
}

TEST_CASE("shaking-table slope (coarse): shaken at 0.5 g > k_y it slides toward the toe") {
    auto o = kCoarse;
    o.insert(o.end(), {{"ground_motions.table.duration", "1.5"},
                       {"stages[1].duration", "1.5"},
                       {"stages[2].duration", "0.2"}});
    const Run r = run(o, "shaking-table-shaken");
    REQUIRE(all_finite(r.particles));
    const double k_y = metric(r.summary, "k_y");
    const double umax = metric(r.summary, "max_displacement_m");
    const double uxmax = metric(r.summary, "influence_range_m");
    const MonitorSeries& crest = monitor(r, "crest");
    const MonitorSeries& face = monitor(r, "face");
    MESSAGE("k_y " << k_y << "; max displacement " << umax
                   << " m, max horizontal (influence range) " << uxmax << " m; crest ("
                   << crest.ux.back() << ", " << crest.uy.back() << ") m, face (" << face.ux.back()
                   << ", " << face.uy.back() << ") m");
    CHECK(k_y < 0.5);
    CHECK(std::isfinite(umax));
    CHECK(umax > 0.01);     // more than a centimetre: the slope has failed, not just shaken
    CHECK(umax < kHeight);  // and has not blown up
    CHECK(uxmax > 0.5 * umax);
    // The toe is on the left: downslope is -x and down. The crest edge and the middle of the
    // face move that way by more than 5 mm.
    for (const MonitorSeries* m : {&crest, &face}) {
        CHECK(m->ux.back() < -0.005);
        CHECK(m->uy.back() < 0.0);
    }
    // The sliding mass is near the face: the soil of the base layer behind the crest (x > 1 m,
    // y < 0.1 m, far below the Bishop circle) moves by less than a fifth of the maximum.
    double ubase = 0;
    const PostParticles& p = r.particles;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.kind[i] == Kind::soil && p.pos0[0][i] > 1.0 && p.pos0[1][i] < 0.1)
            ubase = std::max(ubase, std::hypot(p.u[0][i], p.u[1][i]));
    MESSAGE("base layer behind the crest: max displacement " << ubase << " m");
    CHECK(ubase < 0.2 * umax);
    // Deposit profile (the highest soil particle per column of width dx): the crest edge has
    // come down. Initially the column at x = 0.8-0.825 m is 0.6 m high.
    std::map<long, double> top;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.kind[i] == Kind::soil) {
            const long col = std::lround(std::floor(p.pos[0][i] / 0.025));
            top[col] = std::max(top.count(col) ? top[col] : -INFINITY, p.pos[1][i] + 0.0125);
        }
    MESSAGE("deposit height at x = 0.80-0.825 m: " << top[32] << " m (initially 0.6 m)");
    CHECK(top[32] < 0.6 - 0.005);
}
