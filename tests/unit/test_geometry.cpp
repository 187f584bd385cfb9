#include <doctest/doctest.h>

#include <cmath>

#include "seisph/geometry.hpp"

using namespace seisph;

TEST_CASE("rectangles fill with exactly (L/dx) x (H/dx) particles") {
    const std::vector<Vec> rect = {{0, 0}, {1, 0}, {1, 10}, {0, 10}};
    CHECK(fill_polygon(rect, 0.1).size() == 1000);
    CHECK(fill_polygon(rect, 0.125).size() == 640);
    CHECK(polygon_area(rect) == doctest::Approx(10.0));
}

TEST_CASE("a triangle holds about area / dx^2 particles") {
    const std::vector<Vec> tri = {{0, 0}, {4, 0}, {0, 3}};
    const double dx = 0.05;
    const double n = static_cast<double>(fill_polygon(tri, dx).size());
    CHECK(n == doctest::Approx(6.0 / (dx * dx)).epsilon(0.03));
}

TEST_CASE("a polygon thinner than the lattice holds no particle") {
    const std::vector<Vec> sliver = {{0, 0.01}, {1, 0.01}, {1, 0.02}, {0, 0.02}};
    CHECK(fill_polygon(sliver, 0.1).empty());
}

TEST_CASE("generated slope: outline and area from its dimensions") {
    const double H = 2.0, beta = 40.0 * 3.14159265358979323846 / 180.0, crest = 3.0, toe = 1.5,
                 base = 1.0;
    const auto p = slope_polygon(H, beta, crest, toe, base);
    const double run = H / std::tan(beta);
    // base layer + face triangle + crest block
    const double area = base * (toe + run + crest) + 0.5 * run * H + crest * H;
    CHECK(polygon_area(p) == doctest::Approx(area));
    CHECK(p[2][1] == doctest::Approx(base + H));
    CHECK(p[3][0] == doctest::Approx(toe + run));
    // without a base layer the model starts at the toe of the face
    const auto q = slope_polygon(H, beta, crest, toe, 0.0);
    CHECK(q.size() == 4);
    CHECK(polygon_area(q) == doctest::Approx(0.5 * run * H + crest * H));
    CHECK(fill_polygon(q, 0.05).size() == doctest::Approx(polygon_area(q) / 0.0025).epsilon(0.02));
}
