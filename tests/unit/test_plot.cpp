// Tests for the figures: files are written to a temp dir and read back with libpng (the PNG)
// and with a small PDF text reader over zlib (the PDF beside it), so the checks see what a
// viewer sees, independently of the Cairo that drew them.
#include <doctest/doctest.h>
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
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
        // SEISPH_KEEP=1 keeps the figures, to look at them
        if (!std::getenv("SEISPH_KEEP")) fs::remove_all(path, ec);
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

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream os;
    os << f.rdbuf();
    return os.str();
}

// The plot box: the frame is a 1 px outline of exact black around it, the only long runs of
// black (text is antialiased, ticks are short). Returns the box inside the frame.
struct Frame {
    int x = 0, y = 0, w = 0, h = 0;
};
Frame find_frame(const Png& p) {
    auto longest = [&](int fixed, bool column) {
        int best = 0, run = 0;
        for (int k = 0; k < (column ? p.h : p.w); ++k) {
            const plot::Rgb c = column ? p.at(fixed, k) : p.at(k, fixed);
            run = c == plot::Rgb{0, 0, 0} ? run + 1 : 0;
            best = std::max(best, run);
        }
        return best;
    };
    // the first two such columns and rows (a colour bar's outline comes after the frame)
    int l = -1, r = -1, t = -1, b = -1;
    for (int x = 0; x < p.w && r < 0; ++x)
        if (longest(x, true) > p.h / 4) (l < 0 ? l : r) = x;
    for (int y = 0; y < p.h && b < 0; ++y)
        if (longest(y, false) > p.w / 4) (t < 0 ? t : b) = y;
    REQUIRE(l >= 0);
    REQUIRE(r > l);
    REQUIRE(t >= 0);
    REQUIRE(b > t);
    return {l + 1, t + 1, r - l - 1, b - t - 1};
}

// Inside the plot box only: antialiased text makes every grey, kNanColour's included.
int count_in_box(const Png& p, plot::Rgb c) {
    const Frame b = find_frame(p);
    int n = 0;
    for (int y = b.y; y < b.y + b.h; ++y)
        for (int x = b.x; x < b.x + b.w; ++x) n += p.at(x, y) == c;
    return n;
}

// A PDF as a viewer reads it: the cross-reference table, the objects it points at, their
// streams inflated, and the text of the pages decoded through the fonts' ToUnicode maps.
struct Pdf {
    std::string bytes;
    std::map<int, std::string> objects;  // number -> "N 0 obj ... endobj" text
    bool xref_ok = false;

    explicit Pdf(const std::string& path) : bytes(slurp(path)) {
        const auto sx = bytes.rfind("startxref");
        if (sx == std::string::npos) return;
        const std::size_t xref = std::stoul(bytes.substr(sx + 9));
        if (bytes.compare(xref, 4, "xref") != 0) return;
        std::istringstream is(bytes.substr(xref + 4));
        int first = 0, count = 0;
        is >> first >> count;
        std::vector<std::pair<std::size_t, int>> at;
        for (int k = 0; k < count; ++k) {
            std::size_t off = 0;
            int gen = 0;
            char kind = 0;
            is >> off >> gen >> kind;
            if (kind != 'n') continue;
            const std::string head = std::to_string(first + k) + " 0 obj";
            if (bytes.compare(off, head.size(), head) != 0) return;  // entry points elsewhere
            at.emplace_back(off, first + k);
        }
        std::sort(at.begin(), at.end());
        for (std::size_t k = 0; k < at.size(); ++k) {
            const std::size_t end = k + 1 < at.size() ? at[k + 1].first : xref;
            objects[at[k].second] = bytes.substr(at[k].first, end - at[k].first);
        }
        xref_ok = !objects.empty();
    }

    static std::string inflate_all(const std::string& in) {
        z_stream z{};
        if (inflateInit(&z) != Z_OK) return {};
        z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
        z.avail_in = static_cast<uInt>(in.size());
        std::string out;
        char buf[65536];
        int rc = Z_OK;
        while (rc == Z_OK) {
            z.next_out = reinterpret_cast<Bytef*>(buf);
            z.avail_out = sizeof buf;
            rc = inflate(&z, Z_NO_FLUSH);
            out.append(buf, sizeof buf - z.avail_out);
        }
        inflateEnd(&z);
        return rc == Z_STREAM_END ? out : std::string();
    }

    // An object's stream, inflated when it is FlateDecode'd.
    std::string stream(int num) const {
        const auto it = objects.find(num);
        if (it == objects.end()) return {};
        const std::string& o = it->second;
        const auto s = o.find("stream\n"), e = o.rfind("endstream");
        if (s == std::string::npos || e == std::string::npos || e < s) return {};
        std::string data = o.substr(s + 7, e - s - 7);
        return o.find("/FlateDecode") < s ? inflate_all(data) : data;
    }

    static int ref_after(const std::string& o, const std::string& key) {
        const auto k = o.find(key);
        return k == std::string::npos ? -1 : std::atoi(o.c_str() + k + key.size());
    }

    // Every text run (between positioning operators) of every content stream, decoded.
    std::vector<std::string> text() const {
        // font resource name (/f-0-0) -> code length and code -> UTF-8
        struct Cmap {
            std::size_t bytes = 1;
            std::map<std::string, std::string> map;
        };
        std::map<std::string, Cmap> fonts;
        for (const auto& [num, o] : objects)
            for (std::size_t k = o.find("/f-"); k != std::string::npos; k = o.find("/f-", k + 1)) {
                std::istringstream is(o.substr(k));
                std::string name;
                int ref = 0;
                is >> name >> ref;
                const auto f = objects.find(ref);
                if (f == objects.end() || fonts.count(name)) continue;
                const int tu = ref_after(f->second, "/ToUnicode ");
                if (tu < 0) continue;
                Cmap cm;
                const std::string s = stream(tu);
                if (const auto c = s.find("begincodespacerange"); c != std::string::npos) {
                    const auto a = s.find('<', c), b = s.find('>', a);
                    cm.bytes = (b - a - 1) / 2;
                }
                for (std::size_t b = s.find("beginbfchar"); b != std::string::npos;
                     b = s.find("beginbfchar", b + 1)) {
                    std::istringstream ls(s.substr(b + 11, s.find("endbfchar", b) - b - 11));
                    std::string code, uni;
                    while (ls >> code >> uni) {
                        std::string key = code.substr(1, code.size() - 2);
                        for (auto& ch : key) ch = static_cast<char>(std::tolower(ch));
                        cm.map[key] = utf8(uni);
                    }
                }
                fonts[name] = cm;
            }
        std::vector<std::string> runs;
        for (const auto& [num, o] : objects) {
            if (o.find("/ToUnicode") != std::string::npos) continue;
            const std::string s = stream(num);
            if (s.find(" Tf") == std::string::npos) continue;
            const Cmap* font = nullptr;
            std::string run, prev, prev2;
            auto show = [&](const std::string& codes) {  // raw code bytes of a string operand
                if (!font) return;
                static const char* kHex = "0123456789abcdef";
                for (std::size_t i = 0; i + font->bytes <= codes.size(); i += font->bytes) {
                    std::string key;
                    for (std::size_t k = 0; k < font->bytes; ++k) {
                        const auto c = static_cast<unsigned char>(codes[i + k]);
                        key += kHex[c >> 4];
                        key += kHex[c & 15];
                    }
                    const auto m = font->map.find(key);
                    run += m != font->map.end() ? m->second : "?";
                }
            };
            for (std::size_t i = 0; i < s.size();) {
                const char c = s[i];
                if (std::isspace(static_cast<unsigned char>(c)) || c == '[' || c == ']') {
                    ++i;
                } else if (c == '(') {  // literal string, with its escapes
                    std::string bytes;
                    int depth = 1;
                    for (++i; i < s.size() && depth > 0; ++i) {
                        char d = s[i];
                        if (d == '\\' && i + 1 < s.size()) {
                            d = s[++i];
                            if (d >= '0' && d <= '7') {
                                int v = 0;
                                for (int k = 0; k < 3 && i < s.size() && s[i] >= '0' && s[i] <= '7';
                                     ++k)
                                    v = 8 * v + (s[i++] - '0');
                                --i;
                                d = static_cast<char>(v);
                            } else if (d == 'n') {
                                d = '\n';
                            } else if (d == 'r') {
                                d = '\r';
                            } else if (d == 't') {
                                d = '\t';
                            }
                        } else if (d == '(') {
                            ++depth;
                        } else if (d == ')' && --depth == 0) {
                            break;
                        }
                        bytes += d;
                    }
                    show(bytes);
                } else if (c == '<' && i + 1 < s.size() && s[i + 1] != '<') {  // hex string
                    const auto e = s.find('>', i);
                    std::string bytes;
                    for (std::size_t k = i + 1; k + 1 < e; k += 2)
                        bytes += static_cast<char>(std::stoi(s.substr(k, 2), nullptr, 16));
                    show(bytes);
                    i = e + 1;
                } else {
                    std::size_t e = i + 1;
                    while (e < s.size() && !std::isspace(static_cast<unsigned char>(s[e])) &&
                           std::string("[]()<>/").find(s[e]) == std::string::npos)
                        ++e;
                    const std::string tok = s.substr(i, e - i);
                    i = e;
                    if (tok == "Tf" && fonts.count(prev2)) font = &fonts.at(prev2);
                    if ((tok == "Tm" || tok == "Td" || tok == "TD" || tok == "ET" || tok == "T*") &&
                        !run.empty())
                        runs.push_back(run), run.clear();
                    prev2 = prev;
                    prev = tok;
                }
            }
            if (!run.empty()) runs.push_back(run);
        }
        return runs;
    }

    // "<0041>" (UTF-16BE, surrogate pairs included) as UTF-8.
    static std::string utf8(const std::string& hex_in) {
        const std::string hex = hex_in.substr(1, hex_in.size() - 2);
        std::vector<unsigned> u;
        for (std::size_t i = 0; i + 4 <= hex.size(); i += 4)
            u.push_back(static_cast<unsigned>(std::stoul(hex.substr(i, 4), nullptr, 16)));
        std::string out;
        for (std::size_t i = 0; i < u.size(); ++i) {
            unsigned cp = u[i];
            if (cp >= 0xD800 && cp < 0xDC00 && i + 1 < u.size())
                cp = 0x10000 + ((cp - 0xD800) << 10) + (u[++i] - 0xDC00);
            if (cp < 0x80) {
                out += static_cast<char>(cp);
            } else if (cp < 0x800) {
                out += static_cast<char>(0xC0 | (cp >> 6));
                out += static_cast<char>(0x80 | (cp & 0x3F));
            } else if (cp < 0x10000) {
                out += static_cast<char>(0xE0 | (cp >> 12));
                out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
                out += static_cast<char>(0x80 | (cp & 0x3F));
            } else {
                out += static_cast<char>(0xF0 | (cp >> 18));
                out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
                out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
                out += static_cast<char>(0x80 | (cp & 0x3F));
            }
        }
        return out;
    }

    bool has_text(const std::string& s) const {
        for (const auto& r : text())
            if (r.find(s) != std::string::npos) return true;
        return false;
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

TEST_CASE("vector_path puts the PDF beside the PNG") {
    CHECK(plot::vector_path("/a/b/final_displacement.png") == "/a/b/final_displacement.pdf");
    CHECK(plot::vector_path("sliding_mass_0.2m.png") == "sliding_mass_0.2m.pdf");
    CHECK(plot::vector_path("/a.b/noext") == "/a.b/noext.pdf");
}

TEST_CASE("write errors name the path") {
    const std::string bad = "/nonexistent_dir_seisph/x.png";
    try {
        plot::line_png(bad, {}, {});
        FAIL("expected an exception");
    } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()).find(bad) != std::string::npos);
    }
    plot::LineSpec tiny;
    tiny.width = 0;
    CHECK_THROWS_AS(plot::line_png("/tmp/never.png", {}, tiny), std::invalid_argument);
}

TEST_CASE("line PNG: a line lands where the axes map says") {
    // x spans the data exactly, y with 5 % headroom: the ramp sets y in [0, 10], so the axis is
    // [-0.5, 10.5]. The data ends are the centres of the box's first and last pixels.
    TempDir dir;
    plot::Series ramp{"", {0, 10}, {0, 10}, {31, 119, 180}};
    plot::Series flat{"", {0, 10}, {2.5, 2.5}, {200, 0, 200}};
    plot::Series upright{"", {7.5, 7.5}, {0, 10}, {0, 160, 0}};
    plot::LineSpec spec;
    spec.x_label = "time (s)";
    spec.y_label = "a (m/s²)";
    spec.width = 800;
    spec.height = 600;
    const auto path = dir.file("map.png");
    plot::line_png(path, {ramp, flat, upright}, spec);
    const Png p = read_png(path);
    CHECK(p.w == 800);
    CHECK(p.h == 600);
    const Frame b = find_frame(p);
    CHECK(b.w > 500);
    CHECK(b.h > 400);
    // the horizontal line, in the column at the box's quarter (no other series there)
    const double y_expect = b.y + b.h - 0.5 - (2.5 + 0.5) / 11.0 * (b.h - 1);
    double sum = 0;
    int n = 0;
    for (int y = b.y; y < b.y + b.h; ++y)
        if (p.at(b.x + b.w / 4, y) == flat.colour) sum += y + 0.5, ++n;
    REQUIRE(n >= 1);
    CHECK(n <= 3);  // 2 px wide, antialiased
    CHECK(std::abs(sum / n - y_expect) <= 0.75);
    // the vertical line, in the middle row (the ramp crosses it at x = 5)
    const double x_expect = b.x + 0.5 + 0.75 * (b.w - 1);
    sum = 0, n = 0;
    for (int x = b.x; x < b.x + b.w; ++x)
        if (p.at(x, b.y + b.h / 2) == upright.colour) sum += x + 0.5, ++n;
    REQUIRE(n >= 1);
    CHECK(std::abs(sum / n - x_expect) <= 0.75);
    // the ramp's diagonal passes the box's centre
    int near_centre = 0;
    const int cx = static_cast<int>(b.x + 0.5 * b.w),
              cy = static_cast<int>(b.y + b.h - 0.5 - (5.5 / 11.0) * (b.h - 1));
    for (int y = cy - 3; y <= cy + 3; ++y)
        for (int x = cx - 3; x <= cx + 3; ++x) near_centre += dist(p.at(x, y), ramp.colour) < 30;
    CHECK(near_centre > 3);
}

TEST_CASE("PDF beside the PNG: well formed, page size, fonts embedded, labels as text") {
    TempDir dir;
    plot::Series s{"crest", {0, 1, 2, 3}, {0, -1.5, 2, 0.5}};
    plot::LineSpec spec;
    spec.title = "slope: monitor histories";
    spec.x_label = "time (s)";
    spec.width = 1000;
    spec.height = 700;
    const auto path = dir.file("monitors.png");
    plot::panels_png(path, {{"ax (m/s²)", {s}}, {"V (m³)", {s}}}, spec);
    REQUIRE(fs::exists(dir.file("monitors.pdf")));
    CHECK(!fs::exists(dir.file("monitors.pdf.tmp")));
    const Pdf pdf(dir.file("monitors.pdf"));
    CHECK(pdf.bytes.rfind("%PDF-1.", 0) == 0);
    CHECK(pdf.bytes.find("%%EOF", pdf.bytes.size() - 8) != std::string::npos);
    CHECK(pdf.xref_ok);  // every cross-reference entry points at its object
    // one page of 1000 x 700 px at half a point per pixel
    bool page = false;
    for (const auto& [num, o] : pdf.objects)
        if (o.find("/Type /Page\n") != std::string::npos ||
            o.find("/Type /Page ") != std::string::npos)
            page = o.find("/MediaBox [ 0 0 500 350 ]") != std::string::npos;
    CHECK(page);
    // the packaged font, embedded
    CHECK(pdf.bytes.find("DejaVuSans") != std::string::npos);
    CHECK(pdf.bytes.find("/FontFile") != std::string::npos);
    // title, axis labels (units with superscripts) and legend are text a reader can find
    CHECK(pdf.has_text("slope: monitor histories"));
    CHECK(pdf.has_text("time (s)"));
    CHECK(pdf.has_text("ax (m/s²)"));
    CHECK(pdf.has_text("V (m³)"));
    CHECK(pdf.has_text("crest"));
    CHECK(pdf.has_text("\u22121"));  // the tick label -1, with a typographic minus
    CHECK(!pdf.has_text("no such label"));
    CHECK(pdf.bytes.find("/Subtype /Image") == std::string::npos);  // all vector
    // the same figure gives the same bytes (no time stamp)
    plot::panels_png(dir.file("again.png"), {{"ax (m/s²)", {s}}, {"V (m³)", {s}}}, spec);
    CHECK(slurp(dir.file("again.pdf")) == pdf.bytes);
    CHECK(slurp(dir.file("again.png")) == slurp(path));
}

TEST_CASE("scatter: the colour at a particle is the colour map's at its value") {
    // 100 x 50 lattice at dx = 0.1 coloured by x: particle i's column is at (i + 0.5) / 100 of
    // the field's drawn width, its colour viridis((x_i - x_min) / (x_max - x_min)).
    TempDir dir;
    Lattice l(100, 50, 0.1);
    for (std::size_t k = 0; k < l.x.size(); ++k) l.v[k] = l.x[k];
    plot::ScatterSpec spec;
    spec.field_label = "ux (m)";
    spec.width = 900;
    spec.height = 600;
    spec.marker_size_m = 0.1;
    const auto path = dir.file("field.png");
    plot::scatter_png(path, l.x, l.y, l.v, spec);
    const Png p = read_png(path);
    const Frame b = find_frame(p);
    auto in_field = [](plot::Rgb c) {
        for (int k = 0; k <= 255; ++k)
            if (dist(c, plot::colormap_viridis(k / 255.0)) <= 3) return true;
        return false;
    };
    int c0 = p.w, c1 = -1, r0 = p.h, r1 = -1;
    for (int y = b.y; y < b.y + b.h; ++y)
        for (int x = b.x; x < b.x + b.w; ++x)
            if (in_field(p.at(x, y)))
                c0 = std::min(c0, x), c1 = std::max(c1, x), r0 = std::min(r0, y),
                r1 = std::max(r1, y);
    REQUIRE(c1 > c0);
    const double fw = c1 - c0 + 1, row = 0.5 * (r0 + r1);
    CHECK(fw / (r1 - r0 + 1) == doctest::Approx(2.0).epsilon(0.03));  // equal aspect
    for (int i : {0, 10, 33, 50, 77, 99}) {
        const int x = c0 + static_cast<int>((i + 0.5) / 100 * fw);
        const double t = i / 99.0;
        const plot::Rgb want = plot::colormap_viridis(std::round(t * 255) / 255.0);
        CHECK_MESSAGE(dist(p.at(x, static_cast<int>(row)), want) <= 3, "particle column " << i);
    }
    // the PDF names the labels and the statistics
    const Pdf pdf(dir.file("field.pdf"));
    CHECK(pdf.xref_ok);
    CHECK(pdf.has_text("ux (m)"));
    CHECK(pdf.has_text("x (m)"));
    CHECK(pdf.has_text("max 9.95"));
    CHECK(pdf.bytes.find("/Subtype /Image") == std::string::npos);  // markers are vector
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
    CHECK(count_in_box(p, plot::kNanColour) > 0);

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
    CHECK(count_in_box(img, plot::kNanColour) == 0);
    // Both ends of the colour range are drawn: the binning kept the extreme points.
    CHECK(count_pixels(img, plot::colormap_viridis(0.0)) > 0);
    CHECK(count_pixels(img, plot::colormap_viridis(1.0)) > 0);
    // Beyond 200,000 markers the PDF holds the particle layer as one image, the rest as vector.
    const Pdf pdf(dir.file("big.pdf"));
    CHECK(pdf.xref_ok);
    CHECK(pdf.bytes.find("/Subtype /Image") != std::string::npos);
    CHECK(pdf.has_text("y (m)"));
    CHECK(fs::file_size(dir.file("big.pdf")) < 4'000'000);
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
