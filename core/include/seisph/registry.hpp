// Plugin registry: one per engine (no process-global list). It finds plugin libraries of its
// core's dimension (kDim) by name on a search path, loads them with Boost.DLL, checks their API
// version, and creates objects that keep their library loaded for as long as they live.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "seisph/params.hpp"
#include "seisph/plugin.hpp"

namespace seisph {

struct PluginDescriptor {
    PluginKind kind{};
    std::string name;
    std::string doc;
    std::vector<ParamSpec> params;
    std::filesystem::path library;  ///< empty for built-ins registered from C++
};

template <class T>
using Factory = std::function<std::unique_ptr<T>(const ParamValues&)>;

class Registry {
  public:
    Registry();
    ~Registry();
    Registry(const Registry&) = delete;
    Registry& operator=(const Registry&) = delete;

    // -- called by plugins from seisph_register_plugin
    void add_constitutive(std::string name, std::string doc, std::vector<ParamSpec> params,
                          Factory<ConstitutiveModel> make);
    void add_boundary(std::string name, std::string doc, std::vector<ParamSpec> params,
                      Factory<Boundary> make);
    void add_ground_motion(std::string name, std::string doc, std::vector<ParamSpec> params,
                           Factory<GroundMotion> make);

    // -- discovery and loading
    /// Search path, in order: explicit dirs (--plugin-path), then SEISPH_PLUGIN_PATH, then
    /// ../lib/seisph/plugins next to the running executable.
    void set_search_path(std::vector<std::filesystem::path> explicit_dirs);
    const std::vector<std::filesystem::path>& search_path() const { return path_; }
    /// Directories left out of the search path, and why (e.g. writable by other users).
    const std::vector<std::string>& warnings() const { return warnings_; }
    /// Names of all plugin libraries of this core's dimension on the search path
    /// (seisph_<name>.so in 2D, seisph_<name>.3d.so in 3D), without loading.
    std::vector<std::string> available() const;
    /// The names of plugins built for either dimension on the search path.
    std::vector<std::string> available_any_dimension() const;
    /// The dimensions (2, 3) that plugin `name` is built for on the search path, by its files.
    std::vector<int> dimensions(const std::string& name) const;
    /// Load the library of plugin `name` from the search path (no-op when loaded).
    /// Throws PluginError naming the valid plugins when there is none.
    void load(const std::string& name);
    /// Load one library file (used by load(); also by tests).
    void load_library(const std::filesystem::path& file);
    void load_all();

    bool has(const std::string& name) const;
    const PluginDescriptor& describe(const std::string& name) const;
    std::vector<const PluginDescriptor*> loaded() const;

    /// Validated params must match the plugin's declaration (see config.hpp).
    std::shared_ptr<ConstitutiveModel> make_constitutive(const std::string& name,
                                                         const ParamValues& params);
    std::shared_ptr<Boundary> make_boundary(const std::string& name, const ParamValues& params);
    std::shared_ptr<GroundMotion> make_ground_motion(const std::string& name,
                                                     const ParamValues& params);

  private:
    struct Entry;
    Entry& entry(const std::string& name, PluginKind kind);
    void add(PluginKind kind, std::string name, std::string doc, std::vector<ParamSpec> params,
             std::shared_ptr<void> factory);
    std::vector<std::filesystem::path> path_;
    std::vector<std::string> warnings_;
    std::map<std::string, std::unique_ptr<Entry>> entries_;
    std::map<std::string, std::filesystem::path> loaded_files_;
    struct Loading;
    Loading* loading_ = nullptr;  ///< set while a library's entry function runs
};

}  // namespace seisph
