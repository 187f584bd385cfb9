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

int cmd_plugins(const std::vector<std::string>& args) {
    std::string describe;
    bool json = false;
    std::vector<std::string> paths;
    po::options_description opts("plugins");
    opts.add_options()("describe", po::value(&describe), "plugin name")(
        "json", po::bool_switch(&json), "JSON")("plugin-path", po::value(&paths)->composing(),
                                                "plugin directory");
    po::positional_options_description pos;
    parse(args, opts, pos);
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
    if (json) {
        Json::Array arr;
        for (const auto* d : list) {
            Json j = Json::object();
            j["name"] = d->name;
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
        std::cout << d->name << "  [" << plugin_kind_name(d->kind) << "]  " << d->doc << "\n";
        if (!describe.empty()) {
            std::cout << "  library: " << d->library.string() << "\n  parameters:\n";
            for (const auto& p : d->params) print_param(std::cout, p);
        }
    }
    return kExitOk;
}

}  // namespace
SEISPH_COMMAND("plugins", 30,
               "plugins [--describe NAME] [--json]     installed plugins and their parameters",
               cmd_plugins);
}  // namespace seisph::cli
