// The one CSV module: how seisph reads CSV (a run's particles/final.csv, monitors.csv,
// input_motion.csv in post.cpp; the "csv" ground-motion records in motion.cpp), with one
// number parser for all of them, and how it writes every CSV file (csv::Writer). Files seisph
// writes never quote a field, so a line splits at its commas. Errors are InputErrors naming
// the file and the line.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace seisph::csv {

/// The number parser of every reader: an optional leading '+', then a decimal number with an
/// optional exponent (std::from_chars), the whole text consumed and finite; false otherwise
/// (v untouched).
bool parse_number(std::string_view s, double& v);

/// The fields of one line, split at commas; a trailing '\r' (a file written on Windows) dropped.
std::vector<std::string> split(const std::string& line);

/// `s` as a number; InputError "FILE:LINE: column COL: "s" is not a number" otherwise.
double number(const std::string& s, const std::filesystem::path& file, std::size_t line,
              const std::string& col);

/// Every line of `file`; InputError when it cannot be opened or is empty.
std::vector<std::string> read_lines(const std::filesystem::path& file);

/// Column name -> index of a header line's fields; a name twice is an error (rows are checked
/// against the header's width, which must then be the number of names).
std::map<std::string, std::size_t> header_columns(const std::vector<std::string>& cols,
                                                  const std::filesystem::path& file);

/// The index of column `name`; InputError naming the file when the header lacks it.
std::size_t need_column(const std::map<std::string, std::size_t>& h, const std::string& name,
                        const std::filesystem::path& file);

/// The fields of one data row; a row with fewer fields than the header's `columns` is an
/// error naming the file and line.
std::vector<std::string> row_fields(const std::string& line, std::size_t columns,
                                    const std::filesystem::path& file, std::size_t line_no);

/// The writer of every CSV file seisph writes (particles/final.csv, monitors.csv,
/// input_motion.csv, slip_surface.csv; study.csv and a study's other tables; bench.csv).
/// Fields are joined by commas and rows end in '\n'; no field is quoted (names hold no comma).
/// Each number is written in a named format, so a file's precision is stated where it is
/// written.
class Writer {
  public:
    /// A comment line, "# " + text (before the header).
    Writer& comment(std::string_view text);
    /// A text field as it is (a name, a status, a column of the header).
    Writer& text(std::string_view s);
    /// The shortest text that reads back as exactly v (std::to_chars): what `seisph post`
    /// reads back is what the run held in memory.
    Writer& exact(double v);
    /// printf's %.<digits>g (nan and inf as printf writes them).
    Writer& g(double v, int digits);
    /// printf's %.<digits>g, and an empty field for a value that is not finite (not
    /// available).
    Writer& g_or_blank(double v, int digits);
    /// printf's %.<decimals>f.
    Writer& fixed(double v, int decimals);
    Writer& integer(long long v);
    /// An empty field.
    Writer& blank();
    /// A row of text fields (e.g. the header), ended.
    Writer& row(const std::vector<std::string>& fields);
    /// End the row.
    Writer& end();
    void reserve(std::size_t bytes) { out_.reserve(bytes); }
    const std::string& str() const { return out_; }

  private:
    void separate();
    std::string out_;
    bool row_start_ = true;
};

}  // namespace seisph::csv
