// The one CSV module (csv.hpp): every reader of seisph's CSV files and of the CSV records, and
// the number parser they all use.
#include "seisph/csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "seisph/errors.hpp"

namespace seisph::csv {

bool parse_number(std::string_view s, double& v) {
    if (!s.empty() && s.front() == '+') {
        s.remove_prefix(1);
        if (!s.empty() && (s.front() == '+' || s.front() == '-')) return false;
    }
    if (s.empty()) return false;
    double x = 0;
    const char* end = s.data() + s.size();
    const auto [ptr, ec] = std::from_chars(s.data(), end, x);
    if (ec != std::errc() || ptr != end || !std::isfinite(x)) return false;
    v = x;
    return true;
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
        const auto comma = line.find(',', start);
        out.push_back(
            line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (!out.empty() && !out.back().empty() && out.back().back() == '\r') out.back().pop_back();
    return out;
}

double number(const std::string& s, const std::filesystem::path& file, std::size_t line,
              const std::string& col) {
    double v = 0;
    if (!parse_number(s, v))
        throw InputError(file.string() + ":" + std::to_string(line) + ": column " + col + ": \"" +
                         s + "\" is not a number");
    return v;
}

std::vector<std::string> read_lines(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw InputError(file.string() + ": cannot open (is this a finished run directory?)");
    std::vector<std::string> lines;
    std::string l;
    while (std::getline(in, l)) lines.push_back(l);
    if (lines.empty()) throw InputError(file.string() + ": empty file");
    return lines;
}

// Column name -> index. A name twice is an error: rows are checked against the header's width,
// which must then be the number of names.
std::map<std::string, std::size_t> header_columns(const std::vector<std::string>& cols,
                                                  const std::filesystem::path& file) {
    std::map<std::string, std::size_t> m;
    for (std::size_t i = 0; i < cols.size(); ++i)
        if (!m.emplace(cols[i], i).second)
            throw InputError(file.string() + ":1: the header has column '" + cols[i] + "' twice");
    return m;
}

std::size_t need_column(const std::map<std::string, std::size_t>& h, const std::string& name,
                        const std::filesystem::path& file) {
    const auto it = h.find(name);
    if (it == h.end())
        throw InputError(file.string() + ": the header has no column '" + name + "'");
    return it->second;
}


// The fields of one data row; a row shorter than the header is an error naming file and line.
std::vector<std::string> row_fields(const std::string& line, std::size_t columns,
                                           const std::filesystem::path& file, std::size_t line_no) {
    auto f = split(line);
    if (f.size() < columns)
        throw InputError(file.string() + ":" + std::to_string(line_no) + ": " +
                         std::to_string(f.size()) + " columns, the header has " +
                         std::to_string(columns));
    return f;
}

// ---- writing ---------------------------------------------------------------------------

void Writer::separate() {
    if (!row_start_) out_ += ',';
    row_start_ = false;
}

Writer& Writer::comment(std::string_view text) {
    out_.append("# ").append(text) += '\n';
    return *this;
}

Writer& Writer::text(std::string_view s) {
    separate();
    out_.append(s);
    return *this;
}

Writer& Writer::exact(double v) {
    separate();
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out_.append(buf, r.ptr);
    return *this;
}

Writer& Writer::g(double v, int digits) {
    separate();
    char buf[64];
    const int n = std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    out_.append(buf, static_cast<std::size_t>(n));
    return *this;
}

Writer& Writer::g_or_blank(double v, int digits) {
    if (!std::isfinite(v)) return blank();
    return g(v, digits);
}

Writer& Writer::fixed(double v, int decimals) {
    separate();
    char buf[400];  // %.f of 1e308 has 309 digits
    const int n = std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    out_.append(buf, static_cast<std::size_t>(std::min<int>(n, sizeof buf - 1)));
    return *this;
}

Writer& Writer::integer(long long v) {
    separate();
    out_.append(std::to_string(v));
    return *this;
}

Writer& Writer::blank() {
    separate();
    return *this;
}

Writer& Writer::row(const std::vector<std::string>& fields) {
    for (const auto& f : fields) text(f);
    return end();
}

Writer& Writer::end() {
    out_ += '\n';
    row_start_ = true;
    return *this;
}

}  // namespace seisph::csv
