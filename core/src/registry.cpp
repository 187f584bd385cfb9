#include "seisph/registry.hpp"

#include <elf.h>
#include <sys/stat.h>

#include <algorithm>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "seisph/errors.hpp"

namespace fs = std::filesystem;

namespace seisph {

const char* plugin_kind_name(PluginKind k) {
    switch (k) {
        case PluginKind::constitutive:
            return "constitutive";
        case PluginKind::boundary:
            return "boundary";
        case PluginKind::ground_motion:
            return "ground_motion";
    }
    return "?";
}

namespace {
constexpr const char* kPrefix = "seisph_";
// One plugin's builds: seisph_<name>.so for 2D, seisph_<name>.3d.so for 3D, side by side.
std::string suffix_of(int dim) {
    return dim == 2 ? ".so" : ".3d.so";
}
const std::string kSuffix = suffix_of(kDim);
constexpr int kOtherDim = kDim == 2 ? 3 : 2;

// The plugin name of a library file of dimension `dim`, "" when the file is not one.
std::string plugin_name_of(const fs::path& file, int dim = kDim) {
    const std::string f = file.filename().string();
    const std::string suffix = suffix_of(dim);
    const std::size_t pre = std::string(kPrefix).size();
    if (f.size() <= pre + suffix.size() || f.rfind(kPrefix, 0) != 0 ||
        f.substr(f.size() - suffix.size()) != suffix)
        return "";
    std::string name = f.substr(pre, f.size() - pre - suffix.size());
    if (dim == 2 && name.ends_with(".3d")) return "";  // seisph_<name>.3d.so is a 3D build
    return name;
}
// dlopen maps a library's segments as its headers describe them: a truncated file (a copy or
// a build cut short) maps pages past its end, and touching them is SIGBUS, not an error. So
// the ELF header, the program and section header tables and every loaded segment are checked
// against the file's size before it is handed to the loader.
void validate_elf(const fs::path& file) {
    const auto refuse = [&](const std::string& why) {
        throw PluginError("plugin library " + file.string() + " is not a loadable library: " + why +
                          " (rebuild or reinstall it, or remove it from the search path)");
    };
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    if (ec) refuse("cannot read its size: " + ec.message());
    std::ifstream in(file, std::ios::binary);
    if (!in) refuse("cannot open it");
    Elf64_Ehdr eh{};
    in.read(reinterpret_cast<char*>(&eh), sizeof eh);
    if (std::size_t(in.gcount()) < SELFMAG || std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0)
        refuse("not an ELF file (no ELF magic at its start)");
    if (size < sizeof eh) refuse(std::to_string(size) + " bytes, shorter than an ELF header");
    if (eh.e_ident[EI_CLASS] != ELFCLASS64) refuse("not a 64-bit ELF file");
    if (eh.e_ident[EI_DATA] != ELFDATA2LSB) refuse("not a little-endian ELF file");
    if (eh.e_type != ET_DYN)
        refuse("not a shared library (ELF type " + std::to_string(eh.e_type) + ")");
#if defined(__x86_64__)
    if (eh.e_machine != EM_X86_64)
        refuse("built for another machine (ELF machine " + std::to_string(eh.e_machine) + ")");
#elif defined(__aarch64__)
    if (eh.e_machine != EM_AARCH64)
        refuse("built for another machine (ELF machine " + std::to_string(eh.e_machine) + ")");
#endif
    const auto within = [&](std::uint64_t off, std::uint64_t len) {
        return off <= size && len <= size - off;
    };
    const std::string of_size = " of its " + std::to_string(size) + " bytes (truncated?)";
    if (eh.e_phentsize != sizeof(Elf64_Phdr) || eh.e_phnum == 0 ||
        !within(eh.e_phoff, std::uint64_t(eh.e_phnum) * eh.e_phentsize))
        refuse("its program header table lies outside the file" + of_size);
    if (eh.e_shnum > 0 && (eh.e_shentsize != sizeof(Elf64_Shdr) ||
                           !within(eh.e_shoff, std::uint64_t(eh.e_shnum) * eh.e_shentsize)))
        refuse("its section header table (" + std::to_string(eh.e_shnum) + " entries at byte " +
               std::to_string(eh.e_shoff) + ") lies outside the file" + of_size);
    in.seekg(std::streamoff(eh.e_phoff));
    for (int k = 0; k < eh.e_phnum; ++k) {
        Elf64_Phdr ph{};
        in.read(reinterpret_cast<char*>(&ph), sizeof ph);
        if (!in) refuse("its program headers cannot be read");
        if (ph.p_type == PT_LOAD && !within(ph.p_offset, ph.p_filesz))
            refuse("a loaded segment (bytes " + std::to_string(ph.p_offset) + " to " +
                   std::to_string(ph.p_offset + ph.p_filesz) + ") lies outside the file" + of_size);
    }
}

std::string octal_mode(mode_t m) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(m & 07777));
    return buf;
}

std::string writers(mode_t m) {
    return (m & S_IWGRP) && (m & S_IWOTH) ? "other users and its group"
           : (m & S_IWGRP)                ? "its group"
                                          : "other users";
}

// Code is loaded only from places that nobody else can change (issue 20 item 7, the rule ssh
// applies to authorized_keys): a plugin directory that its group or other users can write to
// (anyone there could drop a library in), or one below a directory that they can write to
// without the sticky bit (they could rename it and put another in its place; /tmp, 1777, is
// safe for what its owner creates there). "" when safe, or when the directory is not there.
std::string unsafe_directory(const fs::path& dir) {
    std::error_code ec;
    const fs::path real = fs::canonical(dir, ec);
    if (ec) return "";
    struct stat st {};
    if (::stat(real.c_str(), &st) != 0) return "";
    if (st.st_mode & (S_IWGRP | S_IWOTH))
        return "plugin directory " + dir.string() + " is writable by " + writers(st.st_mode) +
               " (mode " + octal_mode(st.st_mode) +
               ") and is not searched (remove the write bit: chmod go-w " + real.string() + ")";
    for (fs::path a = real.parent_path();; a = a.parent_path()) {
        struct stat pa {};
        if (::stat(a.c_str(), &pa) == 0 && (pa.st_mode & (S_IWGRP | S_IWOTH)) &&
            !(pa.st_mode & S_ISVTX))
            return "plugin directory " + dir.string() + " lies in " + a.string() +
                   ", which is writable by " + writers(pa.st_mode) +
                   " without the sticky bit (mode " + octal_mode(pa.st_mode) +
                   "), so they could put another directory in its place; it is not searched "
                   "(chmod go-w " +
                   a.string() + ", or move the plugins)";
        if (a == a.parent_path()) break;
    }
    return "";
}

// A plugin library that its group or other users can write to is not loaded; nor one that is a
// link into an unsafe directory.
std::string unsafe_library(const fs::path& file) {
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0) return "";
    if (st.st_mode & (S_IWGRP | S_IWOTH))
        return "plugin library " + file.string() + " is writable by " + writers(st.st_mode) +
               " (mode " + octal_mode(st.st_mode) +
               ") and is not loaded (remove the write bit: chmod go-w " + file.string() + ")";
    std::error_code ec;
    const fs::path real = fs::canonical(file, ec);
    if (!ec && real.parent_path() != fs::canonical(file.parent_path(), ec))
        if (std::string why = unsafe_directory(real.parent_path()); !why.empty())
            return "plugin library " + file.string() + " links to " + real.string() + ", and its " +
                   why;
    return "";
}
}  // namespace

// Member order matters: the factory (code inside the plugin) is destroyed before the library
// that holds that code is unloaded.
struct Registry::Entry {
    std::shared_ptr<boost::dll::shared_library> library;
    PluginDescriptor descriptor;
    std::shared_ptr<void> factory;
};

struct Registry::Loading {
    std::shared_ptr<boost::dll::shared_library> library;
    fs::path file;
    std::vector<std::string> added;
};

Registry::Registry() {
    set_search_path({});
}
Registry::~Registry() = default;

void Registry::set_search_path(std::vector<fs::path> dirs) {
    // A directory named on the command line that is not there is a typo, not an empty path.
    for (const auto& dir : dirs) {
        std::error_code e0;
        if (!fs::is_directory(dir, e0))
            throw InputError(
                std::string("--plugin-path ")
                    .append(dir.string())
                    .append(fs::exists(dir, e0) ? ": not a directory" : ": no such directory")
                    .append(" (it must name a folder holding seisph_<name>.so plugins)"));
    }
    path_ = std::move(dirs);
    if (const char* env = std::getenv("SEISPH_PLUGIN_PATH")) {
        std::stringstream ss(env);
        std::string item;
        while (std::getline(ss, item, ':'))
            if (!item.empty()) path_.emplace_back(item);
    }
    boost::system::error_code ec;
    const auto exe = boost::dll::program_location(ec);
    if (!ec)
        path_.push_back(fs::path(exe.parent_path().string()) / ".." / "lib" / "seisph" / "plugins");
    // Code is loaded only from directories that other users cannot write to: anyone who can
    // drop a library there could run code as the user of seisph.
    warnings_.clear();
    std::vector<fs::path> trusted;
    for (const auto& dir : path_) {
        if (std::string why = unsafe_directory(dir); !why.empty()) {
            warnings_.push_back(why);
            continue;
        }
        trusted.push_back(dir);
        // each library in it: the same rule (skipped in available() and load())
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) continue;
        std::vector<fs::path> files;
        for (const auto& f : fs::directory_iterator(dir, ec))
            if (!plugin_name_of(f.path()).empty()) files.push_back(f.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files)
            if (std::string why = unsafe_library(f); !why.empty()) warnings_.push_back(why);
    }
    path_ = std::move(trusted);
}

std::vector<std::string> Registry::available() const {
    std::set<std::string> names;
    for (const auto& [name, e] : entries_) names.insert(name);
    for (const auto& dir : path_) {
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) continue;
        for (const auto& f : fs::directory_iterator(dir, ec))
            if (auto n = plugin_name_of(f.path()); !n.empty() && unsafe_library(f.path()).empty())
                names.insert(n);
    }
    return {names.begin(), names.end()};
}

std::vector<int> Registry::dimensions(const std::string& name) const {
    std::vector<int> dims;
    for (int dim : {2, 3}) {
        bool found = dim == kDim && entries_.count(name) != 0;  // loaded (or built in)
        for (const auto& dir : path_) {
            std::error_code ec;
            const fs::path file = dir / (kPrefix + name + suffix_of(dim));
            if (fs::is_regular_file(file, ec) && unsafe_library(file).empty()) found = true;
        }
        if (found) dims.push_back(dim);
    }
    return dims;
}

std::vector<std::string> Registry::available_any_dimension() const {
    std::set<std::string> names;
    for (const auto& n : available()) names.insert(n);
    for (const auto& dir : path_) {
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) continue;
        for (const auto& f : fs::directory_iterator(dir, ec))
            if (auto n = plugin_name_of(f.path(), kOtherDim);
                !n.empty() && unsafe_library(f.path()).empty())
                names.insert(n);
    }
    return {names.begin(), names.end()};
}

void Registry::load(const std::string& name) {
    if (entries_.count(name)) return;
    std::string skipped;
    for (const auto& dir : path_) {
        const fs::path file = dir / (kPrefix + name + kSuffix);
        std::error_code ec;
        if (fs::is_regular_file(file, ec)) {
            if (std::string why = unsafe_library(file); !why.empty()) {
                skipped.append(skipped.empty() ? "" : "; ").append(why);
                continue;
            }
            load_library(file);
            if (!entries_.count(name))
                throw PluginError("plugin library " + file.string() +
                                  " did not register a plugin named '" + name + "'");
            return;
        }
    }
    // Built for the other dimension only: say so, rather than "unknown".
    for (const auto& dir : path_) {
        const fs::path other = dir / (kPrefix + name + suffix_of(kOtherDim));
        std::error_code ec;
        if (fs::is_regular_file(other, ec) && unsafe_library(other).empty())
            throw PluginError(
                "plugin '" + name + "' offers only " + std::to_string(kOtherDim) + "D (" +
                other.string() + "), and this case is " + std::to_string(kDim) +
                "D ([case] dimension = " + std::to_string(kDim) + "): no " + kPrefix + name +
                kSuffix + " on the search path; build the plugin for " + std::to_string(kDim) +
                "D (seisph_add_plugin builds both dimensions unless told "
                "DIMENSIONS " +
                std::to_string(kOtherDim) + ")");
    }
    const auto valid = available();
    std::string msg = "unknown plugin '" + name + "'";
    if (auto near = nearest_name(name, valid); !near.empty())
        msg += " (did you mean '" + near + "'?)";
    msg += ". Valid plugins are: ";
    for (std::size_t i = 0; i < valid.size(); ++i) msg += (i ? ", " : "") + valid[i];
    if (valid.empty()) msg += "(none found)";
    msg += ". Search path:";
    for (const auto& d : path_) msg.append(" ").append(d.string());
    if (!skipped.empty()) msg.append(". Skipped: ").append(skipped);
    throw PluginError(msg);
}

void Registry::load_library(const fs::path& file) {
    const fs::path canonical = fs::weakly_canonical(file);
    for (const auto& [n, f] : loaded_files_)
        if (f == canonical) return;
    validate_elf(canonical);
    auto lib = std::make_shared<boost::dll::shared_library>();
    boost::system::error_code ec;
    lib->load(boost::dll::fs::path(canonical.string()), boost::dll::load_mode::default_mode, ec);
    if (ec)
        throw PluginError("cannot load plugin library " + canonical.string() + ": " + ec.message());
    if (!lib->has("seisph_plugin_api_version") || !lib->has("seisph_register_plugin"))
        throw PluginError("library " + canonical.string() +
                          " is not a seisph plugin (it does not export seisph_plugin_api_version "
                          "and seisph_register_plugin)");
    const int version = lib->get<int()>("seisph_plugin_api_version")();
    if (version != kPluginApiVersion)
        throw PluginError("plugin library " + canonical.string() +
                          " was built for plugin API version " + std::to_string(version) +
                          ", this seisph provides version " + std::to_string(kPluginApiVersion) +
                          "; rebuild the plugin against this seisph");
    // The dimension and the data layout it was built with must be this core's: a plugin of
    // the other dimension reads and writes its arrays with the other sizes.
    if (!lib->has("seisph_plugin_dimension") || !lib->has("seisph_plugin_layout"))
        throw PluginError("plugin library " + canonical.string() +
                          " does not say its dimension (no seisph_plugin_dimension and "
                          "seisph_plugin_layout); rebuild the plugin against this seisph");
    const int dim = lib->get<int()>("seisph_plugin_dimension")();
    const std::string layout = lib->get<const char*()>("seisph_plugin_layout")();
    const std::string own_layout = plugin_layout();
    if (dim != kDim || layout != own_layout)
        throw PluginError("plugin library " + canonical.string() + " was built for " +
                          std::to_string(dim) + "D (layout " + layout + "), and this core is " +
                          std::to_string(kDim) + "D (layout " + own_layout + "); a " +
                          std::to_string(kDim) + "D case loads seisph_<name>" + kSuffix +
                          " built against the " + std::to_string(kDim) +
                          "D core (seisph_add_plugin builds both)");
    Loading loading{lib, canonical, {}};
    loading_ = &loading;
    try {
        lib->get<void(Registry&)>("seisph_register_plugin")(*this);
    } catch (const std::exception& e) {
        loading_ = nullptr;
        for (const auto& n : loading.added) entries_.erase(n);
        throw PluginError("plugin library " + canonical.string() +
                          " failed while registering: " + e.what());
    } catch (...) {
        loading_ = nullptr;
        for (const auto& n : loading.added) entries_.erase(n);
        throw PluginError("plugin library " + canonical.string() +
                          " threw a non-standard exception while registering");
    }
    loading_ = nullptr;
    for (const auto& n : loading.added) loaded_files_[n] = canonical;
    if (loading.added.empty()) loaded_files_["<empty>" + canonical.string()] = canonical;
}

void Registry::load_all() {
    for (const auto& name : available()) load(name);
}

void Registry::add(PluginKind kind, std::string name, std::string doc,
                   std::vector<ParamSpec> params, std::shared_ptr<void> factory) {
    if (entries_.count(name))
        throw PluginError("two plugins are named '" + name + "' (" +
                          entries_.at(name)->descriptor.library.string() + " and " +
                          (loading_ ? loading_->file.string() : std::string("built-in")) + ")");
    auto e = std::make_unique<Entry>();
    e->descriptor = {kind, name, std::move(doc), std::move(params),
                     loading_ ? loading_->file : fs::path{}};
    e->library = loading_ ? loading_->library : nullptr;
    e->factory = std::move(factory);
    if (loading_) loading_->added.push_back(name);
    entries_[name] = std::move(e);
}

void Registry::add_constitutive(std::string name, std::string doc, std::vector<ParamSpec> params,
                                Factory<ConstitutiveModel> make) {
    add(PluginKind::constitutive, std::move(name), std::move(doc), std::move(params),
        std::make_shared<Factory<ConstitutiveModel>>(std::move(make)));
}
void Registry::add_boundary(std::string name, std::string doc, std::vector<ParamSpec> params,
                            Factory<Boundary> make) {
    add(PluginKind::boundary, std::move(name), std::move(doc), std::move(params),
        std::make_shared<Factory<Boundary>>(std::move(make)));
}
void Registry::add_ground_motion(std::string name, std::string doc, std::vector<ParamSpec> params,
                                 Factory<GroundMotion> make) {
    add(PluginKind::ground_motion, std::move(name), std::move(doc), std::move(params),
        std::make_shared<Factory<GroundMotion>>(std::move(make)));
}

bool Registry::has(const std::string& name) const {
    return entries_.count(name) != 0;
}

const PluginDescriptor& Registry::describe(const std::string& name) const {
    auto it = entries_.find(name);
    if (it == entries_.end()) throw PluginError("plugin '" + name + "' is not loaded");
    return it->second->descriptor;
}

std::vector<const PluginDescriptor*> Registry::loaded() const {
    std::vector<const PluginDescriptor*> v;
    for (const auto& [n, e] : entries_) v.push_back(&e->descriptor);
    return v;
}

Registry::Entry& Registry::entry(const std::string& name, PluginKind kind) {
    load(name);
    Entry& e = *entries_.at(name);
    if (e.descriptor.kind != kind)
        throw PluginError("plugin '" + name + "' is a " + plugin_kind_name(e.descriptor.kind) +
                          " plugin, not a " + plugin_kind_name(kind) + " one");
    return e;
}

namespace {
// Wraps the object so that it keeps its library loaded; the plugin's destructor runs
// before the library reference is dropped.
template <class T>
std::shared_ptr<T> make_object(const std::string& name, const Factory<T>& f, const ParamValues& p,
                               std::shared_ptr<boost::dll::shared_library> lib) {
    std::unique_ptr<T> obj;
    try {
        obj = f(p);
    } catch (const InputError& e) {
        // Copied into an exception made here: nothing of the plugin's may outlive its library.
        throw InputError(std::string(e.what()));
    } catch (const std::exception& e) {
        throw PluginError("plugin '" + name + "' failed to create its object: " + e.what());
    } catch (...) {
        throw PluginError("plugin '" + name + "' threw a non-standard exception");
    }
    if (!obj) throw PluginError("plugin '" + name + "' returned no object");
    return std::shared_ptr<T>(obj.release(), [lib](T* p) { delete p; });
}
}  // namespace

std::shared_ptr<ConstitutiveModel> Registry::make_constitutive(const std::string& name,
                                                               const ParamValues& params) {
    Entry& e = entry(name, PluginKind::constitutive);
    return make_object(name, *std::static_pointer_cast<Factory<ConstitutiveModel>>(e.factory),
                       params, e.library);
}
std::shared_ptr<Boundary> Registry::make_boundary(const std::string& name,
                                                  const ParamValues& params) {
    Entry& e = entry(name, PluginKind::boundary);
    return make_object(name, *std::static_pointer_cast<Factory<Boundary>>(e.factory), params,
                       e.library);
}
std::shared_ptr<GroundMotion> Registry::make_ground_motion(const std::string& name,
                                                           const ParamValues& params) {
    Entry& e = entry(name, PluginKind::ground_motion);
    return make_object(name, *std::static_pointer_cast<Factory<GroundMotion>>(e.factory), params,
                       e.library);
}

}  // namespace seisph
