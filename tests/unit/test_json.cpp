#include <doctest/doctest.h>

#include <cmath>

#include "seisph/errors.hpp"
#include "seisph/json.hpp"

using namespace seisph;

TEST_CASE("JSON writer: nesting, escapes, and no NaN in the output") {
    Json j = Json::object();
    j["a"] = 1;
    j["b"]["c"] = "x\"y";
    j["n"] = NAN;
    j["list"] = Json(Json::Array{1.5, "s", true});
    const std::string s = j.dump(0);
    CHECK(s == R"({"a": 1,"b": {"c": "x\"y"},"n": null,"list": [1.5,"s",true]})");
}

TEST_CASE("JSON reader: what the writer wrote reads back, paths and kinds") {
    Json j = Json::object();
    j["status"] = "ok";
    j["metrics"]["slip_surface"]["iou"] = 0.75;
    j["metrics"]["sliding_volume_m3"]["0.1"] = 58.7;
    j["metrics"]["sliding_volume_m3"]["0.4"] = 10.25;
    j["list"] = Json(Json::Array{1.5, "s\n\"q\"", false, Json()});
    const Json r = parse_json_text(j.dump(), "test");
    CHECK(r.dump() == j.dump());
    REQUIRE(r.get("status"));
    REQUIRE(r.get("status")->string());
    CHECK(*r.get("status")->string() == "ok");
    CHECK(r.number_at("metrics.slip_surface.iou") == 0.75);
    CHECK(std::isnan(r.number_at("metrics.slip_surface.missing")));
    CHECK(std::isnan(r.number_at("status")));  // a string is not a number
    CHECK(r.at("metrics.nothing.deeper") == nullptr);
    const Json::Object* v = r.at("metrics.sliding_volume_m3")->members();
    REQUIRE(v);
    REQUIRE(v->size() == 2);
    CHECK((*v)[0].first == "0.1");  // key order kept
    CHECK((*v)[1].second.number() == 10.25);
    CHECK(r.get("list")->members() == nullptr);
    CHECK(json_top_string(j.dump(), "status") == "ok");
}

TEST_CASE("JSON reader: malformed text is an input error naming the file") {
    for (const char* bad : {"", "{", "{\"a\" 1}", "[1,]", "{\"a\": tru}", "{\"a\": 1} x", "\"open",
                            "{\"a\": \"\\uzzzz\"}", "{\"a\": \"\\u12\"}"}) {
        CAPTURE(bad);
        try {
            (void)parse_json_text(bad, "runs/x/summary.json");
            FAIL("accepted");
        } catch (const InputError& e) {  // exit 2 through the CLI
            CHECK(std::string(e.what()).find("runs/x/summary.json") != std::string::npos);
        }
    }
}

TEST_CASE("JSON numbers: ten significant digits, and a written text writes itself again") {
    CHECK(Json(0.1 + 0.2).dump() == "0.3");
    CHECK(Json(12.0).dump() == "12");
    CHECK(Json(1.0e20).dump() == "1e+20");
    // Rounded to ten digits the value is integral: written as that integer (found by
    // fuzz_read_json: "2.444444444e+12" read back and was written as "2444444444000").
    CHECK(Json(2444444444444.4444).dump() == "2444444444000");
    for (double v :
         {2444444444444.4444, 0.1 + 0.2, -1.5e-300, 123456789.123456789, 9.99999999999e14}) {
        CAPTURE(v);
        const std::string once = Json(v).dump();
        CHECK(parse_json_text(once, "t").dump() == once);
    }
}

TEST_CASE("JSON reader: a summary cut short after its status still gives it, depth is bounded") {
    const std::string full = R"({"status": "interrupted", "sim_time_s": 12.5, "metrics": {"a": 1}})";
    CHECK(json_top_string(full, "status") == "interrupted");
    CHECK(json_top_string(full.substr(0, full.find("sim_time_s") + 4), "status") == "interrupted");
    CHECK(json_top_string(R"({"metrics": {"status": "nested"}, "status": "ok"})", "status") == "ok");
    CHECK(json_top_string(R"({"status": 3})", "status").empty());  // not a string
    CHECK(json_top_string("[1, 2]", "status").empty());            // not an object
    CHECK_THROWS_AS(json_top_string(R"({"a": tru, "status": "ok"})", "status"), InputError);
    // nesting: 64 levels read, 65 are refused (the document's destructor recurses)
    auto nest = [](int n) { return std::string(n, '[') + std::string(n, ']'); };
    CHECK_NOTHROW((void)parse_json_text(nest(64), "t"));
    CHECK_THROWS_AS((void)parse_json_text(nest(65), "t"), InputError);
    CHECK_THROWS_AS((void)parse_json_text(nest(100000), "t"), InputError);
    // UTF-8 escapes beyond ASCII read as UTF-8 (the writer writes UTF-8 as is)
    const Json u = parse_json_text(R"({"s": "caf\u00e9"})", "t");
    CHECK(*u.get("s")->string() == "caf\xc3\xa9");
    CHECK(parse_json_text(u.dump(), "t").dump() == u.dump());
}
