// Figures: tick logic, number formatting and the layout of the three figure types, drawn with
// Cairo (antialiased lines, DejaVu Sans text through Cairo's toy font API).
//
// A figure is drawn once into a recording surface and replayed twice: onto an image surface
// written as the PNG, and onto a PDF page written beside it (same name, .pdf). Layout is in
// pixels of the PNG; the PDF page is the same picture at kPointsPerPixel points per pixel.
#include "seisph/plot.hpp"

#include <cairo-pdf.h>
#include <cairo.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <stdexcept>

namespace seisph::plot {
namespace {

// clang-format off

// matplotlib's viridis (CC0, van der Walt & Smith), 256 levels quantised to 8 bits.
constexpr std::uint8_t kViridis[256 * 3] = {
    68,1,84, 68,2,86, 69,4,87, 69,5,89, 70,7,90, 70,8,92, 70,10,93, 70,11,94,
    71,13,96, 71,14,97, 71,16,99, 71,17,100, 71,19,101, 72,20,103, 72,22,104, 72,23,105,
    72,24,106, 72,26,108, 72,27,109, 72,28,110, 72,29,111, 72,31,112, 72,32,113, 72,33,115,
    72,35,116, 72,36,117, 72,37,118, 72,38,119, 72,40,120, 72,41,121, 71,42,122, 71,44,122,
    71,45,123, 71,46,124, 71,47,125, 70,48,126, 70,50,126, 70,51,127, 70,52,128, 69,53,129,
    69,55,129, 69,56,130, 68,57,131, 68,58,131, 68,59,132, 67,61,132, 67,62,133, 66,63,133,
    66,64,134, 66,65,134, 65,66,135, 65,68,135, 64,69,136, 64,70,136, 63,71,136, 63,72,137,
    62,73,137, 62,74,137, 62,76,138, 61,77,138, 61,78,138, 60,79,138, 60,80,139, 59,81,139,
    59,82,139, 58,83,139, 58,84,140, 57,85,140, 57,86,140, 56,88,140, 56,89,140, 55,90,140,
    55,91,141, 54,92,141, 54,93,141, 53,94,141, 53,95,141, 52,96,141, 52,97,141, 51,98,141,
    51,99,141, 50,100,142, 50,101,142, 49,102,142, 49,103,142, 49,104,142, 48,105,142, 48,106,142,
    47,107,142, 47,108,142, 46,109,142, 46,110,142, 46,111,142, 45,112,142, 45,113,142, 44,113,142,
    44,114,142, 44,115,142, 43,116,142, 43,117,142, 42,118,142, 42,119,142, 42,120,142, 41,121,142,
    41,122,142, 41,123,142, 40,124,142, 40,125,142, 39,126,142, 39,127,142, 39,128,142, 38,129,142,
    38,130,142, 38,130,142, 37,131,142, 37,132,142, 37,133,142, 36,134,142, 36,135,142, 35,136,142,
    35,137,142, 35,138,141, 34,139,141, 34,140,141, 34,141,141, 33,142,141, 33,143,141, 33,144,141,
    33,145,140, 32,146,140, 32,146,140, 32,147,140, 31,148,140, 31,149,139, 31,150,139, 31,151,139,
    31,152,139, 31,153,138, 31,154,138, 30,155,138, 30,156,137, 30,157,137, 31,158,137, 31,159,136,
    31,160,136, 31,161,136, 31,161,135, 31,162,135, 32,163,134, 32,164,134, 33,165,133, 33,166,133,
    34,167,133, 34,168,132, 35,169,131, 36,170,131, 37,171,130, 37,172,130, 38,173,129, 39,173,129,
    40,174,128, 41,175,127, 42,176,127, 44,177,126, 45,178,125, 46,179,124, 47,180,124, 49,181,123,
    50,182,122, 52,182,121, 53,183,121, 55,184,120, 56,185,119, 58,186,118, 59,187,117, 61,188,116,
    63,188,115, 64,189,114, 66,190,113, 68,191,112, 70,192,111, 72,193,110, 74,193,109, 76,194,108,
    78,195,107, 80,196,106, 82,197,105, 84,197,104, 86,198,103, 88,199,101, 90,200,100, 92,200,99,
    94,201,98, 96,202,96, 99,203,95, 101,203,94, 103,204,92, 105,205,91, 108,205,90, 110,206,88,
    112,207,87, 115,208,86, 117,208,84, 119,209,83, 122,209,81, 124,210,80, 127,211,78, 129,211,77,
    132,212,75, 134,213,73, 137,213,72, 139,214,70, 142,214,69, 144,215,67, 147,215,65, 149,216,64,
    152,216,62, 155,217,60, 157,217,59, 160,218,57, 162,218,55, 165,219,54, 168,219,52, 170,220,50,
    173,220,48, 176,221,47, 178,221,45, 181,222,43, 184,222,41, 186,222,40, 189,223,38, 192,223,37,
    194,223,35, 197,224,33, 200,224,32, 202,225,31, 205,225,29, 208,225,28, 210,226,27, 213,226,26,
    216,226,25, 218,227,25, 221,227,24, 223,227,24, 226,228,24, 229,228,25, 231,228,25, 234,229,26,
    236,229,27, 239,229,28, 241,229,29, 244,230,30, 246,230,32, 248,230,33, 251,231,35, 253,231,37,
};

// clang-format on

// Labels often come from user input files: malformed UTF-8 (which would put Cairo's context in
// an error state and end the drawing) and control characters become '?', since a picture with a
// '?' beats no picture.
std::string clean_utf8(const std::string& s) {
    std::string out;
    const std::size_t n = s.size();
    for (std::size_t i = 0; i < n;) {
        const auto c = static_cast<unsigned char>(s[i]);
        const std::size_t len = c < 0x80         ? 1
                                : (c >> 5) == 6  ? 2
                                : (c >> 4) == 14 ? 3
                                : (c >> 3) == 30 ? 4
                                                 : 0;
        char32_t cp = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
        bool ok = len > 0 && i + len <= n;
        for (std::size_t k = 1; ok && k < len; ++k) {
            const auto d = static_cast<unsigned char>(s[i + k]);
            ok = (d >> 6) == 2;
            cp = (cp << 6) | (d & 0x3F);
        }
        static constexpr char32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
        ok = ok && cp >= kMin[len] && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF) &&
             cp >= 0x20 && cp != 0x7F;
        if (ok)
            out.append(s, i, len);
        else
            out += '?';
        i += ok ? len : 1;
    }
    return out;
}

}  // namespace

Rgb colormap_viridis(double t) {
    if (std::isnan(t)) return kNanColour;
    const double f = std::clamp(t, 0.0, 1.0) * 255.0;
    const int i = std::min(static_cast<int>(f), 254);
    const double w = f - i;
    auto mix = [&](int ch) {
        const double a = kViridis[3 * i + ch], b = kViridis[3 * (i + 1) + ch];
        return static_cast<std::uint8_t>(std::lround(a + w * (b - a)));
    };
    return {mix(0), mix(1), mix(2)};
}

Rgb palette(std::size_t i) {
    static constexpr Rgb kTab10[] = {
        {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
        {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
    return kTab10[i % std::size(kTab10)];
}

// ---------------------------------------------------------------------------------------------
// Ticks and number formatting

std::vector<double> nice_ticks(double lo, double hi, int max_ticks) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
    if (lo > hi) std::swap(lo, hi);
    if (lo == hi) return {lo};
    max_ticks = std::max(max_ticks, 2);
    const double raw = (hi - lo) / (max_ticks - 1);
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    // Spans that overflow or underflow double have no nice decomposition.
    if (!std::isfinite(raw) || !(mag > 0) || !std::isfinite(mag)) return {lo, hi};
    // Tolerance so that ticks at the exact ends survive rounding of lo/step.
    constexpr double kEps = 1e-9;
    double step = mag, prev_step = 0.0;
    for (int k = 0; k < 64; ++k) {
        static constexpr double kMult[] = {1.0, 2.0, 5.0};
        step = kMult[k % 3] * mag * std::pow(10.0, k / 3);
        const double n = std::floor(hi / step + kEps) - std::ceil(lo / step - kEps) + 1;
        if (n <= max_ticks) {
            // A step jump can overshoot to one tick or none on awkward ranges (+-0.04 with
            // four ticks: 0.02 gives five, 0.05 only the zero), which shows no scale; one tick
            // too many is the better failure.
            if (n < 2 && prev_step > 0) step = prev_step;
            break;
        }
        prev_step = step;
    }
    std::vector<double> out;
    const auto k0 = static_cast<long long>(std::ceil(lo / step - kEps));
    const auto k1 = static_cast<long long>(std::floor(hi / step + kEps));
    for (long long k = k0; k <= k1; ++k)
        out.push_back(k == 0 ? 0.0 : static_cast<double>(k) * step);
    return out;
}

std::vector<double> log_ticks(double lo, double hi, int max_ticks) {
    if (!std::isfinite(lo) || !std::isfinite(hi) || lo <= 0 || hi <= 0) return {};
    if (lo > hi) std::swap(lo, hi);
    if (lo == hi) return {lo};
    max_ticks = std::max(max_ticks, 2);
    constexpr double kEps = 1e-9;
    const double la = std::log10(lo), lb = std::log10(hi);
    const int e0 = static_cast<int>(std::ceil(la - kEps)),
              e1 = static_cast<int>(std::floor(lb + kEps));
    std::vector<double> out;
    if (e1 - e0 + 1 >= 2) {
        int k = 1;
        while ((e1 - e0) / k + 1 > max_ticks) ++k;
        // Aligning to multiples of k gives 1e-6, 1e-3, 1 rather than 1e-5, 1e-2, 10.
        int first = static_cast<int>(std::ceil(static_cast<double>(e0) / k)) * k;
        if (first + k > e1) first = e0;
        for (int e = first; e <= e1; e += k) out.push_back(std::pow(10.0, e));
        return out;
    }
    for (int e = static_cast<int>(std::floor(la)); e <= static_cast<int>(std::ceil(lb)); ++e)
        for (double m : {1.0, 2.0, 5.0}) {
            const double v = m * std::pow(10.0, e);
            if (v >= lo * (1 - kEps) && v <= hi * (1 + kEps)) out.push_back(v);
        }
    if (out.size() >= 2 && static_cast<int>(out.size()) <= max_ticks) return out;
    return nice_ticks(lo, hi, max_ticks);
}

namespace {

std::string strip_zeros(std::string s) {
    if (s.find('.') != std::string::npos && s.find('e') == std::string::npos) {
        while (s.back() == '0') s.pop_back();
        if (s.back() == '.') s.pop_back();
    }
    if (s == "-0") s = "0";
    return s;
}

constexpr int kMaxDecimals = 15;

// Fewest decimals that represent multiples of step exactly (step 0.25 -> 2, 5 -> 0);
// more than kMaxDecimals when fixed notation cannot show the step at all.
int decimals_for(double step) {
    for (int d = 0; d <= kMaxDecimals; ++d) {
        const double s = step * std::pow(10.0, d), r = std::round(s);
        if (r >= 1 && std::abs(s - r) <= 1e-6 * s) return d;
    }
    return kMaxDecimals + 1;
}

std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return strip_zeros(buf);
}

// v / 10^e without 10^e underflowing to zero for subnormal v.
double scale_down(double v, int e) {
    return e < -300 ? (v * 1e300) / std::pow(10.0, e + 300) : v / std::pow(10.0, e);
}

std::string scientific(double v, double step) {
    if (v == 0) return "0";
    int e = static_cast<int>(std::floor(std::log10(std::abs(v))));
    for (int attempt = 0; attempt < 2; ++attempt) {
        const double m = scale_down(v, e);
        const int d = step > 0 ? decimals_for(scale_down(step, e)) : 3;
        const std::string ms = fixed(m, std::min(d, 12));
        if (std::abs(std::stod(ms)) >= 10.0) {  // 9.9996 rounded up to 10
            ++e;
            continue;
        }
        return ms + "e" + std::to_string(e);
    }
    return fixed(v, 3);
}

std::string special(double v) {
    return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

// One style for a whole axis, since mixing "0.01" and "5e-3" reads badly. Scientific only
// when it is clearly shorter: "-150000" and "100140" read better than "-1.5e5", "1.0014e5".
std::vector<std::string> format_ticks(const std::vector<double>& ticks, double step) {
    std::vector<std::string> fx, sc;
    if (!(step > 0) || !std::isfinite(step)) {  // no usable spacing: each value on its own
        for (double t : ticks) fx.push_back(format_number(t));
        return fx;
    }
    const int dec = decimals_for(step);
    std::size_t fx_len = dec > kMaxDecimals ? std::string::npos : 0, sc_len = 0;
    for (double t : ticks) {
        if (!std::isfinite(t)) {
            fx.push_back(special(t));
            sc.push_back(special(t));
        } else if (std::abs(t) < 1e-9 * step) {
            fx.push_back("0");
            sc.push_back("0");
        } else {
            fx.push_back(fixed(t, std::min(dec, kMaxDecimals)));
            sc.push_back(scientific(t, step));
        }
        if (fx_len != std::string::npos) fx_len = std::max(fx_len, fx.back().size());
        sc_len = std::max(sc_len, sc.back().size());
    }
    return sc_len + 2 <= fx_len ? sc : fx;
}

}  // namespace

std::string format_number(double v, double step) {
    if (!std::isfinite(v)) return special(v);
    if (step > 0) return format_ticks({v}, step).front();
    if (v == 0) return "0";
    const double a = std::abs(v);
    if (a >= 1e6 || a < 1e-2) return scientific(v, 0);
    return fixed(v, std::max(0, 3 - static_cast<int>(std::floor(std::log10(a)))));
}

std::string vector_path(const std::string& png_path) {
    const auto dot = png_path.find_last_of('.'), slash = png_path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
        return png_path + ".pdf";
    return png_path.substr(0, dot) + ".pdf";
}

// ---------------------------------------------------------------------------------------------
// The canvas: a recording surface, text in DejaVu Sans, and the two writers

namespace {

constexpr const char* kFontFace = "DejaVu Sans";
// 1200 px = 600 pt (8.3 in): an 18 px label is 9 pt on the PDF page.
constexpr double kPointsPerPixel = 0.5;

constexpr Rgb kInk{0, 0, 0};
constexpr Rgb kGrid{226, 226, 226};
constexpr Rgb kFaint{110, 110, 110};
constexpr Rgb kGreyPoint{190, 190, 190};
constexpr double kTitle = 22;  // font sizes in pixels
constexpr double kLabel = 18;
constexpr double kTick = 16;
constexpr double kSmall = 14;
constexpr int kPad = 14;  // outer margin
constexpr int kTickLen = 6;
constexpr int kGap = 5;
constexpr int kSwatchPx = 30;  // legend line sample length
constexpr double kInf = std::numeric_limits<double>::infinity();
// Coordinates beyond this count as non-finite: spans of them would overflow the layout
// arithmetic, and no physical length or time history gets there.
constexpr double kHuge = 1e150;

void set_colour(cairo_t* cr, Rgb c) {
    cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0);
}

void write_error(const char* what, const std::string& path, const std::string& why) {
    throw std::runtime_error(std::string("plot: cannot write ") + what + " '" + path + "': " + why);
}

// Temporary name, then rename: a viewer never sees half a file.
void commit(const char* what, const std::string& tmp, const std::string& path) {
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(tmp.c_str());
        write_error(what, path, why);
    }
}

class Canvas {
  public:
    Canvas(int w, int h) : w_(w), h_(h) {
        if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
            throw std::invalid_argument("plot: bad figure size " + std::to_string(w) + "x" +
                                        std::to_string(h));
        const cairo_rectangle_t extents{0, 0, static_cast<double>(w), static_cast<double>(h)};
        rec_ = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, &extents);
        cr_ = cairo_create(rec_);
        cairo_select_font_face(cr_, kFontFace, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    }
    ~Canvas() {
        cairo_destroy(cr_);
        cairo_surface_destroy(rec_);
    }
    Canvas(const Canvas&) = delete;
    Canvas& operator=(const Canvas&) = delete;

    cairo_t* cr() const { return cr_; }
    // Drawn on the white page under everything else, once per output: `vector` is true for the
    // PDF (a scatter's particles are pixel-snapped in the PNG, overlapped in the PDF).
    std::function<void(cairo_t*, bool vector)> under;
    int width() const { return w_; }
    int height() const { return h_; }

    double tw(const std::string& s, double size = kLabel) const {
        cairo_set_font_size(cr_, size);
        cairo_text_extents_t e;
        cairo_text_extents(cr_, clean_utf8(s).c_str(), &e);
        return e.x_advance;
    }
    double ascent(double size = kLabel) const {
        cairo_set_font_size(cr_, size);
        cairo_font_extents_t e;
        cairo_font_extents(cr_, &e);
        return e.ascent;
    }
    // Height of a line of text (ascent + descent).
    double th(double size = kLabel) const {
        cairo_set_font_size(cr_, size);
        cairo_font_extents_t e;
        cairo_font_extents(cr_, &e);
        return e.ascent + e.descent;
    }

    // Text with its box's top at `top`; x is its left edge, centre or right edge (align -1, 0,
    // 1). Vertical text reads bottom to top (a y-axis label): x is then the box's left edge and
    // `top` the centre of the text along the axis.
    void text(double x, double top, const std::string& s, Rgb c, double size = kLabel,
              int align = -1, bool vertical = false) const {
        const std::string t = clean_utf8(s);
        const double w = tw(t, size), a = ascent(size);
        set_colour(cr_, c);
        cairo_save(cr_);
        if (vertical) {
            cairo_move_to(cr_, x + a, top + w / 2);
            cairo_rotate(cr_, -M_PI / 2);
        } else {
            cairo_move_to(cr_, x - (align + 1) * w / 2, top + a);
        }
        cairo_show_text(cr_, t.c_str());
        cairo_restore(cr_);
        cairo_new_path(cr_);
    }

    // Shrinks the size down to 3/4, then truncates with an ellipsis: text never runs off.
    std::string fit(const std::string& s_in, double max_w, double& size) const {
        const std::string s = clean_utf8(s_in);
        const double lo = 0.75 * size;
        while (size > lo && tw(s, size) > max_w) size = std::max(lo, size - 1);
        if (tw(s, size) <= max_w) return s;
        std::vector<std::size_t> starts;
        for (std::size_t i = 0; i < s.size(); ++i)
            if ((static_cast<unsigned char>(s[i]) >> 6) != 2) starts.push_back(i);
        for (std::size_t n = starts.size(); n-- > 0;) {
            std::string t = s.substr(0, starts[n]) + "\u2026";
            if (tw(t, size) <= max_w) return t;
        }
        return "";
    }

    // A crisp 1 px line along a pixel row or column (pixel coordinates of its first pixel).
    void hline(int x, int y, int len, Rgb c) const {
        set_colour(cr_, c);
        cairo_set_line_width(cr_, 1.0);
        cairo_move_to(cr_, x, y + 0.5);
        cairo_line_to(cr_, x + len, y + 0.5);
        cairo_stroke(cr_);
    }
    void vline(int x, int y, int len, Rgb c) const {
        set_colour(cr_, c);
        cairo_set_line_width(cr_, 1.0);
        cairo_move_to(cr_, x + 0.5, y);
        cairo_line_to(cr_, x + 0.5, y + len);
        cairo_stroke(cr_);
    }
    // 1 px outline of the pixels [x, x+w) x [y, y+h); fill first when fill is given.
    void rect(int x, int y, int w, int h, Rgb c, const Rgb* fill = nullptr) const {
        if (w <= 0 || h <= 0) return;
        if (fill) {
            set_colour(cr_, *fill);
            cairo_rectangle(cr_, x, y, w, h);
            cairo_fill(cr_);
        }
        set_colour(cr_, c);
        cairo_set_line_width(cr_, 1.0);
        cairo_rectangle(cr_, x + 0.5, y + 0.5, w - 1, h - 1);
        cairo_stroke(cr_);
    }

    // The PNG at `path` and the PDF at vector_path(path); `title` goes into the PDF's metadata.
    void write(const std::string& path, const std::string& title) const {
        {
            cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w_, h_);
            cairo_t* c = cairo_create(img);
            replay(c, false);
            cairo_destroy(c);
            cairo_surface_flush(img);
            const std::string tmp = path + ".tmp";
            cairo_status_t st = cairo_surface_status(img);
            if (st == CAIRO_STATUS_SUCCESS) st = cairo_surface_write_to_png(img, tmp.c_str());
            cairo_surface_destroy(img);
            if (st != CAIRO_STATUS_SUCCESS) {
                std::remove(tmp.c_str());
                write_error("PNG", path, cairo_status_to_string(st));
            }
            commit("PNG", tmp, path);
        }
        const std::string pdf = vector_path(path), tmp = pdf + ".tmp";
        cairo_surface_t* doc =
            cairo_pdf_surface_create(tmp.c_str(), w_ * kPointsPerPixel, h_ * kPointsPerPixel);
        // Fixed creation date: the same figure gives the same bytes.
        cairo_pdf_surface_set_metadata(doc, CAIRO_PDF_METADATA_CREATE_DATE, "2000-01-01T00:00:00Z");
        cairo_pdf_surface_set_metadata(doc, CAIRO_PDF_METADATA_CREATOR, "seisph");
        if (!title.empty())
            cairo_pdf_surface_set_metadata(doc, CAIRO_PDF_METADATA_TITLE,
                                           clean_utf8(title).c_str());
        cairo_t* c = cairo_create(doc);
        cairo_scale(c, kPointsPerPixel, kPointsPerPixel);
        replay(c, true);
        cairo_destroy(c);
        cairo_surface_finish(doc);
        const cairo_status_t st = cairo_surface_status(doc);
        cairo_surface_destroy(doc);
        if (st != CAIRO_STATUS_SUCCESS) {
            std::remove(tmp.c_str());
            write_error("PDF", pdf, cairo_status_to_string(st));
        }
        commit("PDF", tmp, pdf);
    }

  private:
    void replay(cairo_t* c, bool vector) const {
        set_colour(c, {255, 255, 255});
        cairo_paint(c);
        if (under) {
            cairo_save(c);
            under(c, vector);
            cairo_restore(c);
        }
        cairo_set_source_surface(c, rec_, 0, 0);
        cairo_paint(c);
    }

    int w_, h_;
    cairo_surface_t* rec_ = nullptr;
    cairo_t* cr_ = nullptr;
};

// ---------------------------------------------------------------------------------------------
// Figure building blocks

struct Box {
    int x = 0, y = 0, w = 1, h = 1;
};

struct Range {
    double lo = kInf, hi = -kInf;
    void add(double v) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    bool empty() const { return !(lo <= hi); }
};

struct Axis {
    double lo = 0, hi = 1;
    bool log = false;
    double a = 0, b = 1;  // lo, hi in plotting space (log10 for log axes)
    Axis() = default;
    Axis(double l, double h, bool lg)
        : lo(l), hi(h), log(lg), a(lg ? std::log10(l) : l), b(lg ? std::log10(h) : h) {}
    double frac(double v) const { return ((log ? std::log10(v) : v) - a) / (b - a); }
};

// Pads the data range so curves do not sit on the frame; degenerate ranges get a sane width.
Axis make_axis(const Range& r, bool log, double pad) {
    if (log) {
        if (r.empty()) return {1, 10, true};
        double a = std::log10(r.lo), b = std::log10(r.hi);
        const double p = a == b ? 0.5 : pad * (b - a);
        return {std::pow(10.0, a - p), std::pow(10.0, b + p), true};
    }
    if (r.empty()) return {0, 1, false};
    double p = pad * (r.hi - r.lo);
    if (r.lo == r.hi) p = r.lo != 0 ? 0.1 * std::abs(r.lo) : 1.0;
    if (!std::isfinite(r.hi - r.lo + 2 * p)) p = 0;  // spans near DBL_MAX
    return {r.lo - p, r.hi + p, false};
}

// "1e-6" as 10⁻⁶ (a log axis's decades).
std::string power_of_ten(int e) {
    static const char* kSup[] = {"\u2070", "\u00b9", "\u00b2", "\u00b3", "\u2074",
                                 "\u2075", "\u2076", "\u2077", "\u2078", "\u2079"};
    std::string s = "10";
    if (e < 0) s += "\u207b";
    for (char d : std::to_string(std::abs(e))) s += kSup[d - '0'];
    return s;
}

struct Ticks {
    std::vector<double> major, minor;
    std::vector<std::string> labels;
    double max_w = 0;
};

Ticks make_ticks(const Canvas& cv, const Axis& ax, int max_ticks) {
    Ticks t;
    if (ax.log) {
        t.major = log_ticks(ax.lo, ax.hi, max_ticks);
        bool decades = t.major.size() >= 2;
        for (std::size_t i = 0; decades && i < t.major.size(); ++i) {
            const double e = std::log10(t.major[i]);
            decades = std::abs(e - std::round(e)) < 1e-9 &&
                      (i == 0 || std::abs(t.major[i] / t.major[i - 1] - 10.0) < 1e-6);
        }
        if (decades)
            for (int e = static_cast<int>(std::floor(ax.a)); e <= static_cast<int>(std::ceil(ax.b));
                 ++e)
                for (int m = 2; m <= 9; ++m) {
                    const double v = m * std::pow(10.0, e);
                    if (v >= ax.lo && v <= ax.hi) t.minor.push_back(v);
                }
        if (decades) {
            for (double v : t.major) {
                const int e = static_cast<int>(std::lround(std::log10(v)));
                t.labels.push_back(e >= -2 && e <= 3 ? format_number(v) : power_of_ten(e));
            }
        } else if (t.major.size() < 2) {
            for (double v : t.major) t.labels.push_back(format_number(v));
        } else {
            double step = kInf;
            for (std::size_t i = 1; i < t.major.size(); ++i)
                step = std::min(step, t.major[i] - t.major[i - 1]);
            t.labels = format_ticks(t.major, step);
        }
    } else {
        t.major = nice_ticks(ax.lo, ax.hi, max_ticks);
        const double step = t.major.size() >= 2 ? t.major[1] - t.major[0] : ax.hi - ax.lo;
        t.labels = format_ticks(t.major, step);
    }
    for (auto& l : t.labels) {
        // A typographic minus, as in print.
        if (!l.empty() && l[0] == '-') l = "\u2212" + l.substr(1);
        t.max_w = std::max(t.max_w, cv.tw(l, kTick));
    }
    return t;
}

// As many ticks as the axis length allows without labels touching.
Ticks fit_ticks(const Canvas& cv, const Axis& ax, int len, bool horizontal) {
    const int per = horizontal ? 90 : 55;
    for (int n = std::clamp(len / per, 2, horizontal ? 12 : 10);; --n) {
        Ticks t = make_ticks(cv, ax, n);
        double gap = kInf;
        for (std::size_t i = 1; i < t.major.size(); ++i)
            gap = std::min(gap, std::abs(ax.frac(t.major[i]) - ax.frac(t.major[i - 1])) * len);
        const double need = horizontal ? t.max_w + 16 : cv.th(kTick) + 10;
        if (gap >= need) return t;
        if (n <= 2) {
            // Too short even for two labels: keep the tick nearest the middle.
            if (t.major.size() > 1) {
                std::size_t best = 0;
                for (std::size_t i = 1; i < t.major.size(); ++i)
                    if (std::abs(ax.frac(t.major[i]) - 0.5) <
                        std::abs(ax.frac(t.major[best]) - 0.5))
                        best = i;
                t.major = {t.major[best]};
                t.labels = {t.labels[best]};
            }
            return t;
        }
    }
}

// Pixel column / row of a value; its centre is at +0.5 in Cairo's coordinates.
int xpix(const Box& b, const Axis& ax, double v) {
    return b.x + static_cast<int>(std::lround(ax.frac(v) * (b.w - 1)));
}
int ypix(const Box& b, const Axis& ay, double v) {
    return b.y + b.h - 1 - static_cast<int>(std::lround(ay.frac(v) * (b.h - 1)));
}

void draw_grid(const Canvas& cv, const Box& b, const Axis& ax, const Ticks& tx, const Axis& ay,
               const Ticks& ty) {
    for (double v : tx.major) cv.vline(xpix(b, ax, v), b.y, b.h, kGrid);
    for (double v : ty.major) cv.hline(b.x, ypix(b, ay, v), b.w, kGrid);
}

void draw_x_axis(const Canvas& cv, const Box& b, const Axis& ax, const Ticks& t, bool labels) {
    const int y0 = b.y + b.h;
    for (double v : t.minor) cv.vline(xpix(b, ax, v), y0, kTickLen / 2 + 1, kInk);
    for (std::size_t i = 0; i < t.major.size(); ++i) {
        const int x = xpix(b, ax, t.major[i]);
        cv.vline(x, y0, kTickLen + 1, kInk);
        if (labels) cv.text(x + 0.5, y0 + kTickLen + kGap, t.labels[i], kInk, kTick, 0);
    }
}

void draw_y_axis(const Canvas& cv, const Box& b, const Axis& ay, const Ticks& t) {
    // Digits centred on the tick: their height is about 0.73 em in DejaVu Sans.
    const double centre = cv.ascent(kTick) - 0.365 * kTick;
    for (double v : t.minor)
        cv.hline(b.x - kTickLen / 2 - 1, ypix(b, ay, v), kTickLen / 2 + 1, kInk);
    for (std::size_t i = 0; i < t.major.size(); ++i) {
        const int y = ypix(b, ay, t.major[i]);
        cv.hline(b.x - kTickLen - 1, y, kTickLen + 1, kInk);
        cv.text(b.x - kTickLen - kGap - 1, y + 0.5 - centre, t.labels[i], kInk, kTick, 1);
    }
}

void frame(const Canvas& cv, const Box& b) {
    cv.rect(b.x - 1, b.y - 1, b.w + 2, b.h + 2, kInk);
}

// Vertical label centred on [y, y+len), its left edge at x. It may overhang that span by up
// to `slack` at each end (a flat domain still gets a readable label), staying on the figure.
void vertical_label(const Canvas& cv, int x, int y, int len, const std::string& s, int slack = 0) {
    const int lo = std::max(kPad / 2, y - slack),
              hi = std::min(cv.height() - kPad / 2, y + len + slack);
    const int mid = y + len / 2, room = 2 * std::min(mid - lo, hi - mid);
    double size = kLabel;
    const std::string t = cv.fit(s, std::max(room, 0), size);
    cv.text(x + (cv.th() - cv.th(size)), mid, t, kInk, size, 0, true);
}

// Draws the title with its top at y; returns the height it takes including the gap below.
int draw_title(const Canvas& cv, const std::string& title, int y) {
    if (title.empty()) return 0;
    double size = kTitle;
    const std::string t = cv.fit(title, cv.width() - 2 * kPad, size);
    cv.text(cv.width() / 2.0, y, t, kInk, size, 0);
    return static_cast<int>(std::ceil(cv.th(kTitle))) + 10;
}

int title_height(const Canvas& cv, const std::string& title) {
    return title.empty() ? 0 : static_cast<int>(std::ceil(cv.th(kTitle))) + 10;
}

int line_h(const Canvas& cv, double size = kLabel) {
    return static_cast<int>(std::ceil(cv.th(size)));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Scatter of particles

namespace {

// Mean spacing d of N points filling the box (wx+d) x (wy+d): exact for a square lattice whose
// markers must tile without gaps, and d = wx/(N-1) for points on a line.
double estimate_spacing(double wx, double wy, std::size_t n) {
    if (n < 2) return 0.0;
    const double m = static_cast<double>(n - 1), s = wx + wy;
    return (s + std::sqrt(s * s + 4 * m * wx * wy)) / (2 * m);
}

// Beyond this many markers the PDF holds the particle layer as an image at the PNG's
// resolution (axes, text and overlays stay vector): 10^6 rectangles make a PDF of tens of MB
// that viewers render slowly, and at that density the markers are below a pixel anyway.
constexpr std::size_t kVectorMarkers = 200000;

}  // namespace

void scatter_png(const std::string& path, std::span<const double> x, std::span<const double> y,
                 std::span<const double> value, const ScatterSpec& spec) {
    scatter_png(path, x, y, value, {}, {}, spec);
}

void scatter_png(const std::string& path, std::span<const double> x, std::span<const double> y,
                 std::span<const double> value, std::span<const double> grey_x,
                 std::span<const double> grey_y, const ScatterSpec& spec) {
    Canvas cv(spec.width, spec.height);
    cairo_t* cr = cv.cr();
    const int W = cv.width(), H = cv.height();
    // Mismatched lengths are a caller bug, but losing a figure must never end a long run.
    const std::size_t n = std::min({x.size(), y.size(), value.size()});
    const std::size_t gn = std::min(grey_x.size(), grey_y.size());

    Range rx, ry, rv;
    std::size_t count = 0, nan_count = 0;
    auto ok = [](double a, double b) { return std::abs(a) < kHuge && std::abs(b) < kHuge; };
    for (std::size_t i = 0; i < n; ++i) {
        if (!ok(x[i], y[i])) continue;
        rx.add(x[i]);
        ry.add(y[i]);
        ++count;
        if (std::isfinite(value[i]))
            rv.add(value[i]);
        else
            ++nan_count;
    }
    for (std::size_t i = 0; i < gn; ++i) {
        if (!ok(grey_x[i], grey_y[i])) continue;
        rx.add(grey_x[i]);
        ry.add(grey_y[i]);
        ++count;
    }

    // Colour range: explicit bounds win, each missing one comes from the data.
    double vmin = std::isfinite(spec.vmin) ? spec.vmin : (rv.empty() ? 0.0 : rv.lo);
    double vmax = std::isfinite(spec.vmax) ? spec.vmax : (rv.empty() ? 1.0 : rv.hi);
    if (vmin > vmax) std::swap(vmin, vmax);
    vmin = std::clamp(vmin, -kHuge, kHuge);  // keeps the colour-bar arithmetic finite
    vmax = std::clamp(vmax, -kHuge, kHuge);
    // A (numerically) constant field gets a symmetric band, and shows in the middle colour.
    const double span = vmax - vmin, mag = std::max(std::abs(vmin), std::abs(vmax));
    if (!(span > 1e-12 * mag) || span < 1e-200) {
        const double c = 0.5 * vmin + 0.5 * vmax;
        const double d = std::abs(c) > 1e-100 ? 0.05 * std::abs(c) : 1.0;
        vmin = c - d;
        vmax = c + d;
    }

    // World window: data box padded by half a marker so edge particles are drawn whole.
    if (rx.empty()) rx = {0, 1}, ry = {0, 1};
    const double wx = rx.hi - rx.lo, wy = ry.hi - ry.lo;
    const double d = spec.marker_size_m > 0 && std::isfinite(spec.marker_size_m)
                         ? spec.marker_size_m
                         : estimate_spacing(wx, wy, count);
    double pad = 0.5 * d + 0.02 * std::max(wx, wy);
    if (!(pad > 0)) pad = std::max(0.5, 0.1 * std::max(std::abs(rx.lo), std::abs(ry.lo)));
    const Axis ax(rx.lo - pad, rx.hi + pad, false), ay(ry.lo - pad, ry.hi + pad, false);

    // Colour bar block to the right: bar, ticks, labels, field label; statistics above/below.
    const int bar_w = 22;
    const int lh = line_h(cv);
    const Ticks cb_est = make_ticks(cv, Axis(vmin, vmax, false), 8);
    const std::string s_max = rv.empty() ? "max \u2013" : "max " + format_number(rv.hi);
    const std::string s_min = rv.empty() ? "min \u2013" : "min " + format_number(rv.lo);
    const std::string s_nan = "NaN " + std::to_string(nan_count);
    const double stats_w = std::max(
        {cv.tw(s_max, kSmall), cv.tw(s_min, kSmall), nan_count ? cv.tw(s_nan, kSmall) + 22 : 0.0});
    double cb_w = 26 + std::max(bar_w + kTickLen + kGap + cb_est.max_w +
                                    (spec.field_label.empty() ? 0 : 12 + lh),
                                stats_w);
    if (!spec.categories.empty()) {
        cb_w = 26 + cv.tw(spec.field_label);
        for (const auto& [label, colour] : spec.categories)
            cb_w = std::max(cb_w, 26 + lh + 10 + cv.tw(label));
    }

    const int title_h = title_height(cv, spec.title);
    const int top = kPad + title_h;
    const int tick_h = line_h(cv, kTick);
    const int bottom = kPad + kTickLen + kGap + tick_h + (spec.x_label.empty() ? 0 : 8 + lh);
    const int ylab_w = spec.y_label.empty() ? 0 : lh + 10;
    const int ytick_w = static_cast<int>(std::ceil(make_ticks(cv, ay, 10).max_w));
    const int left = kPad + ylab_w + ytick_w + kTickLen + kGap;
    const int avail_w = std::max(20, W - left - static_cast<int>(std::ceil(cb_w)) - kPad - 10);
    const int avail_h = std::max(20, H - top - bottom);

    Box box;
    if (spec.equal_aspect) {
        const double s = std::min(avail_w / (ax.hi - ax.lo), avail_h / (ay.hi - ay.lo));
        box.w = std::clamp(static_cast<int>(std::lround(s * (ax.hi - ax.lo))), 2, avail_w);
        box.h = std::clamp(static_cast<int>(std::lround(s * (ay.hi - ay.lo))), 2, avail_h);
    } else {
        box.w = avail_w;
        box.h = avail_h;
    }
    // Whatever equal aspect leaves over is split evenly around the composition.
    box.x = left + (avail_w - box.w) / 2;
    box.y = top + (avail_h - box.h) / 2;
    const double sx = box.w / (ax.hi - ax.lo), sy = box.h / (ay.hi - ay.lo);
    // The title sits on the box, not on the figure's edge, when equal aspect leaves space.
    draw_title(cv, spec.title, box.y - title_h);

    // Markers, one path per colour (grey underneath), under everything else. Squares of exactly
    // d tile a lattice: in the PNG their edges are rounded to pixel edges from continuous
    // coordinates and drawn without antialiasing, so neighbours share an edge instead of leaving
    // hairline gaps. In the PDF each square overlaps its neighbours by a pixel (0.5 pt): viewers
    // antialias each square alone, and abutting ones would show the white page at their edges.
    const double hx = d > 0 ? std::max(0.5 * d * sx, 0.5) : 4.0;
    const double hy = d > 0 ? std::max(0.5 * d * sy, 0.5) : 4.0;
    const bool discs = spec.disc_markers && hx > 1.0;
    const int bx1 = box.x + box.w, by1 = box.y + box.h;
    constexpr std::uint32_t kGreyKey = 0, kNanKey = 257, kCatKey = 258;
    std::vector<std::uint32_t> key(gn + n, ~0u);
    for (std::size_t i = 0; i < gn; ++i)
        if (ok(grey_x[i], grey_y[i])) key[i] = kGreyKey;
    const double inv = 255.0 / (0.5 * vmax - 0.5 * vmin);  // halves: v - vmin may overflow
    for (std::size_t i = 0; i < n; ++i) {
        if (!ok(x[i], y[i])) continue;
        const double v = value[i];
        if (!std::isfinite(v)) {
            key[gn + i] = kNanKey;
        } else if (!spec.categories.empty()) {
            const double k =
                std::clamp(std::round(v), 0.0, static_cast<double>(spec.categories.size() - 1));
            key[gn + i] = kCatKey + static_cast<std::uint32_t>(k);
        } else {
            const double t = (0.5 * v - 0.5 * vmin) * inv;
            key[gn + i] = 1 + (t > 0 ? static_cast<std::uint32_t>(std::min(t, 255.0) + 0.5) : 0);
        }
    }
    const std::uint32_t nkeys = kCatKey + static_cast<std::uint32_t>(spec.categories.size());
    std::vector<std::size_t> start(nkeys + 1, 0), order(key.size());
    for (std::uint32_t k : key)
        if (k < nkeys) ++start[k + 1];
    for (std::uint32_t k = 0; k < nkeys; ++k) start[k + 1] += start[k];
    {
        std::vector<std::size_t> fill(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < key.size(); ++i)
            if (key[i] < nkeys) order[fill[key[i]]++] = i;
    }
    auto key_colour = [&](std::uint32_t k) -> Rgb {
        if (k == kGreyKey) return kGreyPoint;
        if (k == kNanKey) return kNanColour;
        if (k >= kCatKey) return spec.categories[k - kCatKey].second;
        return colormap_viridis((k - 1) / 255.0);
    };
    auto draw_markers = [&](cairo_t* c, bool vector) {
        cairo_save(c);
        cairo_rectangle(c, box.x, box.y, box.w, box.h);
        cairo_clip(c);
        cairo_set_antialias(c, discs ? CAIRO_ANTIALIAS_DEFAULT : CAIRO_ANTIALIAS_NONE);
        for (std::uint32_t k = 0; k < nkeys; ++k) {
            if (start[k] == start[k + 1]) continue;
            for (std::size_t j = start[k]; j < start[k + 1]; ++j) {
                const std::size_t i = order[j];
                const double px = i < gn ? grey_x[i] : x[i - gn];
                const double py = i < gn ? grey_y[i] : y[i - gn];
                const double cx = box.x + (px - ax.lo) * sx, cy = box.y + (ay.hi - py) * sy;
                if (discs) {
                    cairo_new_sub_path(c);
                    cairo_arc(c, cx, cy, std::min(hx, hy), 0, 2 * M_PI);
                    continue;
                }
                // Edges widened by 1e-3 px: lattice coordinates a round-off apart (0.95 + 0.1
                // vs 1.05) would otherwise round to opposite sides of a pixel edge.
                constexpr double kEdge = 1e-3;
                const double seam = vector ? 1.0 : 0.0;
                double xa = std::round(cx - hx - kEdge), xb = std::round(cx + hx + kEdge);
                double ya = std::round(cy - hy - kEdge), yb = std::round(cy + hy + kEdge);
                if (xb <= xa) xb = xa + 1;
                if (yb <= ya) yb = ya + 1;
                if (xb < box.x || xa > bx1 || yb < box.y || ya > by1) continue;
                cairo_rectangle(c, xa - seam, ya - seam, xb - xa + 2 * seam, yb - ya + 2 * seam);
            }
            set_colour(c, key_colour(k));
            cairo_fill(c);
        }
        cairo_restore(c);
    };
    if (count <= kVectorMarkers) {
        cv.under = draw_markers;
    } else {
        cv.under = [&](cairo_t* c, bool) {
            cairo_surface_t* layer = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W, H);
            cairo_t* lc = cairo_create(layer);
            draw_markers(lc, false);
            cairo_destroy(lc);
            cairo_surface_flush(layer);
            cairo_set_source_surface(c, layer, 0, 0);
            cairo_pattern_set_filter(cairo_get_source(c), CAIRO_FILTER_NEAREST);
            cairo_rectangle(c, box.x, box.y, box.w, box.h);
            cairo_fill(c);
            cairo_surface_destroy(layer);
        };
    }

    // Overlays, clipped to the plot box; dashes of 12 px with 8 px gaps.
    cairo_save(cr);
    cairo_rectangle(cr, box.x, box.y, box.w, box.h);
    cairo_clip(cr);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (const Overlay& o : spec.overlays) {
        const std::size_t m = std::min(o.x.size(), o.y.size());
        bool pen = false;
        for (std::size_t k = 0; k < m; ++k) {
            if (!ok(o.x[k], o.y[k])) {
                pen = false;
                continue;
            }
            const double X = box.x + (o.x[k] - ax.lo) * sx, Y = box.y + (ay.hi - o.y[k]) * sy;
            pen ? cairo_line_to(cr, X, Y) : cairo_move_to(cr, X, Y);
            pen = true;
        }
        const double dash[] = {12.0, 8.0};
        cairo_set_dash(cr, dash, o.dashed ? 2 : 0, 0);
        cairo_set_line_cap(cr, o.dashed ? CAIRO_LINE_CAP_BUTT : CAIRO_LINE_CAP_ROUND);
        cairo_set_line_width(cr, o.thickness);
        set_colour(cr, o.colour);
        cairo_stroke(cr);
    }
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_restore(cr);
    {
        int rows = 0;
        double lw = 0;
        for (const Overlay& o : spec.overlays)
            if (!o.label.empty()) lw = std::max(lw, kSwatchPx + 8 + cv.tw(o.label, kTick)), ++rows;
        if (rows) {
            const int row_h = line_h(cv, kTick) + 6;
            const Rgb white{255, 255, 255};
            cv.rect(box.x + 4, box.y + 4, static_cast<int>(std::ceil(lw)) + 16, rows * row_h + 8,
                    kInk, &white);
            int ly = box.y + 8;
            for (const Overlay& o : spec.overlays) {
                if (o.label.empty()) continue;
                const double yc = ly + 4 + cv.ascent(kTick) - 0.365 * kTick;
                const double dash[] = {12.0, 8.0};
                cairo_set_dash(cr, dash, o.dashed ? 2 : 0, 0);
                cairo_set_line_width(cr, o.thickness);
                set_colour(cr, o.colour);
                cairo_move_to(cr, box.x + 12, yc);
                cairo_line_to(cr, box.x + 12 + kSwatchPx, yc);
                cairo_stroke(cr);
                cairo_set_dash(cr, nullptr, 0, 0);
                cv.text(box.x + 12 + kSwatchPx + 8, ly + 4, o.label, kInk, kTick);
                ly += row_h;
            }
        }
    }

    frame(cv, box);
    const Ticks tx = fit_ticks(cv, ax, box.w, true), ty = fit_ticks(cv, ay, box.h, false);
    draw_x_axis(cv, box, ax, tx, true);
    draw_y_axis(cv, box, ay, ty);
    if (!spec.x_label.empty()) {
        double size = kLabel;
        const std::string t = cv.fit(spec.x_label, W - 2 * kPad, size);
        cv.text(box.x + box.w / 2.0, by1 + kTickLen + kGap + tick_h + 8, t, kInk, size, 0);
    }
    if (!spec.y_label.empty())
        vertical_label(
            cv, box.x - kTickLen - kGap - std::max(ytick_w, static_cast<int>(ty.max_w)) - 10 - lh,
            box.y, box.h, spec.y_label, H);

    if (!spec.categories.empty()) {
        // A legend of the categories instead of the colour bar.
        const int row = lh + 10;
        const int group_h = row * static_cast<int>(spec.categories.size() + 1);
        int gy =
            std::clamp(box.y + box.h / 2 - group_h / 2, top, std::max(top, H - kPad - group_h));
        const int cx = bx1 + 26;
        if (!spec.field_label.empty()) cv.text(cx, gy, spec.field_label, kInk);
        gy += row;
        for (const auto& [label, colour] : spec.categories) {
            cv.rect(cx, gy + 2, lh - 4, lh - 4, kInk, &colour);
            cv.text(cx + lh + 6, gy, label, kInk);
            gy += row;
        }
        cv.write(path, spec.title);
        return;
    }
    // Colour bar, at least ~200 px tall so its ticks stay readable beside a flat domain.
    const int srow = line_h(cv, kSmall) + 6;
    const int below = srow * (nan_count ? 2 : 1);
    const int cb_h = std::max({box.h - srow - below, std::min(220, avail_h - srow - below), 40});
    const int group_h = srow + cb_h + below;
    const int gy =
        std::clamp(box.y + box.h / 2 - group_h / 2, top, std::max(top, H - kPad - group_h));
    const int cx = bx1 + 26, cy = gy + srow;
    {
        // The colour map as a gradient: smooth in the PDF, viridis row by row in the PNG.
        cairo_pattern_t* g = cairo_pattern_create_linear(0, cy + cb_h, 0, cy);
        for (int k = 0; k < 256; ++k) {
            const Rgb c = colormap_viridis(k / 255.0);
            cairo_pattern_add_color_stop_rgb(g, k / 255.0, c.r / 255.0, c.g / 255.0, c.b / 255.0);
        }
        cairo_rectangle(cr, cx, cy, bar_w, cb_h);
        cairo_set_source(cr, g);
        cairo_fill(cr);
        cairo_pattern_destroy(g);
    }
    cv.rect(cx - 1, cy - 1, bar_w + 2, cb_h + 2, kInk);
    const Axis av(vmin, vmax, false);
    const Ticks tc = make_ticks(cv, av, std::clamp(cb_h / 45, 2, 8));
    const double centre = cv.ascent(kTick) - 0.365 * kTick;
    for (std::size_t i = 0; i < tc.major.size(); ++i) {
        const int ty_ =
            cy + cb_h - 1 - static_cast<int>(std::lround(av.frac(tc.major[i]) * (cb_h - 1)));
        cv.hline(cx + bar_w, ty_, kTickLen + 1, kInk);
        cv.text(cx + bar_w + kTickLen + kGap, ty_ + 0.5 - centre, tc.labels[i], kInk, kTick);
    }
    if (!spec.field_label.empty()) {
        const int lx =
            cx + bar_w + kTickLen + kGap + static_cast<int>(std::max(tc.max_w, cb_est.max_w)) + 10;
        vertical_label(cv, lx, cy, cb_h, spec.field_label);
    }
    cv.text(cx, gy, s_max, kFaint, kSmall);
    cv.text(cx, cy + cb_h + 6, s_min, kFaint, kSmall);
    if (nan_count) {
        const Rgb nan = kNanColour;
        cv.rect(cx, cy + cb_h + 6 + srow + 2, srow - 8, srow - 8, nan, &nan);
        cv.text(cx + 22, cy + cb_h + 6 + srow, s_nan, kFaint, kSmall);
    }
    cv.write(path, spec.title);
}

// ---------------------------------------------------------------------------------------------
// Line plots

namespace {

using Panel = std::pair<std::string, std::vector<Series>>;

Rgb series_colour(const Series& s, std::size_t i) {
    return s.colour == Rgb{} ? palette(i) : s.colour;
}

bool usable(double x, double y, bool lx, bool ly) {
    return std::abs(x) < kHuge && std::abs(y) < kHuge && (!lx || x > 0) && (!ly || y > 0);
}

constexpr int kItemGap = 26;

double legend_item_w(const Canvas& cv, const Series& s) {
    return kSwatchPx + 8 + cv.tw(s.label, kTick);
}

// Greedy rows of legend entries no wider than max_w; entries without a label are left out.
std::vector<std::vector<std::size_t>> legend_rows(const Canvas& cv, const std::vector<Series>& ss,
                                                  int max_w) {
    std::vector<std::vector<std::size_t>> rows;
    double used = 0;
    for (std::size_t i = 0; i < ss.size(); ++i) {
        if (ss[i].label.empty()) continue;
        const double w = legend_item_w(cv, ss[i]);
        if (rows.empty() || used + kItemGap + w > max_w) {
            rows.emplace_back();
            used = w;
        } else {
            used += kItemGap + w;
        }
        rows.back().push_back(i);
    }
    return rows;
}

int legend_row_h(const Canvas& cv) {
    return line_h(cv, kTick) + 6;
}

void disc(cairo_t* cr, double x, double y, double r, Rgb c) {
    set_colour(cr, c);
    cairo_new_sub_path(cr);
    cairo_arc(cr, x, y, r, 0, 2 * M_PI);
    cairo_fill(cr);
}

void draw_legend(const Canvas& cv, const std::vector<Series>& ss,
                 const std::vector<std::vector<std::size_t>>& rows, int x, int w, int y) {
    cairo_t* cr = cv.cr();
    for (const auto& row : rows) {
        double total = 0;
        for (std::size_t i : row) total += legend_item_w(cv, ss[i]) + (total > 0 ? kItemGap : 0);
        double px = x + std::max(0.0, (w - total) / 2);
        const double mid = y + cv.ascent(kTick) - 0.365 * kTick;
        for (std::size_t i : row) {
            const Rgb c = series_colour(ss[i], i);
            set_colour(cr, c);
            cairo_set_line_width(cr, 2.0);
            cairo_move_to(cr, px, mid);
            cairo_line_to(cr, px + kSwatchPx, mid);
            cairo_stroke(cr);
            if (ss[i].markers) disc(cr, px + kSwatchPx / 2.0, mid, 3.5, c);
            cv.text(px + kSwatchPx + 8, y, ss[i].label, kInk, kTick);
            px += legend_item_w(cv, ss[i]) + kItemGap;
        }
        y += legend_row_h(cv);
    }
}

// Data to Cairo coordinates: the axis ends are the centres of the box's first and last pixels.
void draw_series(const Canvas& cv, const Box& b, const Axis& ax, const Axis& ay, const Series& s,
                 Rgb c) {
    cairo_t* cr = cv.cr();
    const std::size_t n = std::min(s.x.size(), s.y.size());
    auto good = [&](std::size_t i) { return i < n && usable(s.x[i], s.y[i], ax.log, ay.log); };
    auto X = [&](double v) { return b.x + 0.5 + ax.frac(v) * (b.w - 1); };
    auto Y = [&](double v) { return b.y + b.h - 0.5 - ay.frac(v) * (b.h - 1); };
    const double ymin = b.y, ymax = b.y + b.h;
    cairo_save(cr);
    cairo_rectangle(cr, b.x, b.y, b.w, b.h);
    cairo_clip(cr);
    set_colour(cr, c);
    cairo_set_line_width(cr, 2.0);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    for (std::size_t i = 0; i < n; ++i) {
        if (!good(i)) continue;
        (i > 0 && good(i - 1)) ? cairo_line_to(cr, X(s.x[i]), Y(s.y[i]))
                               : cairo_move_to(cr, X(s.x[i]), Y(s.y[i]));
    }
    cairo_stroke(cr);
    for (std::size_t i = 0; i < n; ++i) {
        if (!good(i)) continue;
        const double px = X(s.x[i]), py = Y(s.y[i]);
        if (const double e = i < s.err.size() ? s.err[i] : 0.0; e > 0 && e < kHuge) {
            // The bar on the point's pixel column, clipped to the box (on a log axis a bar
            // reaching y <= 0 runs to the edge).
            const double bx = std::floor(px) + 0.5, lo = s.y[i] - e;
            const double yhi = std::max(ymin, Y(s.y[i] + e));
            const double ylo = ay.log && !(lo > 0) ? ymax : std::min(ymax, Y(lo));
            cairo_set_line_width(cr, 1.5);
            cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
            cairo_move_to(cr, bx, ylo);
            cairo_line_to(cr, bx, yhi);
            for (double yc : {ylo, yhi})
                if (yc > ymin && yc < ymax)
                    cairo_move_to(cr, bx - 4, yc), cairo_line_to(cr, bx + 4, yc);
            cairo_stroke(cr);
        }
        // A point between two gaps would otherwise be invisible.
        const bool alone = !(i > 0 && good(i - 1)) && !good(i + 1);
        if (s.markers || alone) disc(cr, px, py, s.markers ? 3.5 : 2.0, c);
    }
    cairo_restore(cr);
}

void render_panels(const std::string& path, const std::vector<Panel>& panels_in,
                   const LineSpec& spec) {
    Canvas cv(spec.width, spec.height);
    const int W = cv.width(), H = cv.height();
    const std::vector<Panel> empty_panel{{spec.y_label, {}}};
    const auto& panels = panels_in.empty() ? empty_panel : panels_in;
    const std::size_t np = panels.size();

    Range rx;
    std::vector<Range> ry(np);
    for (std::size_t p = 0; p < np; ++p)
        for (const auto& s : panels[p].second)
            for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
                if (usable(s.x[i], s.y[i], spec.log_x, spec.log_y)) {
                    rx.add(s.x[i]);
                    ry[p].add(s.y[i]);
                    const double e = i < s.err.size() ? s.err[i] : 0.0;
                    if (e > 0 && e < kHuge) {
                        ry[p].add(s.y[i] + e);
                        if (usable(s.x[i], s.y[i] - e, spec.log_x, spec.log_y))
                            ry[p].add(s.y[i] - e);
                    }
                }
    const Axis ax = make_axis(rx, spec.log_x, 0.0);
    std::vector<Axis> ay(np);
    for (std::size_t p = 0; p < np; ++p) ay[p] = make_axis(ry[p], spec.log_y, 0.05);

    const int lh = line_h(cv), tick_h = line_h(cv, kTick);
    const int top = kPad + draw_title(cv, spec.title, kPad);
    const int bottom = kPad + kTickLen + kGap + tick_h + (spec.x_label.empty() ? 0 : 8 + lh);
    const int panel_gap = np > 1 ? 22 : 0;
    bool any_ylabel = false;
    for (const auto& p : panels) any_ylabel = any_ylabel || !p.first.empty();

    // Box width depends on the y tick labels, which depend on the box heights, which depend
    // on how many legend rows the width allows: iterate until the left margin settles.
    struct Layout {
        int left = 0, right = 0, box_w = 0, box_h = 0, left_needed = 0;
        std::vector<std::vector<std::vector<std::size_t>>> rows;
        std::vector<Ticks> ty;
        Ticks tx;
    };
    auto layout = [&](int left) {
        Layout L;
        L.left = left;
        L.tx = fit_ticks(cv, ax, std::max(20, W - left - kPad - 30), true);
        L.right = kPad + std::max(10, static_cast<int>(L.tx.max_w / 2));
        L.box_w = std::max(20, W - left - L.right);
        int legend_h = 0;
        for (const auto& p : panels) {
            L.rows.push_back(legend_rows(cv, p.second, L.box_w));
            legend_h += static_cast<int>(L.rows.back().size()) * legend_row_h(cv) +
                        (L.rows.back().empty() ? 0 : 4);
        }
        const int avail = H - top - bottom - legend_h - panel_gap * static_cast<int>(np - 1);
        L.box_h = std::max(20, avail / static_cast<int>(np));
        double wmax = 0;
        for (std::size_t p = 0; p < np; ++p) {
            L.ty.push_back(fit_ticks(cv, ay[p], L.box_h, false));
            wmax = std::max(wmax, L.ty.back().max_w);
        }
        L.left_needed = kPad + (any_ylabel ? lh + 10 : 0) + static_cast<int>(std::ceil(wmax)) +
                        kTickLen + kGap + 1;
        return L;
    };
    // Only ever widening the margin guarantees termination and labels that fit.
    Layout L = layout(60);
    for (int iter = 0; iter < 4 && L.left_needed > L.left; ++iter) L = layout(L.left_needed);

    int y = top;
    Box b;
    for (std::size_t p = 0; p < np; ++p) {
        const auto& ss = panels[p].second;
        draw_legend(cv, ss, L.rows[p], L.left, L.box_w, y);
        if (!L.rows[p].empty()) y += static_cast<int>(L.rows[p].size()) * legend_row_h(cv) + 4;
        b = {L.left, y, L.box_w, L.box_h};
        draw_grid(cv, b, ax, L.tx, ay[p], L.ty[p]);
        for (std::size_t i = 0; i < ss.size(); ++i)
            draw_series(cv, b, ax, ay[p], ss[i], series_colour(ss[i], i));
        if (ry[p].empty())
            cv.text(b.x + b.w / 2.0, b.y + b.h / 2.0 - tick_h / 2.0, "no data", kFaint, kTick, 0);
        frame(cv, b);
        draw_x_axis(cv, b, ax, L.tx, p + 1 == np);
        draw_y_axis(cv, b, ay[p], L.ty[p]);
        if (!panels[p].first.empty())
            vertical_label(cv, kPad, b.y, b.h, panels[p].first, panel_gap / 2);
        y += L.box_h + panel_gap;
    }
    if (!spec.x_label.empty()) {
        double size = kLabel;
        const std::string t = cv.fit(spec.x_label, W - 2 * kPad, size);
        cv.text(b.x + b.w / 2.0, b.y + b.h + kTickLen + kGap + tick_h + 8, t, kInk, size, 0);
    }
    cv.write(path, spec.title);
}

}  // namespace

void line_png(const std::string& path, const std::vector<Series>& series, const LineSpec& spec) {
    render_panels(path, {{spec.y_label, series}}, spec);
}

void panels_png(const std::string& path, const std::vector<Panel>& panels, const LineSpec& spec) {
    render_panels(path, panels, spec);
}

}  // namespace seisph::plot
