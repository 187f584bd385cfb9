// Issue 16 section 2: the 3D core (seisph-core-3d, SEISPH_DIM=3) against closed forms, the list of
// the issue: a geostatic block (sigma_v = rho g (H - z), sigma_h = K0 sigma_v, interior within 2 %)
// and the P- and S-wave speeds within 2 %; and the one seisph running a 3D case, the 3D loader
// refusing 2D-only plugins. Built as verification3d_tests (tests/CMakeLists.txt, with
// SEISPH_BUILD_3D). z is vertical in 3D.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "../verification/run_case.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/geometry.hpp"
#include "seisph/kernel.hpp"
#include "seisph/memory.hpp"
#include "seisph/registry.hpp"
#include "seisph/sph_terms.hpp"
#include "seisph/wall.hpp"

using namespace seisph;

static_assert(kDim == 3, "the 3D verification set is built against seisph-core-3d");

TEST_CASE(
    "3D geostatic block initialised with K0 stays in the K0 state within 2 % (interior), 5 % at "
    "the walls and base corners") {
    const auto r = test::run_case("configs/verification/3d/geostatic.toml", {}, "geostatic-3d");
    const auto& v = r.verification;
    REQUIRE(v.kind == "geostatic");
    for (const auto& line : v.lines) MESSAGE(line);
    // sxx and syy horizontal, szz vertical in 3D
    for (const char* c : {"sxx", "syy", "szz"}) {
        INFO(c);
        CHECK(v.numbers.at(std::string(c) + "_l2_error") < 0.02);
        for (const char* region : {"corner", "base", "side"})
            CHECK(v.numbers.at(std::string(region) + "_" + c + "_l2_error") < 0.05);
    }
    CHECK(v.numbers.at("max_velocity_m_s") < 1e-3 * std::sqrt(9.81 * 4.0));
    CHECK(v.passed);
    // particles/final.csv carries the z columns in 3D
    const std::string csv = test::read_file(
        std::filesystem::temp_directory_path() /
        ("seisph-test-geostatic-3d-" + std::to_string(::getpid())) / "particles" / "final.csv");
    CHECK(csv.rfind("id,kind,material,x,y,z,x0,y0,z0,ux,uy,uz,vx,vy,vz,density,sxx,syy,szz,sxy,"
                    "sxz,syz,",
                    0) == 0);
}

TEST_CASE("3D P-wave pulse travels at sqrt((K + 4G/3)/rho) within 2 %") {
    const auto r = test::run_case("configs/verification/3d/p_wave.toml", {}, "p-wave-3d");
    const auto& v = r.verification;
    REQUIRE(v.kind == "p_wave");
    for (const auto& line : v.lines) MESSAGE(line);
    const double E = 1e8, nu = 0.3, rho = 2000;
    const double M = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
    CHECK(v.numbers.at("reference_m_s") == doctest::Approx(std::sqrt(M / rho)));
    CHECK(v.numbers.at("relative_error") < 0.02);
    CHECK(v.passed);
}

TEST_CASE("3D S-wave pulse travels at sqrt(G/rho) within 2 %") {
    const auto r = test::run_case("configs/verification/3d/s_wave.toml", {}, "s-wave-3d");
    const auto& v = r.verification;
    REQUIRE(v.kind == "s_wave");
    for (const auto& line : v.lines) MESSAGE(line);
    const double E = 1e8, nu = 0.3, rho = 2000, G = E / (2 * (1 + nu));
    CHECK(v.numbers.at("reference_m_s") == doctest::Approx(std::sqrt(G / rho)));
    CHECK(v.numbers.at("relative_error") < 0.02);
    CHECK(v.passed);
}

// The layers of a box with every face built: all cells within L layers outside it but those
// beyond the lid (top not built here), each with a unit normal that names its side.
TEST_CASE("3D wall layers cover the five built faces of a box with their edges and corners") {
    ParticleStore ps;
    for (const char* f : {field::pos, field::pos0}) ps.add_field(f, kDim);
    ps.add_field(field::rho, 1), ps.add_field(field::mass, 1);
    const FieldId fn = ps.add_field(field::normal, kDim);
    WallLayers w;
    w.lo = {0.0, 0.0, 0.0}, w.hi = {1.0, 0.5, 2.0};
    w.layers = 2, w.density = 1000;
    for (int s : {wall_bottom, wall_left, wall_right, wall_front, wall_back}) w.sides[s] = true;
    const double dx = 0.25;
    const std::size_t n = add_wall_layers(ps, w, 1, dx, fn);
    // the extended box below the lid (4+4) x (2+4) x (8+2) cells, less the box's 4 x 2 x 8
    CHECK(n == 8 * 6 * 10 - 4 * 2 * 8);
    int sides[6] = {};
    for (std::size_t i = 0; i < ps.size(); ++i) {
        const double nx = ps.data(fn, 0)[i], ny = ps.data(fn, 1)[i], nz = ps.data(fn, 2)[i];
        CHECK(std::abs(nx * nx + ny * ny + nz * nz - 1.0) < 1e-12);
        ++sides[wall_side_of_normal(nx, ny, nz)];
    }
    CHECK(sides[wall_top] == 0);
    CHECK(sides[wall_bottom] == 8 * 6 * 2);                    // the base spans edges and corners
    CHECK(sides[wall_left] == 2 * 6 * 8);                      // x faces span the y edges
    CHECK(sides[wall_front] + sides[wall_back] == 4 * 4 * 8);  // y faces: inside x only
}

// The 3D building blocks of seisph/sph_terms.hpp: the 3 x 3 inverse of the kernel-gradient
// correction and the first-order MLS correction with the 4 x 4 linear basis.
TEST_CASE("3D kernel-gradient correction: the 3 x 3 inverse, and the corrected gradient is exact") {
    const double C[3][3] = {{0.9, 0.05, -0.02}, {0.05, 1.1, 0.03}, {-0.02, 0.03, 0.8}};
    double inv[3][3];
    REQUIRE(sph::invert_correction(C, inv));
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) {
            double s = 0;
            for (int r = 0; r < 3; ++r) s += C[p][r] * inv[r][q];
            CHECK(s == doctest::Approx(p == q ? 1.0 : 0.0).epsilon(1e-14));
        }
    const double Z[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 0}};
    double keep[3][3] = {{7, 7, 7}, {7, 7, 7}, {7, 7, 7}};
    CHECK_FALSE(sph::invert_correction(Z, keep));
    CHECK(keep[0][0] == 7);
    // L~ C^-1 with L~ = A C recovers A
    const double A[3][3] = {{0.3, -0.2, 0.1}, {0.5, 0.1, -0.4}, {0.0, 0.2, 0.7}};
    double L[3][3] = {};
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q)
            for (int r = 0; r < 3; ++r) L[p][q] += A[p][r] * C[r][q];
    sph::correct_gradient(L, inv);
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) CHECK(L[p][q] == doctest::Approx(A[p][q]).epsilon(1e-12));
}

TEST_CASE("3D MLS correction reproduces a linear field on a jittered cloud, also one-sided") {
    std::uint64_t seed = 7;
    auto rnd = [&seed] {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<double>(seed >> 11) / 4503599627370496.0 - 1.0;
    };
    const Kernel K(KernelType::cubic_spline, 1.2);
    for (bool half : {false, true}) {  // the whole ball, or only z >= 0 (a free surface)
        std::vector<std::array<double, 3>> d;
        for (int i = -2; i <= 2; ++i)
            for (int j = -2; j <= 2; ++j)
                for (int k = half ? 0 : -2; k <= 2; ++k)
                    if (i || j || k)
                        d.push_back({i + 0.1 * rnd(), j + 0.1 * rnd(), k + 0.1 * rnd()});
        double A[4][4] = {};
        A[0][0] = K.W(0.0);
        for (const auto& x : d) {
            const double dd[3] = {x[0], x[1], x[2]};
            sph::mls_moment_pair(A, K.W(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])), dd);
        }
        double beta[4] = {};
        REQUIRE(sph::mls_linear_correction(A, beta));
        // phi = 2 + 0.3 x - 0.5 y + 0.7 z at the offsets x_ij (phi_i = 2 at the centre)
        double sum = K.W(0.0) * beta[0] * 2.0, sw = K.W(0.0) * beta[0];
        for (const auto& x : d) {
            const double dd[3] = {x[0], x[1], x[2]};
            const double w =
                sph::mls_weight(beta, K.W(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])), dd);
            sum += w * (2.0 - 0.3 * x[0] + 0.5 * x[1] - 0.7 * x[2]);  // x_j = x_i - x_ij
            sw += w;
        }
        INFO("one-sided: " << half);
        CHECK(sw == doctest::Approx(1.0).epsilon(1e-12));
        CHECK(sum == doctest::Approx(2.0).epsilon(1e-12));
    }
    double A0[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 0}};  // all in a plane
    double b0[4] = {};
    CHECK_FALSE(sph::mls_linear_correction(A0, b0));
    CHECK(b0[0] == 1.0);
}

// ---- one seisph for both dimensions (issue 16 section 2)

// The executable of the 2D suites runs a 3D case ([case] dimension = 3) with the plugins' 3D
// builds, and checks one; a 2D case is refused by the 3D core (the command line would run it in
// the 2D one).
TEST_CASE("the one seisph runs and checks a 3D case, and the 3D core refuses a 2D case") {
    const std::string geo =
        (test::source_dir() / "configs/verification/3d/geostatic.toml").string();
    const auto out = test::temp_dir("cli-3d") / "run";
    // stopped after 5 steps (as by SIGINT), then resumed: --resume takes the dimension from the
    // run's resolved case
    const auto stop = test::seisph_cli(
        "run " + geo + " --quiet --threads 1 --set stages[0].duration=0.004 --out " + out.string() +
        " --stop-after-steps 5");
    INFO(stop.output);
    CHECK(stop.code == 130);
    CHECK(test::read_file(out / "resolved.toml").find("dimension = 3") != std::string::npos);
    const auto r = test::seisph_cli("run --resume " + out.string() + " --quiet --threads 1");
    INFO(r.output);
    REQUIRE(r.code == 0);
    CHECK(test::read_file(out / "summary.json").find("\"status\": \"ok\"") != std::string::npos);
    const std::string csv = test::read_file(out / "particles" / "final.csv");
    CHECK(csv.rfind("id,kind,material,x,y,z,", 0) == 0);
    const auto c = test::seisph_cli("check " + geo);
    CHECK(c.code == 0);
    CHECK(c.output.find("dimension = 3") != std::string::npos);
    CHECK(c.output.find("# case is valid") != std::string::npos);

    Registry reg;
    test::use_build_plugins(reg);
    try {
        load_case(test::source_dir() / "configs/verification/geostatic.toml", {}, reg);
        FAIL("a 2D case was read by the 3D core");
    } catch (const DimensionError& e) {
        CHECK(e.wanted() == 2);
        CHECK(std::string(e.what()).find("the case is 2D and this seisph core is 3D") !=
              std::string::npos);
    }
}

TEST_CASE("the 3D loader: a plugin that offers only 2D says so, and seisph run exits 2") {
    Registry reg;
    reg.set_search_path({SEISPH_FIXTURE_DIR});  // the fixtures are built for 2D only
    std::string msg;
    try {
        reg.load("throwing");
    } catch (const PluginError& e) {
        msg = e.what();
    }
    INFO(msg);
    CHECK(msg.find("plugin 'throwing' offers only 2D (") != std::string::npos);
    CHECK(msg.find("this case is 3D ([case] dimension = 3)") != std::string::npos);
    CHECK(msg.find("seisph_throwing.3d.so") != std::string::npos);
    // through the command line: the 3D case names a model only built for 2D
    const std::string geo =
        (test::source_dir() / "configs/verification/3d/geostatic.toml").string();
    const auto r = test::seisph_cli("check " + geo + " --plugin-path " + SEISPH_FIXTURE_DIR +
                                    " --set materials.soil.model=throwing");
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(r.output.find("plugin 'throwing' offers only 2D") != std::string::npos);
}

// What is written for 2D only refuses a 3D case through the one seisph, exit 2, saying why.
TEST_CASE("free_field, second_order_correction and seisph post refuse a 3D case with exit 2") {
    const std::string geo =
        (test::source_dir() / "configs/verification/3d/geostatic.toml").string();
    const auto ff = test::seisph_cli("check " + geo + " --set 'boundaries.ff.type=\"free_field\"'");
    INFO(ff.output);
    CHECK(ff.code == 2);
    // built for 2D only (plugins/boundary/free_field/CMakeLists.txt): the loader says so
    CHECK(ff.output.find("plugin 'free_field' offers only 2D") != std::string::npos);
    const auto so =
        test::seisph_cli("check " + geo + " --set discretisation.second_order_correction=true");
    INFO(so.output);
    CHECK(so.code == 2);
    CHECK(so.output.find("second_order_correction is written for 2D only; this case is 3D") !=
          std::string::npos);
    const auto out = test::temp_dir("post-3d") / "run";
    REQUIRE(test::seisph_cli("run " + geo + " --quiet --threads 1 --set stages[0].duration=0.001 " +
                             "--out " + out.string())
                .code == 0);
    const auto post = test::seisph_cli("post " + out.string());
    INFO(post.output);
    CHECK(post.code == 2);
    CHECK(post.output.find("reading particles back is 2D only") != std::string::npos);
}

// The memory estimate of `check` counts the boundary layers of a 3D box as a shell around its
// faces, edges and corners (it counted a 2D perimeter before: 384 for the geostatic block's 3,888
// wall particles). It is an upper bound for refusing a case that cannot fit: at least the
// particles the engine makes, and not wildly more.
TEST_CASE(
    "3D memory estimate: the boundary layers at least as many as the engine makes, within 3 "
    "times") {
    Registry reg;
    test::use_build_plugins(reg);
    for (const char* cfg :
         {"configs/verification/3d/geostatic.toml", "configs/verification/3d/p_wave.toml"}) {
        const Case c = load_case(test::source_dir() / cfg, {}, reg);
        const MemoryEstimate m = estimate_memory(c);
        Engine e(c, reg);
        double boundary = 0, soil = 0;
        for (std::size_t i = 0; i < e.particles().size(); ++i)
            (e.particles().kind[i] == Kind::soil ? soil : boundary) += 1;
        INFO(cfg << ": estimate " << m.boundary << " boundary and " << m.soil
                 << " soil particles, the engine " << boundary << " and " << soil);
        CHECK(m.soil == doctest::Approx(soil).epsilon(0.02));
        CHECK(m.boundary >= boundary);
        CHECK(m.boundary <= 3 * boundary);
    }
}
