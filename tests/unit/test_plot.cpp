// Tests for the PNG plotting library: files are written to a temp dir and read back with
// libpng, so the checks see what a viewer would see.
#include <doctest/doctest.h>
#include <png.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "seisph/plot.hpp"

namespace plot = seisph::plot;
namespace fs = std::filesystem;

namespace {

struct Png {
    int w = 0, h = 0;
    std::vector<std::uint8_t> rgb;
    plot::Rgb at(int x, int y) const {
        const auto* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
        return {p[0], p[1], p[2]};
    }
};

Png read_png(const std::string& path) {
    png_image img;
    std::memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path.c_str()))
        throw std::runtime_error("cannot read " + path + ": " + img.message);
    img.format = PNG_FORMAT_RGB;
    Png out;
    out.w = static_cast<int>(img.width);
    out.h = static_cast<int>(img.height);
    out.rgb.resize(PNG_IMAGE_SIZE(img));
    if (!png_image_finish_read(&img, nullptr, out.rgb.data(), 0, nullptr))
        throw std::runtime_error("cannot decode " + path + ": " + img.message);
    return out;
}

bool has_png_signature(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    unsigned char sig[8] = {};
    f.read(reinterpret_cast<char*>(sig), 8);
    return f.gcount() == 8 && png_sig_cmp(sig, 0, 8) == 0;
}

// Per-test scratch directory, removed afterwards.
struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() /
               ("seisph_plot_" +
                std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string file(const std::string& name) const { return (path / name).string(); }
};

int count_pixels(const Png& p, plot::Rgb c) {
    int n = 0;
    for (int y = 0; y < p.h; ++y)
        for (int x = 0; x < p.w; ++x) n += p.at(x, y) == c;
    return n;
}

int dist(plot::Rgb a, plot::Rgb b) {
    return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

// The scatter quantises values to 256 colour levels, so allow one level of difference.
int count_near(const Png& p, plot::Rgb c) {
    int n = 0;
    for (int y = 0; y < p.h; ++y)
        for (int x = 0; x < p.w; ++x) n += dist(p.at(x, y), c) <= 4;
    return n;
}

// Lattice of nx x ny particles at spacing dx, coloured by y.
struct Lattice {
    std::vector<double> x, y, v;
    Lattice(int nx, int ny, double dx) {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                x.push_back((i + 0.5) * dx);
                y.push_back((j + 0.5) * dx);
                v.push_back(y.back());
            }
    }
};

}  // namespace

TEST_CASE("viridis endpoints, clamping and NaN") {
    CHECK(plot::colormap_viridis(0.0) == plot::Rgb{68, 1, 84});
    CHECK(plot::colormap_viridis(1.0) == plot::Rgb{253, 231, 37});
    CHECK(plot::colormap_viridis(-5.0) == plot::colormap_viridis(0.0));
    CHECK(plot::colormap_viridis(7.0) == plot::colormap_viridis(1.0));
    CHECK(plot::colormap_viridis(std::nan("")) == plot::kNanColour);
    CHECK(plot::colormap_viridis(std::numeric_limits<double>::infinity()) ==
          plot::colormap_viridis(1.0));
    // Viridis brightens monotonically: green channel rises from end to end.
    int last = -1;
    for (int i = 0; i <= 100; ++i) {
        const int g = plot::colormap_viridis(i / 100.0).g;
        CHECK(g >= last);
        last = g;
    }
}

TEST_CASE("nice_ticks") {
    CHECK(plot::nice_ticks(0, 10) == std::vector<double>{0, 2, 4, 6, 8, 10});
    CHECK(plot::nice_ticks(10, 0) == std::vector<double>{0, 2, 4, 6, 8, 10});
    const auto t = plot::nice_ticks(-0.37, 1.21, 7);
    REQUIRE(t.size() >= 2);
    CHECK(t.size() <= 7);
    for (double v : t) {
        CHECK(v >= -0.37);
        CHECK(v <= 1.21);
    }
    for (std::size_t i = 1; i < t.size(); ++i)
        CHECK(t[i] - t[0] == doctest::Approx(i * (t[1] - t[0])));
    CHECK(plot::nice_ticks(3, 3) == std::vector<double>{3});
    // +-0.04 with four ticks: not the zero alone (the plate's vx panel showed no scale)
    CHECK(plot::nice_ticks(-0.0405, 0.0398, 4) == std::vector<double>{-0.04, -0.02, 0, 0.02});
    CHECK(plot::nice_ticks(0, std::nan("")).empty());
    CHECK(plot::nice_ticks(0, std::numeric_limits<double>::infinity()).empty());
    // Degenerate spans terminate and stay finite.
    CHECK(plot::nice_ticks(-1e308, 1e308).size() >= 1);
    CHECK(plot::nice_ticks(0, 1e-300).size() >= 2);
    // Exact zero, not 1e-17, so the label reads "0".
    const auto z = plot::nice_ticks(-0.3, 0.3, 7);
    CHECK(std::find(z.begin(), z.end(), 0.0) != z.end());
}

TEST_CASE("log_ticks") {
    const auto t = plot::log_ticks(1e-3, 1);
    REQUIRE(t.size() == 4);
    CHECK(t[0] == doctest::Approx(1e-3));
    CHECK(t[1] == doctest::Approx(1e-2));
    CHECK(t[2] == doctest::Approx(1e-1));
    CHECK(t[3] == doctest::Approx(1));
    // Many decades: thinned, still decades.
    const auto m = plot::log_ticks(1e-12, 1e3, 8);
    CHECK(m.size() <= 8);
    CHECK(m.size() >= 2);
    for (double v : m) CHECK(std::abs(std::log10(v) - std::round(std::log10(v))) < 1e-9);
    // Less than a decade: 1-2-5 values.
    CHECK(plot::log_ticks(2, 30).size() >= 2);
    CHECK(plot::log_ticks(0, 1).empty());
    CHECK(plot::log_ticks(-1, 1).empty());
}

TEST_CASE("format_number is compact") {
    CHECK(plot::format_number(0) == "0");
    CHECK(plot::format_number(0.5) == "0.5");
    CHECK(plot::format_number(10) == "10");
    CHECK(plot::format_number(-2.5) == "-2.5");
    CHECK(plot::format_number(1e-3) == "1e-3");
    CHECK(plot::format_number(2.5e6) == "2.5e6");
    CHECK(plot::format_number(-0.0) == "0");
    CHECK(plot::format_number(std::nan("")) == "nan");
    CHECK(plot::format_number(0.30000000000000004, 0.1) == "0.3");
    CHECK(plot::format_number(1000.0012, 0.0002) == "1000.0012");
    CHECK(plot::format_number(4, 2) == "4");
}

TEST_CASE("Image primitives and text") {
    plot::Image im(40, 20, {255, 255, 255});
    CHECK(im.width() == 40);
    CHECK(im.height() == 20);
    im.set(3, 4, {1, 2, 3});
    CHECK(im.get(3, 4) == plot::Rgb{1, 2, 3});
    im.set(-1, 500, {0, 0, 0});  // clipped, no crash
    CHECK_THROWS_AS(im.get(40, 0), std::out_of_range);
    CHECK_THROWS_AS(plot::Image(0, 10), std::invalid_argument);
    im.fill_rect(-5, -5, 10, 10, {9, 9, 9});
    CHECK(im.get(0, 0) == plot::Rgb{9, 9, 9});
    CHECK(im.get(4, 4) == plot::Rgb{9, 9, 9});
    CHECK(im.get(5, 5) == plot::Rgb{255, 255, 255});
    im.line(0, 15, 39, 15, {0, 0, 0}, 1.0);
    CHECK(im.get(20, 15) == plot::Rgb{0, 0, 0});
    CHECK(im.get(20, 13) == plot::Rgb{255, 255, 255});
    im.line(-1e30, 0, 1e30, 1e30, {0, 0, 0}, 3.0);  // absurd coordinates: clipped quickly
    im.line(0, 0, std::nan(""), 5, {0, 0, 0});
    CHECK(plot::Image::text_width("abc", 2) == (3 * 6 - 1) * 2);
    CHECK(plot::Image::text_width("", 2) == 0);
    // UTF-8 Greek counts as one glyph per code point.
    CHECK(plot::Image::text_width("\xcf\x83", 1) == 5);
    plot::Image t(60, 20);
    t.text(1, 1, "Hi", {0, 0, 0}, 2);
    int ink = 0;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 60; ++x) ink += t.get(x, y) == plot::Rgb{0, 0, 0};
    CHECK(ink > 20);
}

TEST_CASE("write_png reports the path on failure") {
    plot::Image im(4, 4);
    const std::string bad = "/nonexistent_dir_seisph/x.png";
    try {
        im.write_png(bad);
        FAIL("expected an exception");
    } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()).find(bad) != std::string::npos);
    }
}

TEST_CASE("scatter PNG: size, signature, colormap pixels, equal aspect") {
    TempDir dir;
    Lattice l(100, 50, 0.1);
    l.v[123] = std::nan("");
    l.v[124] = std::numeric_limits<double>::infinity();
    l.x[125] = std::nan("");  // dropped point
    std::vector<double> gx, gy;
    for (int i = 0; i < 100; ++i) {
        gx.push_back((i + 0.5) * 0.1);
        gy.push_back(-0.05);
    }
    plot::ScatterSpec spec;
    spec.title = "lattice";
    spec.field_label = "y (m)";
    spec.width = 900;
    spec.height = 600;
    spec.marker_size_m = 0.1;
    const auto path = dir.file("scatter.png");
    plot::scatter_png(path, l.x, l.y, l.v, gx, gy, spec);
    REQUIRE(fs::exists(path));
    CHECK(!fs::exists(path + ".tmp"));
    CHECK(has_png_signature(path));
    const Png p = read_png(path);
    CHECK(p.w == 900);
    CHECK(p.h == 600);
    // Both ends of the colormap appear: the data span [vmin, vmax] exactly.
    CHECK(count_pixels(p, plot::colormap_viridis(0.0)) > 100);
    CHECK(count_pixels(p, plot::colormap_viridis(1.0)) > 100);
    CHECK(count_pixels(p, plot::kNanColour) > 0);

    // Equal aspect: the 10 m x 5 m lattice is drawn twice as wide as tall. Width from the
    // longest run of the top-row colour, height from there down to the end of the field.
    const plot::Rgb top = plot::colormap_viridis(1.0);
    int best = 0, row = 0, start = 0;
    for (int y = 0; y < p.h; ++y)
        for (int x = 0, run = 0; x < p.w; ++x) {
            run = p.at(x, y) == top ? run + 1 : 0;
            if (run > best) best = run, row = y, start = x - run + 1;
        }
    auto in_field = [](plot::Rgb c) {
        for (int k = 0; k <= 50; ++k)
            if (dist(c, plot::colormap_viridis(k / 50.0)) < 12) return true;
        return false;
    };
    int height = 0;
    for (int y = row; y < p.h && in_field(p.at(start + best / 2, y)); ++y) ++height;
    REQUIRE(height > 0);
    CHECK(double(best) / height == doctest::Approx(2.0).epsilon(0.03));
}

TEST_CASE("scatter PNG: degenerate inputs do not crash") {
    TempDir dir;
    plot::ScatterSpec spec;
    spec.width = 400;
    spec.height = 300;
    const std::vector<double> none;
    CHECK_NOTHROW(plot::scatter_png(dir.file("empty.png"), none, none, none, spec));
    CHECK(read_png(dir.file("empty.png")).w == 400);

    Lattice l(10, 10, 1.0);
    std::vector<double> same(l.v.size(), 3.0);
    CHECK_NOTHROW(plot::scatter_png(dir.file("const.png"), l.x, l.y, same, spec));
    CHECK(count_near(read_png(dir.file("const.png")), plot::colormap_viridis(0.5)) > 100);

    std::vector<double> nan(l.v.size(), std::nan(""));
    CHECK_NOTHROW(plot::scatter_png(dir.file("nan.png"), l.x, l.y, nan, spec));
    CHECK(count_pixels(read_png(dir.file("nan.png")), plot::kNanColour) > 100);

    const std::vector<double> one{1.0};
    CHECK_NOTHROW(plot::scatter_png(dir.file("one.png"), one, one, one, spec));
    // Mismatched lengths use the common prefix rather than reading out of bounds.
    CHECK_NOTHROW(plot::scatter_png(dir.file("short.png"), l.x, one, l.v, spec));

    spec.vmin = 10;  // explicit bounds, reversed
    spec.vmax = 0;
    CHECK_NOTHROW(plot::scatter_png(dir.file("bounds.png"), l.x, l.y, l.v, spec));
    CHECK_THROWS_AS(plot::scatter_png(dir.file("no/such/dir.png"), l.x, l.y, l.v, spec),
                    std::runtime_error);
}

// Speed is the bench's business, not a test's: this only checks that 10^6 points render (every
// cell of the 1000 x 1000 lattice is drawn, so no point is lost to the binning).
TEST_CASE("scatter PNG: 10^6 points render") {
    TempDir dir;
    const int n = 1000000;
    std::vector<double> x(n), y(n), v(n);
    for (int i = 0; i < n; ++i) {
        x[i] = (i % 1000) * 0.01;
        y[i] = (i / 1000) * 0.01;
        v[i] = std::sin(x[i]) * y[i];
    }
    plot::ScatterSpec spec;
    plot::scatter_png(dir.file("big.png"), x, y, v, spec);
    const Png img = read_png(dir.file("big.png"));
    CHECK(img.w == spec.width);
    CHECK(count_pixels(img, plot::kNanColour) == 0);
    // Both ends of the colour range are drawn: the binning kept the extreme points.
    CHECK(count_pixels(img, plot::colormap_viridis(0.0)) > 0);
    CHECK(count_pixels(img, plot::colormap_viridis(1.0)) > 0);
}

TEST_CASE("line PNG: series colours and legend") {
    TempDir dir;
    std::vector<plot::Series> ss(3);
    for (int i = 0; i <= 200; ++i) {
        const double t = i * 0.05;
        ss[0].x.push_back(t);
        ss[0].y.push_back(std::sin(t));
        ss[1].x.push_back(t);
        ss[1].y.push_back(i == 50 ? std::nan("") : std::cos(t));  // gap, not a crash
        ss[2].x.push_back(t);
        ss[2].y.push_back(0.1 * t - 0.5);
    }
    ss[0].label = "sin";
    ss[1].label = "cos";
    ss[2].label = "ramp";
    ss[2].colour = {200, 0, 200};
    ss[2].markers = true;
    plot::LineSpec spec;
    spec.title = "time histories";
    spec.x_label = "t (s)";
    spec.y_label = "u (mm)";
    spec.width = 800;
    spec.height = 500;
    const auto path = dir.file("lines.png");
    plot::line_png(path, ss, spec);
    CHECK(has_png_signature(path));
    const Png p = read_png(path);
    CHECK(p.w == 800);
    CHECK(p.h == 500);
    CHECK(count_pixels(p, plot::palette(0)) > 50);  // default palette for colour {0,0,0}
    CHECK(count_pixels(p, plot::palette(1)) > 50);
    CHECK(count_pixels(p, {200, 0, 200}) > 50);
    CHECK(plot::palette(0) != plot::palette(1));
}

TEST_CASE("line and panel PNGs: log axes and degenerate data") {
    TempDir dir;
    plot::LineSpec spec;
    spec.width = 600;
    spec.height = 400;
    CHECK_NOTHROW(plot::line_png(dir.file("empty.png"), {}, spec));

    plot::Series err;
    err.label = "error";
    for (int i = 0; i <= 30; ++i) {
        err.x.push_back(std::pow(10.0, -3 + 0.1 * i));
        err.y.push_back(1e-4 * std::pow(err.x.back(), 0.5));
    }
    err.x.push_back(0.0);  // not drawable on a log axis: skipped
    err.y.push_back(-1.0);
    spec.log_x = spec.log_y = true;
    CHECK_NOTHROW(plot::line_png(dir.file("loglog.png"), {err}, spec));
    CHECK(count_pixels(read_png(dir.file("loglog.png")), plot::palette(0)) > 30);

    plot::Series flat{"flat", {0, 1, 2}, {5, 5, 5}};
    plot::Series single{"one", {1}, {2}};
    spec.log_x = spec.log_y = false;
    spec.height = 700;
    const std::vector<std::pair<std::string, std::vector<plot::Series>>> panels{
        {"u (mm)", {flat}}, {"p (kPa)", {single}}, {"empty", {}}};
    const auto path = dir.file("panels.png");
    CHECK_NOTHROW(plot::panels_png(path, panels, spec));
    CHECK(read_png(path).h == 700);
    CHECK_NOTHROW(plot::panels_png(dir.file("nopanels.png"), {}, spec));
}

TEST_CASE("line PNG: an error bar is drawn in the series colour across y +- err") {
    TempDir dir;
    // Two points at y = 1 joined by a line, with no legend: a bar of +-4 around the second (the
    // y axis then spans [-3, 5] plus 5 %) fills about 8 / 8.8 of the box height in the series
    // colour in that point's column, where the bare series has a few pixels only.
    plot::Series a;
    a.x = {0.0, 1.0};
    a.y = {1.0, 1.0};
    a.colour = {200, 0, 200};
    a.markers = false;
    plot::LineSpec spec;
    spec.width = 400;
    spec.height = 400;
    auto column_count = [](const Png& p, plot::Rgb c) {  // the most pixels of c in a column
        int best = 0;
        for (int x = 0; x < p.w; ++x) {
            int n = 0;
            for (int y = 0; y < p.h; ++y) {
                const unsigned char* px = &p.rgb[3 * (static_cast<std::size_t>(y) * p.w + x)];
                n += px[0] == c.r && px[1] == c.g && px[2] == c.b;
            }
            best = std::max(best, n);
        }
        return best;
    };
    const auto bare = dir.file("bare.png");
    plot::line_png(bare, {a}, spec);
    a.err = {NAN, 4.0};
    const auto bars = dir.file("bars.png");
    plot::line_png(bars, {a}, spec);
    const int nb = column_count(read_png(bare), a.colour);
    const int nw = column_count(read_png(bars), a.colour);
    CHECK(nb < 20);
    CHECK(nw > 200);  // the box is about 300 px high here: the bar spans most of it
}
