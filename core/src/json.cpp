#include "seisph/json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <vector>

#include "seisph/errors.hpp"

namespace seisph {

Json& Json::operator[](const std::string& key) {
    if (!std::holds_alternative<Object>(v_)) v_ = Object{};
    auto& o = std::get<Object>(v_);
    for (auto& [k, v] : o)
        if (k == key) return v;
    o.emplace_back(key, Json{});
    return o.back().second;
}

void Json::push_back(Json j) {
    if (!std::holds_alternative<Array>(v_)) v_ = Array{};
    std::get<Array>(v_).push_back(std::move(j));
}

namespace {
void escape(std::string& out, const std::string& s) {
    out += '"';
    for (char c : s) {
        switch (c) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\t':
                out += "\\t";
                break;
            default:
                if (static_cast<unsigned char>(c) < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else
                    out += c;
        }
    }
    out += '"';
}
}  // namespace

void Json::write(std::string& out, int indent, int depth) const {
    const std::string pad(indent * (depth + 1), ' '), pad0(indent * depth, ' ');
    const char* nl = indent > 0 ? "\n" : "";
    if (std::holds_alternative<std::nullptr_t>(v_))
        out += "null";
    else if (auto* b = std::get_if<bool>(&v_))
        out += *b ? "true" : "false";
    else if (auto* d = std::get_if<double>(&v_)) {
        if (!std::isfinite(*d))
            out += "null";  // JSON has no NaN; a NaN never reaches a file as a number
        else {
            // Ten significant digits; integral values (also those the rounding makes integral)
            // in integer form, so that what is read back writes the same text again.
            double v = *d;
            char buf[32];
            if (v != std::floor(v) || std::abs(v) >= 1e15) {
                std::snprintf(buf, sizeof buf, "%.10g", v);
                v = std::strtod(buf, nullptr);
            }
            if (v == std::floor(v) && std::abs(v) < 1e15)
                out += std::to_string(static_cast<long long>(v));
            else
                out += buf;
        }
    } else if (auto* s = std::get_if<std::string>(&v_))
        escape(out, *s);
    else if (auto* a = std::get_if<Array>(&v_)) {
        if (a->empty()) {
            out += "[]";
            return;
        }
        out += "[";
        out += nl;
        for (std::size_t i = 0; i < a->size(); ++i) {
            out += pad;
            (*a)[i].write(out, indent, depth + 1);
            if (i + 1 < a->size()) out += ",";
            out += nl;
        }
        out += pad0 + "]";
    } else {
        const auto& o = std::get<Object>(v_);
        if (o.empty()) {
            out += "{}";
            return;
        }
        out += "{";
        out += nl;
        for (std::size_t i = 0; i < o.size(); ++i) {
            out += pad;
            escape(out, o[i].first);
            out += ": ";
            o[i].second.write(out, indent, depth + 1);
            if (i + 1 < o.size()) out += ",";
            out += nl;
        }
        out += pad0 + "}";
    }
}

const Json* Json::find(const std::string& key) const {
    if (auto* o = std::get_if<Object>(&v_)) {
        for (const auto& [k, v] : *o)
            if (k == key) return &v;
        for (const auto& [k, v] : *o)
            if (const Json* f = v.find(key)) return f;
    } else if (auto* a = std::get_if<Array>(&v_)) {
        for (const auto& v : *a)
            if (const Json* f = v.find(key)) return f;
    }
    return nullptr;
}

const Json* Json::get(const std::string& key) const {
    if (auto* o = std::get_if<Object>(&v_))
        for (const auto& [k, v] : *o)
            if (k == key) return &v;
    return nullptr;
}

const Json* Json::at(const std::string& path) const {
    const Json* v = this;
    std::size_t start = 0;
    for (;;) {
        const std::size_t dot = path.find('.', start);
        v = v->get(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
        if (!v || dot == std::string::npos) return v;
        start = dot + 1;
    }
}

double Json::number_at(const std::string& path) const {
    const Json* v = at(path);
    return v ? v->number() : NAN;
}

const std::string* Json::string() const {
    return std::get_if<std::string>(&v_);
}

const Json::Object* Json::members() const {
    return std::get_if<Object>(&v_);
}

const Json::Array* Json::array() const {
    return std::get_if<Array>(&v_);
}

double Json::number() const {
    if (auto* d = std::get_if<double>(&v_)) return *d;
    return NAN;
}

std::string Json::dump(int indent) const {
    std::string s;
    write(s, indent, 0);
    return s;
}

// ---------------------------------------------------------------- reading
// The text is read by nlohmann-json's SAX parser (Debian nlohmann-json3-dev, in this file
// only, so the header stays light); its events build the Json above directly. The writer
// stays ours: summary.json is reproduced byte for byte by `seisph post`, with our number
// format (ten significant digits, integral values as integers).

namespace {

constexpr int kMaxDepth = 64;  // a deeper text is refused (Json's destructor recurses)

// Builds a Json from the parser's events. `open` is the chain of containers being filled,
// outermost first; a container's parent is not touched while it is open, so the pointers
// stay valid.
struct JsonBuilder {
    using nj = nlohmann::json;
    const std::string& what;
    Json root;
    std::vector<Json*> open;
    std::string pending_key;
    bool have_root = false;

    explicit JsonBuilder(const std::string& w) : what(w) {}
    [[noreturn]] void fail(std::size_t at, const std::string& msg) const {
        throw InputError(what + ": malformed JSON at byte " + std::to_string(at) + ": " + msg);
    }
    Json& slot() {  // where the next value goes
        if (open.empty()) {
            have_root = true;
            return root;
        }
        Json& c = *open.back();
        if (c.members()) return c[pending_key];
        c.push_back(Json());
        return const_cast<Json&>(c.array()->back());  // c itself is not const
    }
    bool value(Json v) {
        slot() = std::move(v);
        return true;
    }
    bool begin(Json container) {
        if (static_cast<int>(open.size()) >= kMaxDepth)
            fail(0, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
        Json& s = slot();
        s = std::move(container);
        open.push_back(&s);
        return true;
    }

    bool null() { return value(Json()); }
    bool boolean(bool b) { return value(Json(b)); }
    bool number_integer(nj::number_integer_t v) { return value(Json(static_cast<double>(v))); }
    bool number_unsigned(nj::number_unsigned_t v) { return value(Json(static_cast<double>(v))); }
    bool number_float(nj::number_float_t v, const std::string&) { return value(Json(v)); }
    bool string(std::string& v) { return value(Json(std::move(v))); }
    bool binary(nj::binary_t&) { return value(Json()); }  // not produced from JSON text
    bool start_object(std::size_t) { return begin(Json::object()); }
    bool key(std::string& k) {
        pending_key = std::move(k);
        return true;
    }
    bool end_object() {
        open.pop_back();
        return true;
    }
    bool start_array(std::size_t) { return begin(Json(Json::Array{})); }
    bool end_array() {
        open.pop_back();
        return true;
    }
    bool parse_error(std::size_t at, const std::string&, const nlohmann::detail::exception& e) {
        fail(at, e.what());
    }
};

// Stops at the first top-level `key` whose value is a string; throws on malformed text before it.
struct TopStringSax {
    using nj = nlohmann::json;
    const std::string& wanted;
    std::string found;
    int depth = 0;
    bool pending = false, done = false;

    explicit TopStringSax(const std::string& k) : wanted(k) {}

    bool other() {  // any value other than a string
        pending = false;
        return depth > 0;  // a top level that is not an object: nothing to find
    }
    bool null() { return other(); }
    bool boolean(bool) { return other(); }
    bool number_integer(nj::number_integer_t) { return other(); }
    bool number_unsigned(nj::number_unsigned_t) { return other(); }
    bool number_float(nj::number_float_t, const std::string&) { return other(); }
    bool binary(nj::binary_t&) { return other(); }
    bool string(std::string& v) {
        if (pending && depth == 1) {
            found = std::move(v);
            done = true;
            return false;  // stop reading: the rest may be cut short
        }
        return other();
    }
    bool start_object(std::size_t) {
        pending = false;
        if (++depth > kMaxDepth) return false;
        return true;
    }
    bool end_object() { return --depth > 0; }
    bool start_array(std::size_t) {
        pending = false;
        if (depth == 0) return false;
        return ++depth <= kMaxDepth;
    }
    bool end_array() {
        --depth;
        return true;
    }
    bool key(std::string& k) {
        pending = depth == 1 && k == wanted;
        return true;
    }
    bool parse_error(std::size_t at, const std::string&, const nlohmann::detail::exception& e) {
        throw InputError(wanted + ": malformed JSON at byte " + std::to_string(at) + ": " +
                         e.what());
    }
};

}  // namespace

Json parse_json_text(const std::string& text, const std::string& what) {
    JsonBuilder b{what};
    nlohmann::json::sax_parse(text, &b);  // strict: trailing text is an error
    if (!b.have_root) b.fail(0, "no value");
    return std::move(b.root);
}

std::string json_top_string(const std::string& text, const std::string& key) {
    TopStringSax t{key};
    nlohmann::json::sax_parse(text, &t);
    return t.done ? t.found : "";
}

}  // namespace seisph
