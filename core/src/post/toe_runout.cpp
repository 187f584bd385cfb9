// Run-out of the toe of a slope: how far the deposit front advanced beyond the toe over the
// ground in front of it.
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "metric.hpp"
#include "seisph/case.hpp"
#include "seisph/motion.hpp"

namespace seisph::post {

namespace {
void compute(const Inputs& x, [[maybe_unused]] Shared& sh, PostResult& r) {
    [[maybe_unused]] const auto& [c, p, monitors, base, le, sliding, input, shaken] = x;
    Json& m = r.metrics;
    // ---- run-out of the toe of a slope: how far the deposit front advanced beyond the toe
    // over the ground in front of it. Columns of width dx from the toe outwards count as
    // deposit while a soil particle's centre stands above the original ground surface (no
    // original ground particle does: their centres are dx/2 below it); a one-column gap is
    // allowed. runout_m (the far end of the whole deposit) does not see this on a slope,
    // whose ground reaches the side of the model.
    if (le.applicable) {
        const SectionPoint toe = le.section.toe(), crest = le.section.crest();
        const double dir = toe.x < crest.x ? -1.0 : 1.0;  // from the crest towards the toe
        std::vector<char> deposit;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (p.kind[i] != Kind::soil || p.pos[kDim - 1][i] <= toe.y) continue;
            const double ahead = dir * (p.pos[0][i] - toe.x);
            if (ahead < 0) continue;
            const auto col = static_cast<std::size_t>(ahead / c.dx);
            if (col >= deposit.size()) deposit.resize(col + 1, 0);
            deposit[col] = 1;
        }
        double reach = 0;
        for (std::size_t col = 0, gap = 0; col < deposit.size(); ++col) {
            if (deposit[col])
                reach = static_cast<double>(col + 1) * c.dx, gap = 0;
            else if (++gap > 1)
                break;
        }
        m["toe_runout_m"] = reach;
    }

}

void table_rows(std::ostream& os, [[maybe_unused]] const Case& c, const PostResult& r) {
    [[maybe_unused]] const Json& m = r.metrics;
    if (m.find("toe_runout_m"))
        os << "| toe_runout_m (deposit front beyond the toe) | " << fmt(metric(m, "toe_runout_m"))
           << " |\n";
}
}  // namespace

const Metric toe_runout = {"toe_runout",
    "toe_runout_m",
    "particles/final.csv; the limit equilibrium (the slope's toe and crest)", compute, table_rows};

}  // namespace seisph::post
