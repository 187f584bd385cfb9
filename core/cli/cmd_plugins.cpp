// seisph plugins (DESIGN.md section 4).
#include <omp.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "seisph/bench.hpp"
#include "seisph/case.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/output.hpp"
#include "seisph/registry.hpp"

namespace fs = std::filesystem;

namespace seisph::cli {
namespace {

void print_param(std::ostream& os, const ParamSpec& p) {
    os << "  " << p.name << " (" << param_type_name(p.type);
    if (!p.unit.empty() && p.unit != "-") os << ", " << p.unit;
    os << ")";
    if (p.fallback)
        os << " default " << format_value(*p.fallback);
    else
        os << " required";
    if (auto r = p.range_text(); !r.empty()) os << ", range " << r;
    if (!p.choices.empty()) {
        os << ", one of";
        for (const auto& ch : p.choices) os << " " << ch;
    }
    os << "\n      " << p.doc << "\n";
}

// "2D, 3D": the dimensions a plugin is built for.
std::string dims_text(const std::vector<int>& dims) {
    std::string t;
    for (int d : dims) t.append(t.empty() ? "" : ", ").append(std::to_string(d) + "D");
    return t;
}

int cmd_plugins(const std::vector<std::string>& args) {
    std::string describe;
    bool json = false;
    int dimension = kDim;
    std::vector<std::string> paths;
    po::options_description opts("plugins");
    opts.add_options()("describe", po::value(&describe), "plugin name")(
        "json", po::bool_switch(&json), "JSON")("plugin-path", po::value(&paths)->composing(),
                                                "plugin directory")(
        "dimension", po::value(&dimension),
        "describe the plugins' builds for this dimension (2, default, or 3)");
    po::positional_options_description pos;
    parse(args, opts, pos);
    if (dimension != 2 && dimension != 3)
        throw InputError("--dimension " + std::to_string(dimension) + ": must be 2 or 3");
    if (dimension != kDim)  // the other core loads that dimension's builds
        throw DimensionError(dimension, "plugins --dimension " + std::to_string(dimension) +
                                            ": this is the " + std::to_string(kDim) + "D core");
    Registry registry;
    registry.set_search_path({paths.begin(), paths.end()});
    // what the search path leaves out, and why, as run says it
    for (const auto& w : registry.warnings()) std::cerr << "seisph: warning: " << w << "\n";
    std::vector<const PluginDescriptor*> list;
    if (!describe.empty()) {
        registry.load(describe);
        list.push_back(&registry.describe(describe));
    } else {
        registry.load_all();
        list = registry.loaded();
    }
    // plugins built for the other dimension only: listed by name (not loadable here)
    std::vector<std::string> other_only;
    if (describe.empty())
        for (const auto& n : registry.available_any_dimension())
            if (!registry.has(n)) other_only.push_back(n);
    if (json) {
        Json::Array arr;
        const auto dims_json = [&](const std::string& name) {
            Json::Array a;
            for (int d : registry.dimensions(name)) a.push_back(Json(double(d)));
            return Json(a);
        };
        for (const auto& n : other_only) {
            Json j = Json::object();
            j["name"] = n;
            j["dimensions"] = dims_json(n);
            arr.push_back(j);
        }
        for (const auto* d : list) {
            Json j = Json::object();
            j["name"] = d->name;
            j["dimensions"] = dims_json(d->name);
            j["kind"] = plugin_kind_name(d->kind);
            j["doc"] = d->doc;
            j["library"] = d->library.string();
            Json::Array ps;
            for (const auto& p : d->params) {
                Json pj = Json::object();
                pj["name"] = p.name;
                pj["type"] = param_type_name(p.type);
                pj["unit"] = p.unit;
                pj["default"] = p.fallback ? format_value(*p.fallback) : Json();
                pj["range"] = p.range_text();
                pj["doc"] = p.doc;
                ps.push_back(pj);
            }
            j["params"] = Json(ps);
            arr.push_back(j);
        }
        std::cout << Json(arr).dump() << "\n";
        return kExitOk;
    }
    for (const auto* d : list) {
        std::cout << d->name << "  [" << plugin_kind_name(d->kind) << "]  ("
                  << dims_text(registry.dimensions(d->name)) << ")  " << d->doc << "\n";
        if (!describe.empty()) {
            std::cout << "  library: " << d->library.string() << "\n  parameters:\n";
            for (const auto& p : d->params) print_param(std::cout, p);
        }
    }
    for (const auto& n : other_only)
        std::cout << n << "  (" << dims_text(registry.dimensions(n))
                  << " only: seisph plugins --dimension " << (kDim == 2 ? 3 : 2)
                  << " describes it)\n";
    return kExitOk;
}

}  // namespace
SEISPH_COMMAND("plugins", 30,
               "plugins [--describe NAME] [--json] [--dimension 2|3]\n"
               "                                       installed plugins, their parameters and "
               "dimensions",
               cmd_plugins);
}  // namespace seisph::cli
