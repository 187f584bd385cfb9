// csv.cpp: the one number parser of every reader, and the line and header helpers, against
// hand values and the messages a user sees.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "seisph/csv.hpp"
#include "seisph/errors.hpp"

using namespace seisph;

TEST_CASE("csv::parse_number: decimal numbers with an optional sign and exponent, nothing else") {
    struct Good {
        const char* text;
        double value;
    };
    for (const Good& g : {Good{"1.5", 1.5}, Good{"+2", 2.0}, Good{"-3e-2", -0.03},
                          Good{".5", 0.5}, Good{"1.", 1.0}, Good{"0.12345E-02", 0.12345e-2},
                          Good{"-0", 0.0}, Good{"6.02214076e23", 6.02214076e23}}) {
        CAPTURE(g.text);
        double v = -99;
        CHECK(csv::parse_number(g.text, v));
        CHECK(v == g.value);
    }
    // the shortest round trip of a double reads back as that double
    double v = 0;
    REQUIRE(csv::parse_number("0.30000000000000004", v));
    CHECK(v == 0.1 + 0.2);
    for (const char* bad : {"", "+", "-", "+-1", "++1", "1,0", " 1", "1 ", "nan", "inf", "-inf",
                            "0x10", "1e999", "1.0D+02", "abc", "1e", "--1"}) {
        CAPTURE(bad);
        double w = 42;
        CHECK_FALSE(csv::parse_number(bad, w));
        CHECK(w == 42);  // untouched
    }
}

TEST_CASE("csv: lines split at commas, a Windows line end dropped, and errors name file and line") {
    CHECK(csv::split("a,b,,c") == std::vector<std::string>{"a", "b", "", "c"});
    CHECK(csv::split("x,1.5\r") == std::vector<std::string>{"x", "1.5"});
    CHECK(csv::split("") == std::vector<std::string>{""});
    const auto h = csv::header_columns({"time_s", "ax_m_s2"}, "input_motion.csv");
    CHECK(csv::need_column(h, "ax_m_s2", "input_motion.csv") == 1);
    CHECK_THROWS_WITH_AS(csv::need_column(h, "ay_m_s2", "input_motion.csv"),
                         "input_motion.csv: the header has no column 'ay_m_s2'", InputError);
    CHECK_THROWS_WITH_AS(csv::header_columns({"a", "b", "a"}, "f.csv"),
                         "f.csv:1: the header has column 'a' twice", InputError);
    CHECK_THROWS_WITH_AS(csv::row_fields("1,2", 3, "f.csv", 7),
                         "f.csv:7: 2 columns, the header has 3", InputError);
    CHECK(csv::number("2.5", "f.csv", 3, "x") == 2.5);
    CHECK_THROWS_WITH_AS(csv::number("2,5", "f.csv", 3, "x"),
                         "f.csv:3: column x: \"2,5\" is not a number", InputError);
    CHECK_THROWS_AS(csv::read_lines("/nonexistent/seisph/f.csv"), InputError);
}

TEST_CASE("csv::Writer: fields joined by commas, numbers in their named formats") {
    csv::Writer w;
    w.comment("a comment").row({"a", "b", "c"});
    w.text("x").g(1.0 / 3.0, 7).g_or_blank(NAN, 6).end();
    w.blank().integer(-42).fixed(2.5, 4).end();
    w.g(NAN, 7).g(INFINITY, 7).g_or_blank(12345678.0, 6).end();
    CHECK(w.str() ==
          "# a comment\na,b,c\n"
          "x,0.3333333,\n"
          ",-42,2.5000\n"
          "nan,inf,1.23457e+07\n");
}

TEST_CASE("csv::Writer: exact numbers read back bit for bit through the one number parser") {
    // The run's files are what `seisph post` recomputes from: a written double must parse
    // back to the same bits (std::to_chars' shortest round trip).
    const std::vector<double> values = {0.1,     1.0 / 3.0, -2.5e-300, 6.02214076e23,
                                        1e-310, 123456789.125, -0.0, 9.80665};
    csv::Writer w;
    for (double v : values) w.exact(v);
    w.end();
    const auto fields = csv::split(w.str().substr(0, w.str().size() - 1));
    REQUIRE(fields.size() == values.size());
    for (std::size_t k = 0; k < values.size(); ++k) {
        double back = 0;
        REQUIRE(csv::parse_number(fields[k], back));
        CHECK(std::memcmp(&back, &values[k], sizeof back) == 0);
    }
}
