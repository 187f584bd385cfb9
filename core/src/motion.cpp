// Ground-motion records: readers, baseline correction, consistent integration (motion.hpp).
#include "seisph/motion.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "seisph/csv.hpp"
#include "seisph/errors.hpp"

namespace seisph::motion {

namespace {

using std::numbers::pi;

struct Lines {
    std::filesystem::path file;
    std::vector<std::string> text;
    [[noreturn]] void fail(std::size_t line, const std::string& what) const {
        throw InputError(file.string() + ": line " + std::to_string(line) + ": " + what);
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(file.string() + ": " + what);
    }
};

// More than any ground-motion record holds (a 1e7-sample CSV is about 250 MB): a device such
// as /dev/zero or a wrong file is refused before it is read.
constexpr std::uintmax_t kMaxRecordBytes = std::uintmax_t(512) << 20;

Lines read_lines(const std::filesystem::path& file) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::is_directory(file, ec))
        throw InputError(file.string() + ": is a directory, not a ground-motion record");
    if (fs::exists(file, ec) && !fs::is_regular_file(file, ec))
        throw InputError(file.string() +
                         ": not a regular file (a device, FIFO or socket), not a ground-motion "
                         "record");
    if (const auto size = fs::file_size(file, ec); !ec && size > kMaxRecordBytes)
        throw InputError(file.string() + ": " + std::to_string(size >> 20) +
                         " MiB, more than a ground-motion record holds (at most " +
                         std::to_string(kMaxRecordBytes >> 20) + " MiB are read)");
    std::ifstream in(file);
    if (!in) throw InputError(file.string() + ": cannot open the record (missing or unreadable)");
    Lines l{file, {}};
    for (std::string s; std::getline(in, s);) {
        if (!s.empty() && s.back() == '\r') s.pop_back();  // files written on Windows
        l.text.push_back(std::move(s));
    }
    bool blank = true;
    for (const auto& s : l.text) blank = blank && s.find_first_not_of(" \t") == std::string::npos;
    if (blank) l.fail("empty file (no data)");
    return l;
}

std::vector<std::string> tokens(const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
        if (c == ' ' || c == '\t' || c == ',' || c == ';') {
            if (!cur.empty()) out.push_back(std::move(cur)), cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) out.push_back(std::move(cur));
    return out;
}

bool to_number(const std::string& s, double& v) {
    return csv::parse_number(s, v);  // the one number parser of every reader (csv.hpp)
}

double number(const Lines& l, std::size_t line, const std::string& tok, const char* what) {
    double v;
    if (!to_number(tok, v)) l.fail(line, std::string("non-numeric ") + what + " '" + tok + "'");
    return v;
}

std::string upper(std::string s) {
    for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

std::string num_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

}  // namespace

// ---------------------------------------------------------------- readers

Units parse_units(const std::string& name) {
    if (name == "g") return Units::g;
    if (name == "m/s2") return Units::m_s2;
    if (name == "gal") return Units::gal;
    throw InputError("units = \"" + name + "\": valid units are g, m/s2, gal");
}

double to_si(Units u) {
    return u == Units::g ? kStandardGravity : u == Units::gal ? 0.01 : 1.0;
}

Format parse_format(const std::string& name) {
    if (name == "auto") return Format::automatic;
    if (name == "peer_at2") return Format::peer_at2;
    if (name == "knet") return Format::knet;
    if (name == "csv") return Format::csv;
    throw InputError("format = \"" + name + "\": valid formats are auto, peer_at2, knet, csv");
}

namespace {

// PEER's .AT2 header: a title, an event/station line, a line naming the quantity and its units
// (e.g. "ACCELERATION TIME SERIES IN UNITS OF G", older "ACCELERATION TIME HISTORY IN UNITS OF
// G", teaching copies "The units are (g)"), then NPTS and DT: by key in the legacy
// `NPTS=  3000, DT=   .0100 SEC`, or before their keys in `3000    0.0100    NPTS, DT`. Files
// that circulate add or drop a header line, so NPTS/DT is looked for on the first few lines.
constexpr std::size_t kAt2HeaderLines = 6;

// The line (0-based) among the first kAt2HeaderLines holding both NPTS and DT, or npos.
std::size_t at2_npts_line(const Lines& l) {
    for (std::size_t i = 0; i < std::min(l.text.size(), kAt2HeaderLines); ++i) {
        const std::string u = upper(l.text[i]);
        if (u.find("NPTS") != std::string::npos && u.find("DT") != std::string::npos) return i;
    }
    return std::string::npos;
}

// Words of a header line: letters, digits, '/', '^', '.' and '*' (units such as CM/S/S, M/S^2).
std::vector<std::string> unit_words(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : upper(line)) {
        if (std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '^' || c == '.' ||
            c == '*') {
            cur += c;
        } else if (!cur.empty()) {
            out.push_back(std::move(cur)), cur.clear();
        }
    }
    if (!cur.empty()) out.push_back(std::move(cur));
    return out;
}

enum class Quantity { none, acceleration, velocity, displacement };

// A unit word: the quantity it measures and, for an acceleration, its size in m/s^2.
Quantity unit_of(std::string w, double& si) {
    while (!w.empty() && w.back() == '.') w.pop_back();
    for (const char* g : {"G", "GS"})
        if (w == g) return si = kStandardGravity, Quantity::acceleration;
    for (const char* cm : {"GAL", "GALS", "CM/S/S", "CM/S2", "CM/S^2", "CM/S**2", "CM/SEC/SEC",
                           "CM/SEC2", "CM/SEC^2"})
        if (w == cm) return si = 0.01, Quantity::acceleration;
    for (const char* m : {"M/S/S", "M/S2", "M/S^2", "M/S**2", "M/SEC/SEC", "M/SEC2", "M/SEC^2"})
        if (w == m) return si = 1.0, Quantity::acceleration;
    for (const char* v : {"CM/S", "CM/SEC", "M/S", "M/SEC", "IN/S", "IN/SEC", "MM/S"})
        if (w == v) return Quantity::velocity;
    for (const char* d : {"CM", "MM", "INCH", "INCHES", "M"})
        if (w == d) return Quantity::displacement;
    return Quantity::none;
}

const char* quantity_name(Quantity q) {
    return q == Quantity::velocity ? "velocity" : q == Quantity::displacement ? "displacement" : "";
}

// The size of the record's unit in m/s^2, from the header lines before NPTS/DT (0-based
// `npts_line`): the lines that name a quantity or say UNIT(S); fails for a velocity or
// displacement record (.VT2, .DT2 share the layout) and for a unit it does not know.
double at2_unit(const Lines& l, std::size_t npts_line) {
    std::vector<std::size_t> described;
    Quantity named = Quantity::none;
    for (std::size_t i = 0; i < npts_line; ++i) {
        const std::string u = upper(l.text[i]);
        const bool acc = u.find("ACCELERATION") != std::string::npos,
                   vel = u.find("VELOCITY") != std::string::npos,
                   dis = u.find("DISPLACEMENT") != std::string::npos;
        if (acc) named = Quantity::acceleration;
        if (!acc && (vel || dis))
            l.fail(i + 1, "not an acceleration record: '" + trim(l.text[i]) + "'");
        if (acc || vel || dis || u.find("UNIT") != std::string::npos) described.push_back(i);
    }
    if (described.empty())
        l.fail(npts_line + 1,
               "not an acceleration record: no header line before NPTS/DT names the quantity and "
               "its unit (expected e.g. 'ACCELERATION TIME SERIES IN UNITS OF G' or 'The units "
               "are (g)')");
    for (const std::size_t i : described)
        for (const auto& w : unit_words(l.text[i])) {
            double si = 0;
            const Quantity q = unit_of(w, si);
            if (q == Quantity::acceleration) return si;
            if (q != Quantity::none && named != Quantity::acceleration)
                l.fail(i + 1, "not an acceleration record: '" + trim(l.text[i]) +
                                  "' gives units of " + quantity_name(q));
        }
    const std::size_t at = described.front();
    l.fail(at + 1, "unknown unit in '" + trim(l.text[at]) +
                       "' (expected UNITS OF G, (g), CM/S/S, CM/S2, gal or M/S/S)");
}

// NPTS and DT from their header line (0-based `i`): the number after `NPTS=`/`DT=` (a ':' or
// no sign also does), or the first two numbers of the line in the order their keys come.
void at2_npts_dt(const Lines& l, std::size_t i, double& npts, double& dt) {
    const std::string h = upper(l.text[i]);
    const std::size_t line = i + 1;
    auto key_at = [&](const char* key) {  // the key as a word, not inside another one
        for (auto p = h.find(key); p != std::string::npos; p = h.find(key, p + 1)) {
            const bool left = p == 0 || !std::isalpha(static_cast<unsigned char>(h[p - 1]));
            const auto e = p + std::strlen(key);
            const bool right = e >= h.size() || !std::isalpha(static_cast<unsigned char>(h[e]));
            if (left && right) return p;
        }
        return std::string::npos;
    };
    const auto pn = key_at("NPTS"), pd = key_at("DT");
    if (pn == std::string::npos || pd == std::string::npos)
        l.fail(line, "expected 'NPTS=  N, DT=  dt SEC' or 'N  dt  NPTS, DT', found '" +
                         trim(l.text[i]) + "'");
    // Key = value: the token after the key and its '=' or ':'.
    auto value_after = [&](std::size_t p, std::size_t len) {
        std::size_t q = p + len;
        while (q < h.size() && (h[q] == ' ' || h[q] == '\t')) ++q;
        if (q < h.size() && (h[q] == '=' || h[q] == ':')) ++q;
        const auto t = tokens(h.substr(q));
        double v;
        return !t.empty() && to_number(t[0], v) ? t[0] : std::string();
    };
    const std::string vn = value_after(pn, 4), vd = value_after(pd, 2);
    if (!vn.empty() && !vd.empty()) {
        npts = number(l, line, vn, "NPTS");
        dt = number(l, line, vd, "DT");
        return;
    }
    if (h.find('=') != std::string::npos)
        l.fail(line, "NPTS= without DT= (or DT= without NPTS=) in '" + trim(l.text[i]) + "'");
    std::vector<std::string> nums;
    for (const auto& t : tokens(h.substr(0, std::min(pn, pd)))) nums.push_back(t);
    if (nums.size() < 2)
        l.fail(line, "expected 'NPTS=  N, DT=  dt SEC' or 'N  dt  NPTS, DT', found '" +
                         trim(l.text[i]) + "'");
    npts = number(l, line, nums[pn < pd ? 0 : 1], "NPTS");
    dt = number(l, line, nums[pn < pd ? 1 : 0], "DT");
}

}  // namespace

Format detect_format(const std::filesystem::path& file) {
    const Lines l = read_lines(file);
    const std::string first = upper(l.text[0]);
    if (first.rfind("ORIGIN TIME", 0) == 0) return Format::knet;
    if (first.find("PEER") != std::string::npos) return Format::peer_at2;
    if (at2_npts_line(l) != std::string::npos) return Format::peer_at2;
    return Format::csv;
}

Series read_peer_at2(const std::filesystem::path& file) {
    const Lines l = read_lines(file);
    const std::size_t hl = at2_npts_line(l);
    if (hl == std::string::npos) {
        if (l.text.size() < 4)
            l.fail(l.text.size(), "PEER header needs 4 lines, the file ends here");
        l.fail(std::min(l.text.size(), kAt2HeaderLines),
               "not a PEER .AT2 record: none of the first " + std::to_string(kAt2HeaderLines) +
                   " lines holds NPTS and DT ('NPTS=  N, DT=  dt SEC' or 'N  dt  NPTS, DT')");
    }
    const double unit = at2_unit(l, hl);
    double npts = -1, dt = -1;
    at2_npts_dt(l, hl, npts, dt);
    const std::size_t line = hl + 1;
    if (npts < 1 || npts != std::floor(npts)) l.fail(line, "NPTS must be a positive integer");
    if (npts > 1e12) l.fail(line, "NPTS = " + num_text(npts) + " is more than any record holds");
    if (!(dt > 0)) l.fail(line, "DT must be positive");

    Series s{dt, {}};
    s.x.reserve(std::min(std::size_t(npts), std::size_t(1)
                                                << 20));  // a wrong NPTS is reported, not allocated
    std::size_t last = line;
    for (std::size_t i = line; i < l.text.size(); ++i)
        for (const auto& tok : tokens(l.text[i])) {
            s.x.push_back(unit * number(l, i + 1, tok, "value"));
            last = i + 1;
        }
    if (s.x.size() != std::size_t(npts))
        l.fail(last, "NPTS mismatch: line " + std::to_string(line) + " declares " +
                         std::to_string(std::size_t(npts)) + " points, the file holds " +
                         std::to_string(s.x.size()));
    return s;
}

Series read_knet(const std::filesystem::path& file) {
    const Lines l = read_lines(file);
    constexpr std::size_t kHeader = 17;
    if (l.text.size() <= kHeader)
        l.fail(l.text.size(), "K-NET header is 17 lines and data follow; the file ends here");
    // Label in columns 1-18, value from column 19 (NIED format description).
    auto value = [&](std::size_t line, const char* label) {
        const std::string& s = l.text[line - 1];
        if (upper(s.substr(0, 18)).find(upper(label)) != 0)
            l.fail(line, std::string("expected the label '") + label + "', found '" +
                             trim(s.substr(0, 18)) + "'");
        return s.size() > 18 ? trim(s.substr(18)) : std::string();
    };
    value(1, "Origin Time");
    std::string freq = value(11, "Sampling Freq");
    if (const auto p = upper(freq).find("HZ"); p != std::string::npos) freq = freq.substr(0, p);
    const double fs = number(l, 11, trim(freq), "sampling frequency");
    if (!(fs > 0)) l.fail(11, "sampling frequency must be positive");
    // Scale Factor like 3920(gal)/6182761: gal per count = 3920 / 6182761.
    const std::string sf = value(14, "Scale Factor");
    const auto open = sf.find('('),
               slash = sf.find('/', sf.find(')') == std::string::npos ? 0 : sf.find(')'));
    if (open == std::string::npos || slash == std::string::npos ||
        upper(sf).find("(GAL)") == std::string::npos)
        l.fail(14, "scale factor '" + sf + "' is not of the form NUM(gal)/DEN");
    const double num = number(l, 14, trim(sf.substr(0, open)), "scale numerator");
    const double den = number(l, 14, trim(sf.substr(slash + 1)), "scale denominator");
    if (den == 0) l.fail(14, "scale denominator is zero");

    Series s{1.0 / fs, {}};
    const double gal_per_count = num / den;
    for (std::size_t i = kHeader; i < l.text.size(); ++i)
        for (const auto& tok : tokens(l.text[i])) {
            const double c = number(l, i + 1, tok, "count");
            if (c != std::floor(c)) l.fail(i + 1, "count '" + tok + "' is not an integer");
            s.x.push_back(0.01 * gal_per_count * c);
        }
    if (s.x.empty()) l.fail(kHeader + 1, "no data after the header");
    remove_mean(s.x);  // counts carry the logger's offset
    return s;
}

Series read_csv(const std::filesystem::path& file, Units units, int column) {
    const Lines l = read_lines(file);
    std::vector<double> t;
    std::vector<std::size_t> at;
    Series s;
    bool header_allowed = true;
    std::size_t width = 0;  // columns of the first data row
    for (std::size_t i = 0; i < l.text.size(); ++i) {
        const std::string line = trim(l.text[i]);
        if (line.empty() || line[0] == '#') continue;
        const auto tok = tokens(line);
        double tv, av;
        if (header_allowed && !tok.empty() && !to_number(tok[0], tv)) {  // e.g. "time_s,acc"
            header_allowed = false;
            continue;
        }
        header_allowed = false;
        if (column < 2 && tok.size() != 2)
            l.fail(i + 1,
                   "expected 2 columns (time, acceleration; set column = N to read column "
                   "N of a file with several components), found " +
                       std::to_string(tok.size()));
        if (column >= 2 &&
            (tok.size() < static_cast<std::size_t>(column) || (!at.empty() && tok.size() != width)))
            l.fail(i + 1, "column = " + std::to_string(column) + ": this row has " +
                              std::to_string(tok.size()) + " columns" +
                              (at.empty() ? "" : ", the first " + std::to_string(width)));
        if (at.empty()) width = tok.size();
        tv = number(l, i + 1, tok[0], "time");
        av = number(l, i + 1, tok[column >= 2 ? column - 1 : 1], "acceleration");
        t.push_back(tv), s.x.push_back(av * to_si(units)), at.push_back(i + 1);
    }
    if (s.x.empty()) l.fail("empty file (no data rows)");
    if (s.x.size() < 2) l.fail(at[0], "one data row: a time step needs at least two");
    s.dt = (t.back() - t.front()) / double(t.size() - 1);
    if (!(s.dt > 0) || !(t[1] > t[0])) l.fail(at[1], "time does not increase");
    // Printed times are rounded, so the step is the mean one; a step 5 % off the first one, or a
    // time half a step off the uniform grid, is a missing, repeated or irregular sample.
    const double first = t[1] - t[0];
    for (std::size_t k = 1; k < t.size(); ++k) {
        const double step = t[k] - t[k - 1], expect = t.front() + double(k) * s.dt;
        if (std::abs(step - first) > 0.05 * first || std::abs(t[k] - expect) > 0.5 * s.dt)
            l.fail(at[k], "non-uniform dt: step " + num_text(step) + " s to time " +
                              num_text(t[k]) + " s, after a first step of " + num_text(first) +
                              " s (resample the record to a constant step)");
    }
    return s;
}

Series read_record(const std::filesystem::path& file, Format format, Units csv_units,
                   int csv_column) {
    if (format == Format::automatic) format = detect_format(file);
    switch (format) {
        case Format::peer_at2:
            return read_peer_at2(file);
        case Format::knet:
            return read_knet(file);
        default:
            return read_csv(file, csv_units, csv_column);
    }
}

// ---------------------------------------------------------------- processing

double peak_abs(std::span<const double> x) {
    double m = 0;
    for (double v : x) m = std::max(m, std::abs(v));
    return m;
}

void scale(std::vector<double>& x, double factor) {
    for (double& v : x) v *= factor;
}

void scale_to_peak(std::vector<double>& x, double target) {
    if (const double p = peak_abs(x); p > 0) scale(x, target / p);
}

void remove_mean(std::vector<double>& x) {
    if (x.empty()) return;
    double m = 0;
    for (double v : x) m += v;
    m /= double(x.size());
    for (double& v : x) v -= m;
}

void cosine_taper(std::vector<double>& x, double dt, double seconds) {
    std::size_t m = std::size_t(std::lround(seconds / dt));
    m = std::min(m, x.size() / 2);
    for (std::size_t k = 0; k < m; ++k) {
        const double w = 0.5 * (1 - std::cos(pi * double(k) / double(m)));  // Tukey 1967 window
        x[k] *= w;
        x[x.size() - 1 - k] *= w;
    }
}

std::vector<Biquad> butterworth_highpass(double corner_hz, double dt, int order) {
    if (!(corner_hz > 0) || !(corner_hz < 0.5 / dt))
        throw InputError("high-pass corner " + num_text(corner_hz) + " Hz must lie in (0, " +
                         num_text(0.5 / dt) +
                         ") Hz, below the Nyquist frequency of dt = " + num_text(dt) + " s");
    if (order < 1)
        throw InputError("high-pass order " + std::to_string(order) + " must be at least 1");
    // Bilinear transform with pre-warping (Oppenheim & Schafer 2010, sec. 7.1.2).
    const double K = std::tan(pi * corner_hz * dt);
    std::vector<Biquad> s;
    for (int k = 1; k <= order / 2; ++k) {
        // Butterworth pole pair at angle pi(N+1-2k)/(2N) from the negative real axis (Butterworth
        // 1930).
        const double inv_q = 2 * std::cos(pi * (order + 1 - 2 * k) / (2.0 * order));
        const double n = 1 / (1 + K * inv_q + K * K);
        s.push_back({n, -2 * n, n, 2 * (K * K - 1) * n, (1 - K * inv_q + K * K) * n});
    }
    if (order % 2) s.push_back({1 / (1 + K), -1 / (1 + K), 0, (K - 1) / (K + 1), 0});
    return s;
}

std::vector<Biquad> butterworth_lowpass(double corner_hz, double dt, int order) {
    if (!(corner_hz > 0) || !(corner_hz < 0.5 / dt))
        throw InputError("low-pass corner " + num_text(corner_hz) + " Hz must lie in (0, " +
                         num_text(0.5 / dt) +
                         ") Hz, below the Nyquist frequency of dt = " + num_text(dt) + " s");
    // The same bilinear transform as the high-pass, with the low-pass prototype.
    const double K = std::tan(pi * corner_hz * dt), K2 = K * K;
    std::vector<Biquad> s;
    for (int k = 1; k <= order / 2; ++k) {
        const double inv_q = 2 * std::cos(pi * (order + 1 - 2 * k) / (2.0 * order));
        const double n = 1 / (1 + K * inv_q + K2);
        s.push_back({K2 * n, 2 * K2 * n, K2 * n, 2 * (K2 - 1) * n, (1 - K * inv_q + K2) * n});
    }
    if (order % 2) s.push_back({K / (1 + K), K / (1 + K), 0, (K - 1) / (K + 1), 0});
    return s;
}

void lowpass_zero_phase(std::vector<double>& x, double dt, double corner_hz, int order) {
    if (x.empty()) return;
    const auto sections = butterworth_lowpass(corner_hz, dt, order);
    const std::size_t pad = std::size_t(std::ceil(1.5 * order / (corner_hz * dt)));
    std::vector<double> y(pad + x.size() + pad);
    std::fill(y.begin(), y.begin() + std::ptrdiff_t(pad), x.front());
    std::copy(x.begin(), x.end(), y.begin() + std::ptrdiff_t(pad));
    std::fill(y.begin() + std::ptrdiff_t(pad + x.size()), y.end(), x.back());
    filter(sections, y);
    std::reverse(y.begin(), y.end());
    filter(sections, y);
    std::reverse(y.begin(), y.end());
    std::copy(y.begin() + std::ptrdiff_t(pad), y.begin() + std::ptrdiff_t(pad + x.size()),
              x.begin());
}

void filter(std::span<const Biquad> sections, std::vector<double>& x) {
    for (const Biquad& f : sections) {
        double z1 = 0, z2 = 0;  // transposed direct form II
        for (double& v : x) {
            const double y = f.b0 * v + z1;
            z1 = f.b1 * v - f.a1 * y + z2;
            z2 = f.b2 * v - f.a2 * y;
            v = y;
        }
    }
}

void highpass_zero_phase(std::vector<double>& x, double dt, double corner_hz, int order) {
    const auto sections = butterworth_highpass(corner_hz, dt, order);
    // Zero pads of 1.5 n / fc in all (Boore 2005, BSSA 95:745) hold the acausal filter's
    // transients.
    const double pad_samples = std::ceil(0.75 * order / (corner_hz * dt));
    if (!(pad_samples <= 1e7))
        throw InputError("high-pass corner " + num_text(corner_hz) + " Hz at dt = " + num_text(dt) +
                         " s needs zero pads of " + num_text(pad_samples) +
                         " samples (more than 1e7); raise the corner or resample the record");
    const std::size_t pad = std::size_t(pad_samples);
    std::vector<double> y(pad + x.size() + pad, 0.0);
    std::copy(x.begin(), x.end(), y.begin() + std::ptrdiff_t(pad));
    filter(sections, y);
    std::reverse(y.begin(), y.end());
    filter(sections, y);
    std::reverse(y.begin(), y.end());
    std::copy(y.begin() + std::ptrdiff_t(pad), y.begin() + std::ptrdiff_t(pad + x.size()),
              x.begin());
}

namespace {
// Second derivative of (t/T)^j: the acceleration term of one polynomial basis function.
double basis_acc(int j, double t, double T) {
    return j * (j - 1) * std::pow(t / T, j - 2) / (T * T);
}
}  // namespace

void detrend_polynomial(std::vector<double>& acc, double dt) {
    // Ancheta et al. 2013 (PEER 2013/03, NGA-West2): u_fit = sum_{j=2..6} c_j (t/T)^j, least
    // squares on the displacement. Two choices of ours: the basis is integrated by the same scheme
    // as the record, so the fitted curve is removed exactly from the displacement the engine
    // sees; and the fit is constrained to the final u and v (Lagrange multipliers), so the
    // corrected record ends at rest where it started instead of near it.
    constexpr int kLo = 2, kHi = 6, kN = kHi - kLo + 1, kM = kN + 2;
    const std::size_t n = acc.size();
    if (n < std::size_t(kN)) return;
    const double T = double(n) * dt;
    const Kinematics rec = integrate({dt, acc});
    std::array<Kinematics, kN> b;
    for (int j = kLo; j <= kHi; ++j) {
        Series s{dt, std::vector<double>(n)};
        for (std::size_t k = 0; k < n; ++k) s.x[k] = basis_acc(j, double(k) * dt, T);
        b[j - kLo] = integrate(s);
    }
    // KKT system [B'B C'; C 0] [c; lambda] = [B'u; d] with C the final u and v of the basis.
    Eigen::Matrix<double, kM, kM> m = Eigen::Matrix<double, kM, kM>::Zero();
    Eigen::Matrix<double, kM, 1> r = Eigen::Matrix<double, kM, 1>::Zero();
    for (std::size_t k = 0; k < rec.u.size(); ++k)
        for (int i = 0; i < kN; ++i) {
            r(i) += b[i].u[k] * rec.u[k];
            for (int j = 0; j < kN; ++j) m(i, j) += b[i].u[k] * b[j].u[k];
        }
    for (int i = 0; i < kN; ++i) {
        m(kN, i) = m(i, kN) = b[i].u.back();
        m(kN + 1, i) = m(i, kN + 1) = b[i].v.back() * T;  // times T: rows of one magnitude
    }
    r(kN) = rec.u.back();
    r(kN + 1) = rec.v.back() * T;
    // The KKT matrix is symmetric but indefinite: LU with full pivoting (Eigen), and no
    // correction at all when it is singular (a record too short to fit).
    const Eigen::FullPivLU<Eigen::Matrix<double, kM, kM>> lu(m);
    if (!lu.isInvertible()) return;
    const Eigen::Matrix<double, kM, 1> c = lu.solve(r);
    for (std::size_t k = 0; k < n; ++k)
        for (int j = kLo; j <= kHi; ++j) acc[k] -= c(j - kLo) * basis_acc(j, double(k) * dt, T);
}

Baseline parse_baseline(const std::string& name) {
    if (name == "none") return Baseline::none;
    if (name == "mean") return Baseline::mean;
    if (name == "highpass") return Baseline::highpass;
    if (name == "full") return Baseline::full;
    throw InputError("baseline = \"" + name + "\": valid are none, mean, highpass, full");
}

void correct(std::vector<double>& acc, double dt, const Correction& c) {
    // VERIFICATION C.13: pre-event mean, zero-phase high-pass, then the polynomial fit. For
    // "full" the polynomial also runs before the filter: a long-period trend left in the record
    // becomes, through the zero-padded filter, edge transients of the filter's own period that
    // the polynomial cannot fit afterwards (displacement drift of 2.9 % of PGD per second on a
    // record with 5 % long-period noise, 0.1 % with the fit done first).
    if (c.baseline != Baseline::none) remove_mean(acc);
    if (c.taper_s > 0) cosine_taper(acc, dt, c.taper_s);
    if (c.baseline == Baseline::full) detrend_polynomial(acc, dt);
    if (c.baseline == Baseline::highpass || c.baseline == Baseline::full)
        highpass_zero_phase(acc, dt, c.highpass_hz, c.highpass_order);
    if (c.baseline == Baseline::full) detrend_polynomial(acc, dt);
}

// ---------------------------------------------------------------- integration and sampling

Kinematics integrate(const Series& acc) {
    Kinematics k;
    k.dt = acc.dt;
    k.a = acc.x;
    k.a.push_back(0.0);
    k.v.assign(k.a.size(), 0.0);
    k.u.assign(k.a.size(), 0.0);
    for (std::size_t i = 0; i + 1 < k.a.size(); ++i) {
        k.v[i + 1] = k.v[i] + acc.dt * k.a[i];      // kick, as the engine's symplectic Euler
        k.u[i + 1] = k.u[i] + acc.dt * k.v[i + 1];  // then drift with the new velocity
    }
    return k;
}

double interpolate(std::span<const double> x, double dt, double t) {
    if (x.empty()) return 0;
    const double s = std::clamp(t / dt, 0.0, double(x.size() - 1));
    const std::size_t i = std::min(std::size_t(s), x.size() - 1);
    if (i + 1 >= x.size()) return x.back();
    const double w = s - double(i);
    return (1 - w) * x[i] + w * x[i + 1];
}

int parse_axis(const std::string& name) {
    if (name == "horizontal") return 0;
    if (name == "vertical") return kDim - 1;
    throw InputError("direction = \"" + name + "\": valid are horizontal, vertical");
}

Vec along(int axis, double value) {
    Vec v{};
    v[std::size_t(axis)] = value;
    return v;
}

BaseMotion Track::at(double t) const {
    const double tau = t - start;
    if (tau < 0 || k.a.empty()) return {};
    if (tau >= k.duration()) return {Vec{}, Vec{}, along(axis, k.u.back())};
    return {along(axis, interpolate(k.a, k.dt, tau)), along(axis, interpolate(k.v, k.dt, tau)),
            along(axis, interpolate(k.u, k.dt, tau))};
}

State1 integrate_sines(std::span<const Sine> terms, double tau0, double v0, double u0, double tau) {
    const double h = tau - tau0;
    State1 s{0, v0, u0 + v0 * h};
    for (const Sine& f : terms) {
        if (std::abs(f.omega) * std::max(std::abs(h), 1.0) < 1e-12) {  // a constant term
            const double c = f.c * std::sin(f.phase);
            s.a += c, s.v += c * h, s.u += 0.5 * c * h * h;
            continue;
        }
        // Integrals of c sin(w t + p) from tau0: -c/w [cos]_tau0^tau and its integral.
        const double p0 = f.omega * tau0 + f.phase, p = f.omega * tau + f.phase, q = f.c / f.omega;
        s.a += f.c * std::sin(p);
        s.v -= q * (std::cos(p) - std::cos(p0));
        s.u -= q * ((std::sin(p) - std::sin(p0)) / f.omega - h * std::cos(p0));
    }
    return s;
}

}  // namespace seisph::motion

namespace seisph::motion {

InputMotion sample_input(std::span<const AppliedMotion> stages) {
    InputMotion in;
    std::vector<AppliedMotion> live;
    for (const AppliedMotion& s : stages)
        if (s.motion && s.t_end > s.t_begin) live.push_back(s);
    if (live.empty()) return in;
    const auto add = [&](const AppliedMotion& s, double t) {
        const BaseMotion b = s.motion->at(t);
        in.ax.push_back(b.acc[0]);
        in.ay.push_back(b.acc[kDim - 1]);
    };
    const SampleGrid g = live.front().motion->sample_grid();
    if (live.size() == 1 && g.dt > 0) {
        // The record's own samples inside the stage: k from the first at or after t_begin.
        const AppliedMotion& s = live.front();
        const double k0 = std::ceil((s.t_begin - g.origin) / g.dt - 1e-9);
        const double first = std::max(0.0, k0);
        in.t0 = g.origin + first * g.dt, in.dt = g.dt;
        for (double k = first; g.origin + k * g.dt <= s.t_end * (1 + 1e-15); k += 1)
            add(s, g.origin + k * g.dt);
        char b[96];
        std::snprintf(b, sizeof b, "the motion's own samples (dt = %g s)", g.dt);
        in.grid = b;
        return in;
    }
    in.t0 = live.front().t_begin, in.dt = kAnalyticInputDt;
    const double t_end = live.back().t_end;
    std::size_t j = 0;
    for (std::size_t k = 0;; ++k) {
        const double t = in.t0 + static_cast<double>(k) * in.dt;
        if (t > t_end * (1 + 1e-15)) break;
        while (j + 1 < live.size() && t > live[j].t_end) ++j;
        if (t >= live[j].t_begin && t <= live[j].t_end)
            add(live[j], t);
        else
            in.ax.push_back(0.0), in.ay.push_back(0.0);
    }
    char b[96];
    std::snprintf(b, sizeof b, "every %g s (analytic motion)", kAnalyticInputDt);
    in.grid = b;
    return in;
}

}  // namespace seisph::motion

namespace seisph::motion {

Series resample_uniform(std::span<const double> t, std::span<const double> x) {
    Series s;
    s.dt = t.size() > 1 ? (t.back() - t.front()) / static_cast<double>(t.size() - 1) : 0.0;
    s.x.resize(t.size());
    std::size_t j = 0;
    for (std::size_t k = 0; k < s.x.size(); ++k) {
        const double tk = t.front() + s.dt * static_cast<double>(k);
        while (j + 2 < t.size() && t[j + 1] < tk) ++j;
        if (j + 1 >= t.size()) {
            s.x[k] = x[j];
            continue;
        }
        const double w =
            t[j + 1] > t[j] ? std::clamp((tk - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0) : 0.0;
        s.x[k] = (1 - w) * x[j] + w * x[j + 1];
    }
    return s;
}

Series acceleration_from_velocity(std::span<const double> t, std::span<const double> v,
                                  double lowpass_hz) {
    Series a;
    if (t.size() < 3) return a;
    const double dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
    if (!(dt > 0)) return a;
    std::vector<double> u = resample_uniform(t, v).x;
    if (lowpass_hz > 0 && lowpass_hz < 0.5 / dt) lowpass_zero_phase(u, dt, lowpass_hz, 4);
    a.dt = dt;
    a.x.resize(u.size() - 1);
    for (std::size_t k = 1; k < u.size(); ++k) a.x[k - 1] = (u[k] - u[k - 1]) / dt;
    return a;
}

double peak_acceleration(std::span<const double> t, std::span<const double> v, double lowpass_hz) {
    return peak_abs(acceleration_from_velocity(t, v, lowpass_hz).x);
}

}  // namespace seisph::motion

namespace seisph::motion {

BaseMotion SumOfMotions::at(double t) const {
    BaseMotion sum;
    for (const GroundMotion* m : parts_) {
        const BaseMotion b = m->at(t);
        for (int d = 0; d < kDim; ++d)
            sum.acc[d] += b.acc[d], sum.vel[d] += b.vel[d], sum.disp[d] += b.disp[d];
    }
    return sum;
}

SampleGrid SumOfMotions::sample_grid() const {
    if (parts_.empty()) return {};
    const SampleGrid g = parts_.front()->sample_grid();
    for (const GroundMotion* m : parts_) {
        const SampleGrid h = m->sample_grid();
        if (!(h.dt > 0) || h.dt != g.dt || h.origin != g.origin) return {};
    }
    return g;
}

}  // namespace seisph::motion
