// post.cpp: metrics of hand-made particle sets against counts and distances worked by hand,
// particle quantities, peak_time, the failure angle of a known line, final.csv read back, and
// (moved from tests/cli/test_post.cpp) slip surfaces, deposit fronts, the primary slip line and
// the Timoshenko cantilever period. `seisph post` on a finished run is tested in
// tests/cli/test_post.cpp.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "../test_util.hpp"
#include "seisph/case.hpp"
#include "seisph/errors.hpp"
#include "seisph/post.hpp"
#include "seisph/verify.hpp"
#include "../../core/src/post/metric.hpp"

namespace fs = std::filesystem;
using namespace seisph;

namespace {

// One soil (or other) particle at initial position (x0, y0), displaced by (ux, uy), moving at
// (vx, vy), of mass m.
void add(PostParticles& p, double x0, double y0, double ux, double uy, double vx = 0, double vy = 0,
         double m = 1, Kind k = Kind::soil) {
    p.kind.push_back(k);
    p.group.push_back(k == Kind::soil ? "soil" : "box");
    p.material.push_back(k == Kind::soil ? 0 : -1);
    p.pos0[0].push_back(x0), p.pos0[1].push_back(y0);
    p.u[0].push_back(ux), p.u[1].push_back(uy);
    p.pos[0].push_back(x0 + ux), p.pos[1].push_back(y0 + uy);
    p.vel[0].push_back(vx), p.vel[1].push_back(vy);
    p.mass.push_back(m), p.density.push_back(2000), p.eps_p.push_back(0.0);
    for (auto& s : p.stress) s.push_back(0.0);
}

double metric(const Json& m, const std::string& key) {
    const Json* j = m.find(key);
    REQUIRE_MESSAGE(j, key);
    return j->number();
}

}  // namespace

TEST_CASE("post: run_metrics of a hand-made block: sliding volume, influence range, heights") {
    // A 1 m x 0.5 m block at dx = 0.1 (10 columns x 5 rows, mass 20 each), column c displaced
    // by u_x = 0.05 c + 0.01 (0.01, 0.06, .., 0.46 m); the top particle of column 0 also sank
    // by 0.6 m. Moving at 0.2 m/s, one particle at (0.3, 0.4) m/s. A wall particle far away,
    // displaced 50 m, must count for nothing.
    Case c;
    c.dx = 0.1;
    PostParticles p;
    for (int col = 0; col < 10; ++col)
        for (int row = 0; row < 5; ++row) {
            const bool sunk = col == 0 && row == 4, fast = col == 5 && row == 2;
            add(p, 0.05 + 0.1 * col, 0.05 + 0.1 * row, 0.05 * col + 0.01, sunk ? -0.6 : 0.0,
                fast ? 0.3 : 0.2, fast ? 0.4 : 0.0, 20.0);
        }
    add(p, 100.0, 0.0, 50.0, 0.0, 9.0, 0.0, 1.0, Kind::wall);
    const Json m = run_metrics(c, p);
    // |u| > threshold, area dx^2 each (x 1 m): columns with u_x above it, 5 particles a column,
    // and the sunk particle (|u| = 0.6) at every threshold:
    //   0.1: columns 2-9 -> 40 + 1 = 41 -> 0.41 m^3    0.2: columns 4-9 -> 31 -> 0.31 m^3
    //   0.3: columns 6-9 -> 21 -> 0.21 m^3             0.4: columns 8-9 -> 11 -> 0.11 m^3
    const Json* sv = m.find("sliding_volume_m3");
    REQUIRE(sv);
    CHECK(sv->find("0.1")->number() == doctest::Approx(0.41));
    CHECK(sv->find("0.2")->number() == doctest::Approx(0.31));
    CHECK(sv->find("0.3")->number() == doctest::Approx(0.21));
    CHECK(sv->find("0.4")->number() == doctest::Approx(0.11));
    CHECK(metric(m, "influence_range_m") == doctest::Approx(0.46));  // max |u_x| of the soil
    CHECK(metric(m, "max_displacement_m") ==
          doctest::Approx(std::hypot(0.01, 0.6)));  // the sunk particle
    // the highest particle (y = 0.45) plus half a cell
    CHECK(metric(m, "final_height_m") == doctest::Approx(0.5));
    CHECK(metric(m, "max_velocity_m_s") == doctest::Approx(0.5));  // |(0.3, 0.4)|
    // KE = 49 x 20 x 0.2^2 / 2 + 20 x 0.5^2 / 2 = 19.6 + 2.5
    CHECK(metric(m, "kinetic_energy_J_per_m") == doctest::Approx(22.1));
    // Columns at x = 0.06 + 0.15 c now: every one holds 5 particles and none is more than a
    // column from the next, so the front is the last one's cell edge, 1.41 + 0.05 m.
    CHECK(metric(m, "runout_m") == doctest::Approx(1.46));
    CHECK(metric(m, "deposit_tip_m") == doctest::Approx(1.46));
    c.post.runout_origin = 1.0;
    CHECK(metric(run_metrics(c, p), "runout_m") == doctest::Approx(0.46));

    // Other thresholds: keys as written, a threshold above every displacement gives 0.
    c.post.thresholds = {0.25, 1.0};
    const Json m2 = run_metrics(c, p);
    CHECK(m2.find("sliding_volume_m3")->find("0.25")->number() == doctest::Approx(0.26));
    CHECK(m2.find("sliding_volume_m3")->find("1")->number() == 0.0);
}

TEST_CASE("post: particle quantities by name") {
    PostParticles p;
    add(p, 0, 0, 0.3, -0.4, 0.6, 0.8);
    p.stress[0][0] = -30, p.stress[1][0] = -60, p.stress[2][0] = -90, p.stress[3][0] = 5;
    CHECK(particle_quantity(p, "displacement")[0] == doctest::Approx(0.5));  // |(0.3, -0.4)|
    CHECK(particle_quantity(p, "ux")[0] == 0.3);
    CHECK(particle_quantity(p, "uy")[0] == -0.4);
    CHECK(particle_quantity(p, "speed")[0] == doctest::Approx(1.0));      // |(0.6, 0.8)|
    CHECK(particle_quantity(p, "pressure")[0] == doctest::Approx(60.0));  // -(-30 - 60 - 90) / 3
    CHECK(particle_quantity(p, "sxy")[0] == 5);
    CHECK(particle_quantity(p, "density")[0] == 2000);
}

TEST_CASE("post: peak_time refines a sampled parabola's peak exactly") {
    // |y| = 1 - (t - 0.37)^2 sampled unevenly: the parabola through the three samples around
    // the largest is the curve itself, whose top is at 0.37.
    const std::vector<double> t = {0.0, 0.1, 0.25, 0.3, 0.45, 0.6, 0.8};
    std::vector<double> y, neg;
    for (double s : t) y.push_back(1 - (s - 0.37) * (s - 0.37)), neg.push_back(-y.back());
    CHECK(peak_time(t, y) == doctest::Approx(0.37).epsilon(1e-12));
    CHECK(peak_time(t, neg) == doctest::Approx(0.37).epsilon(1e-12));  // of |y|
    CHECK(peak_time({0.0, 1.0, 2.0}, {0.0, 1.0, 3.0}) == 2.0);         // at the end: that sample
    CHECK(std::isnan(peak_time({0.0, 1.0}, {1.0, 2.0})));
}

TEST_CASE("post: the failure angle of soil moved above a 60-degree line") {
    // 4 m x 2 m at dx = 0.05: soil right of x = 1 + y / tan 60 has moved 0.5 m. Per row the
    // boundary is between the last static and first moved particle (within dx / 2 of the line);
    // the least-squares line through the middle 80 % of the rows is at 60 degrees to within
    // the lattice's resolution.
    Case c;
    c.dx = 0.05;
    c.post.failure_angle = true;
    PostParticles p;
    const double cot = 1 / std::tan(60 * std::numbers::pi / 180);
    for (int i = 0; i < 80; ++i)
        for (int j = 0; j < 40; ++j) {
            const double x = (i + 0.5) * c.dx, y = (j + 0.5) * c.dx;
            add(p, x, y, x > 1 + y * cot ? 0.5 : 0.0, 0.0);
        }
    const double a = failure_angle_deg(c, p);
    MESSAGE("failure angle " << a << " deg (line 60 deg)");
    CHECK(std::abs(a - 60.0) < 1.0);
    CHECK(metric(run_metrics(c, p), "failure_angle_deg") == a);
    // Nothing moved: no boundary in any row, no angle.
    for (auto& u : p.u[0]) u = 0;
    p.pos[0] = p.pos0[0];
    CHECK(std::isnan(failure_angle_deg(c, p)));
}

TEST_CASE("post: final.csv read back: kinds, materials, masses rho dx^2, and bad rows named") {
    Case c;
    c.dx = 0.1;
    c.materials.push_back({"sand", 1800.0, "linear_elastic", {}});
    c.materials.push_back({"clay", 2100.0, "linear_elastic", {}});
    const fs::path dir = test::temp_dir("unit-post-csv");
    const std::string head =
        "id,kind,material,x,y,x0,y0,ux,uy,vx,vy,density,sxx,syy,szz,sxy,eps_p,shear_strain,"
        "sheared,moved\n";
    std::ofstream(dir / "final.csv") << head
                                     << "0,soil,clay,1.5,0.25,1,0.25,0.5,0,0.1,-0.2,2105,-1,-2,"
                                        "-3,0.5,0.01,0.02,1,1\n"
                                     << "1,wall,box,0,-0.05,0,-0.05,0,0,0,0,2000,0,0,0,0,0,0,0,0\n";
    const PostParticles p = read_particles_csv(dir / "final.csv", c);
    REQUIRE(p.size() == 2);
    CHECK(p.kind[0] == Kind::soil);
    CHECK(p.kind[1] == Kind::wall);
    CHECK(p.material[0] == 1);  // clay
    CHECK(p.material[1] == -1);
    CHECK(p.group[1] == "box");
    CHECK(p.mass[0] == doctest::Approx(2100 * 0.01));  // the material's density x dx^2
    CHECK(p.mass[1] == 0.0);
    CHECK(p.pos[0][0] == 1.5);
    CHECK(p.pos0[0][0] == 1.0);
    CHECK(p.u[0][0] == 0.5);
    CHECK(p.vel[1][0] == -0.2);
    CHECK(p.density[0] == 2105);
    CHECK(p.stress[2][0] == -3);
    CHECK(p.eps_p[0] == 0.01);
    CHECK(p.has_eps_p);

    auto error_of = [&](const std::string& text) -> std::string {
        std::ofstream(dir / "bad.csv") << text;
        try {
            read_particles_csv(dir / "bad.csv", c);
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    };
    CHECK(error_of(head + "0,soil,silt,1,1,1,1,0,0,0,0,1,0,0,0,0,0,0,0,0\n")
              .find("bad.csv:2: material \"silt\"") != std::string::npos);
    CHECK(error_of(head + "0,rock,sand,1,1,1,1,0,0,0,0,1,0,0,0,0,0,0,0,0\n")
              .find("bad.csv:2: kind \"rock\"") != std::string::npos);
    CHECK(error_of("").find("empty file") != std::string::npos);
    CHECK(error_of(head).find("no particles") != std::string::npos);
    CHECK(!error_of("id,kind\n0,soil\n").empty());  // columns missing
}

// ------------------------------------------------------------------------------------------
// Moved from tests/cli/test_post.cpp (unchanged): core functions on hand-made particle sets.

TEST_CASE("slip surfaces: a block that slid above a known line gives that line by both methods") {
    // A 4 m x 2 m block at dx = 0.1: the soil above y = 0.4 x + 0.2 (initial configuration)
    // has moved 1 m and carries eps_p = 0.1, except a band one particle thick just above the
    // line with eps_p = 1. The displacement surface is the bottom of the moved cells, the
    // strain surface the band's centres: both within one spacing of the line.
    Case c;
    c.dx = 0.1;
    PostParticles p;
    for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 20; ++j) {
            const double x = (i + 0.5) * 0.1, y = (j + 0.5) * 0.1, line = 0.4 * x + 0.2;
            const bool above = y > line, band = above && y - line < 0.1;
            p.kind.push_back(Kind::soil);
            p.group.push_back("soil");
            p.material.push_back(0);
            for (int d = 0; d < 2; ++d) {
                p.pos0[d].push_back(d ? y : x);
                p.u[d].push_back(above && d == 0 ? 1.0 : 0.0);
                p.pos[d].push_back((d ? y : x) + (above && d == 0 ? 1.0 : 0.0));
                p.vel[d].push_back(0.0);
            }
            p.mass.push_back(1), p.density.push_back(1),
                p.eps_p.push_back(band    ? 1.0
                                  : above ? 0.1
                                          : 0.0);
            for (auto& s : p.stress) s.push_back(0.0);
        }
    p.has_eps_p = true;
    const PostResult r = post_process(c, p, {}, MonitorSeries{}, SlopeLimitEquilibrium{});
    REQUIRE(r.by_displacement.x.size() >= 30);
    REQUIRE(r.by_strain.x.size() >= 30);
    for (std::size_t k = 0; k < r.by_displacement.x.size(); ++k)
        CHECK(std::abs(r.by_displacement.y[k] - (0.4 * r.by_displacement.x[k] + 0.2)) <= 0.1);
    for (std::size_t k = 0; k < r.by_strain.x.size(); ++k)
        CHECK(std::abs(r.by_strain.y[k] - (0.4 * r.by_strain.x[k] + 0.2)) <= 0.1);
    const Json* mean = r.metrics.find("mean_vertical_distance_m");
    REQUIRE(mean);
    CHECK(mean->number() <= 0.1);
    CHECK(r.metrics.find("iou")->number() >= 0.9);
    CHECK(r.metrics.find("sliding_volume_m3")->find("0.4")->number() > 0);
    CHECK(r.strain_field == "eps_p");
}

TEST_CASE("slip surfaces without eps_p: the shear strain is fitted from the displacements") {
    // Simple shear u_x = 0.01 y plus a uniform stretch e_xx = -e_yy = 0.002 on a lattice: the
    // least-squares gradient is exact for a linear field, so every particle, edges included,
    // has gamma_max = sqrt((e_xx - e_yy)^2 + 4 e_xy^2) = sqrt(0.004^2 + 0.01^2).
    Case c;
    c.dx = 0.1;
    PostParticles p;
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 8; ++j) {
            const double x = (i + 0.5) * 0.1, y = (j + 0.5) * 0.1;
            const double ux = 0.01 * y + 0.002 * x, uy = -0.002 * y;
            p.kind.push_back(Kind::soil);
            p.group.push_back("soil");
            p.material.push_back(0);
            p.pos0[0].push_back(x), p.pos0[1].push_back(y);
            p.u[0].push_back(ux), p.u[1].push_back(uy);
            p.pos[0].push_back(x + ux), p.pos[1].push_back(y + uy);
            p.vel[0].push_back(0.0), p.vel[1].push_back(0.0);
            p.mass.push_back(1), p.density.push_back(1), p.eps_p.push_back(0.0);
            for (auto& s : p.stress) s.push_back(0.0);
        }
    const PostResult r = post_process(c, p, {}, MonitorSeries{}, SlopeLimitEquilibrium{});
    CHECK(r.strain_field == "shear_strain");
    const double want = std::hypot(0.004, 0.01);
    for (double g : r.shear_strain) CHECK(g == doctest::Approx(want).epsilon(1e-9));
}

namespace {
// A soil particle at rest at (x, y) that has not moved.
void add_resting_soil(PostParticles& p, double x, double y) {
    p.kind.push_back(Kind::soil);
    p.group.push_back("soil");
    p.material.push_back(0);
    for (int d = 0; d < 2; ++d) {
        p.pos0[d].push_back(d ? y : x), p.pos[d].push_back(d ? y : x);
        p.u[d].push_back(0.0), p.vel[d].push_back(0.0);
    }
    p.mass.push_back(1), p.density.push_back(1), p.eps_p.push_back(0.0);
    for (auto& s : p.stress) s.push_back(0.0);
}
}  // namespace

TEST_CASE(
    "front_at_thickness_m: the deposit front where a known profile thins below each thickness") {
    // A wedge deposit on x in [0, 1] m at dx = 0.01: columns of round(h / dx) particles for
    // h(x) = 0.5 (1 - x), so the front at thickness t is x = 1 - 2 t. Bin averages and the
    // interpolation between bin centres are exact for a linear profile; the columns' rounding
    // leaves +-dx. A trail of single particles beyond x = 1.2 does not extend the front, and
    // runout_m (two particles per column) ends where a column still holds two: x = 0.97.
    Case c;
    c.dx = 0.01;
    c.post.front_thickness = {0.02, 0.05, 0.1};
    c.post.front_bin = 0.04;
    PostParticles p;
    auto add = [&p](double x, double y) { add_resting_soil(p, x, y); };
    for (int i = 0; i < 100; ++i) {
        const double x = (i + 0.5) * 0.01;
        const long n = std::lround(50.0 * (1.0 - x));  // h / dx
        for (long j = 0; j < n; ++j) add(x, (j + 0.5) * 0.01);
    }
    for (int i = 0; i < 10; ++i) add(1.2 + 0.05 * i, 0.005);
    const Json m = run_metrics(c, p);
    const Json* fr = m.find("front_at_thickness_m");
    REQUIRE(fr);
    for (double t : c.post.front_thickness) {
        char key[32];
        std::snprintf(key, sizeof key, "%g", t);
        const double got = fr->find(key)->number(), want = 1.0 - 2.0 * t;
        MESSAGE("thickness " << t << " m: front " << got << " m (profile " << want << " m)");
        CHECK(std::abs(got - want) <= 0.015);
    }
    CHECK(m.find("runout_m")->number() == doctest::Approx(0.97).epsilon(0.01));
    // deposit_tip_m: the last column holding any particle (x = 0.985, its cell reaching 0.995
    // as runout_m's does); the trail, 5 columns apart, does not count.
    CHECK(m.find("deposit_tip_m")->number() == doctest::Approx(0.995).epsilon(0.005));
}

TEST_CASE("primary_slip_metrics: the line between moving and resting soil of a known field") {
    // A 0.2 m x 0.1 m block at dx = 0.0025: soil right of the line through (0.2, 0) at 55 deg
    // moves at 1 m/s and faster towards the top (1 + 10 y), the rest at 1 mm/s. Every threshold
    // between the two speeds finds the line: 55 deg within a spacing's worth of angle.
    Case c;
    c.dx = 0.0025;
    c.post.primary_slip_thresholds = {0.01, 0.1, 0.5};
    PostParticles p;
    p.time = 0.1;
    const double slope = std::tan(55.0 * std::numbers::pi / 180.0);
    for (int i = 0; i < 80; ++i)
        for (int j = 0; j < 40; ++j) {
            const double x = (i + 0.5) * c.dx, y = (j + 0.5) * c.dx;
            add_resting_soil(p, x, y);
            p.vel[0].back() = x > 0.2 - y / slope ? 1.0 + 10.0 * y : 1e-3;
        }
    const Json m = primary_slip_metrics(c, p);
    CHECK(m.find("time_s")->number() == doctest::Approx(0.1));
    CHECK(m.find("peak_speed_m_s")->number() == doctest::Approx(2.0).epsilon(0.01));
    for (const char* thr : {"0.01", "0.1", "0.5"}) {
        const double a = m.find("angle_deg")->find(thr)->number();
        MESSAGE("threshold " << std::string(thr) << ": " << a << " deg over "
                             << m.find("rows")->find(thr)->number() << " rows (line 55 deg)");
        CHECK(std::abs(a - 55.0) < 1.0);
    }
    // Nothing moves: no boundary, no angle.
    for (auto& v : p.vel[0]) v = 0.0;
    CHECK(std::isnan(primary_slip_metrics(c, p).find("angle_deg")->find("0.1")->number()));
}

TEST_CASE(
    "run_metrics: a particle flung 10^9 m away neither extends the fronts nor sizes their tables") {
    Case c;
    c.dx = 0.1;
    c.post.front_thickness = {0.1};
    PostParticles p;
    auto add = [&p](double x, double y) { add_resting_soil(p, x, y); };
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 3; ++j) add((i + 0.5) * 0.1, (j + 0.5) * 0.1);  // 1 m x 0.3 m
    add(1e9, 0.05);
    const Json m = run_metrics(c, p);
    CHECK(m.find("runout_m")->number() <=
          1.0 + c.dx);  // the block's edge (see runout_m's definition)
    CHECK(m.find("front_at_thickness_m")->find("0.1")->number() ==
          doctest::Approx(1.0).epsilon(0.1));
}

namespace {
// Clamped-free Timoshenko beam by shooting, independent of the frequency equation: W'' = Psi' -
// rho omega^2 W / (kappa G), Psi'' = -(kappa G A (W' - Psi) + rho I omega^2 Psi) / (E I), W = Psi
// = 0 at x = 0; the two fundamental solutions must leave E I Psi' = kappa G A (W' - Psi) = 0 at
// x = L: the first root in omega of that 2 x 2 determinant (RK4, 4000 steps).
double timoshenko_by_shooting(double E, double G, double kappa, double rho, double H, double L) {
    const double A = H, I = H * H * H / 12;
    auto det = [&](double w) {
        double end[2][4];
        for (int s = 0; s < 2; ++s) {
            double y[4] = {0.0, s == 0 ? 1.0 : 0.0, 0.0, s == 1 ? 1.0 : 0.0};  // W, W', Psi, Psi'
            auto rhs = [&](const double* q, double* d) {
                d[0] = q[1];
                d[1] = q[3] - rho * w * w * q[0] / (kappa * G);
                d[2] = q[3];
                d[3] = -(kappa * G * A * (q[1] - q[2]) + rho * I * w * w * q[2]) / (E * I);
            };
            const int n = 4000;
            const double h = L / n;
            for (int k = 0; k < n; ++k) {
                double k1[4], k2[4], k3[4], k4[4], t[4];
                rhs(y, k1);
                for (int j = 0; j < 4; ++j) t[j] = y[j] + 0.5 * h * k1[j];
                rhs(t, k2);
                for (int j = 0; j < 4; ++j) t[j] = y[j] + 0.5 * h * k2[j];
                rhs(t, k3);
                for (int j = 0; j < 4; ++j) t[j] = y[j] + h * k3[j];
                rhs(t, k4);
                for (int j = 0; j < 4; ++j) y[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
            }
            for (int j = 0; j < 4; ++j) end[s][j] = y[j];
        }
        return end[0][3] * (end[1][1] - end[1][2]) - end[1][3] * (end[0][1] - end[0][2]);
    };
    const double w_eb =
        1.875104068711961 * 1.875104068711961 * std::sqrt(E * I / (rho * A * std::pow(L, 4)));
    double lo = 0.5 * w_eb, hi = 1.001 * w_eb;
    REQUIRE(det(lo) * det(hi) <= 0);
    for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (det(lo) * det(mid) <= 0 ? hi : lo) = mid;
    }
    return 2 * M_PI / (0.5 * (lo + hi));
}
}  // namespace

TEST_CASE(
    "Timoshenko cantilever period: the frequency equation against shooting, and the slender "
    "limit") {
    // The oscillating plate of configs/verification/oscillating_plate.toml, plane strain
    const double E = 2e6, nu = 0.3975, rho = 1000, Ep = E / (1 - nu * nu), G = E / (2 * (1 + nu));
    const double H = 0.02, L = 0.2;
    const double t_eq = timoshenko_cantilever_period(Ep, G, 5.0 / 6.0, rho, H, L);
    const double t_shoot = timoshenko_by_shooting(Ep, G, 5.0 / 6.0, rho, H, L);
    const double t_eb = 2 * M_PI /
                        (1.875104068711961 * 1.875104068711961 *
                         std::sqrt(Ep * H * H / (12 * rho * L * L * L * L)));
    MESSAGE("plate: Timoshenko " << t_eq << " s (shooting " << t_shoot << " s), Euler-Bernoulli "
                                 << t_eb << " s");
    CHECK(t_eq == doctest::Approx(t_shoot).epsilon(1e-6));
    CHECK(t_eq > t_eb);
    CHECK(t_eq < 1.02 * t_eb);
    // a slender beam (H/L = 1e-3) is Euler-Bernoulli's
    const double slender = timoshenko_cantilever_period(Ep, G, 5.0 / 6.0, rho, 2e-4, L);
    const double slender_eb =
        2 * M_PI /
        (1.875104068711961 * 1.875104068711961 * std::sqrt(Ep * 4e-8 / (12 * rho * L * L * L * L)));
    CHECK(slender == doctest::Approx(slender_eb).epsilon(1e-5));
}

TEST_CASE("post metrics: one registration list, each metric declared, run in its order") {
    const auto& list = post::metrics();
    std::vector<std::string> names;
    for (const post::Metric& m : list) {
        CAPTURE(m.name);
        CHECK(std::string(m.writes).size() > 0);
        CHECK(std::string(m.needs).size() > 0);
        CHECK(static_cast<bool>(m.compute));
        names.push_back(m.name);
    }
    CHECK(names == std::vector<std::string>{"input_motion", "monitor_motion", "slip_surface",
                                            "toe_runout", "limit_equilibrium"});
    // post_process runs them after run_metrics' deposit figures: a block of soil (no slope, no
    // motion) gets the slip surface, then the limit equilibrium's "not applicable"
    Case c;
    c.dx = 0.1;
    PostParticles p;
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 5; ++j) add_resting_soil(p, (i + 0.5) * 0.1, (j + 0.5) * 0.1);
    SlopeLimitEquilibrium le;
    le.reason = "no slope in this test";
    const PostResult r = post_process(c, p, {}, MonitorSeries{}, le);
    const Json::Object* members = r.metrics.members();
    REQUIRE(members);
    std::vector<std::string> keys;
    for (const auto& [k, v] : *members) keys.push_back(k);
    auto at = [&](const std::string& k) {
        return std::find(keys.begin(), keys.end(), k) - keys.begin();
    };
    REQUIRE(at("max_displacement_m") < static_cast<long>(keys.size()));
    REQUIRE(at("slip_surface") < static_cast<long>(keys.size()));
    REQUIRE(at("limit_equilibrium") < static_cast<long>(keys.size()));
    CHECK(at("max_displacement_m") < at("slip_surface"));
    CHECK(at("slip_surface") < at("limit_equilibrium"));
    CHECK(at("input_motion") == static_cast<long>(keys.size()));  // not shaken: no input
    CHECK(*r.metrics.at("limit_equilibrium.reason")->string() == "no slope in this test");
}
