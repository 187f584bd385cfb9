// The seisph executable: one program for 2D and 3D cases. The command line of each dimension
// is a library built against the core of that dimension (libseisph-cli.so and
// libseisph-cli-3d.so beside libseisph-core.so and libseisph-core-3d.so, in ../lib); this
// program loads the 2D one and runs the command. A command that meets a case of the other
// dimension ([case] dimension, read by the core before anything is written) comes back at once
// asking for it, and the program starts itself again (exec, same arguments) with that
// dimension's library, so that only one core is ever loaded in a process.
#include <dlfcn.h>
#include <limits.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {
// The internal hand-over to the restarted process; cleared at once, so that the processes a
// command starts (sweep's cases) choose their own dimension again.
constexpr const char* kDimensionEnv = "SEISPH_CLI_DIMENSION";
constexpr int kExitBadInput = 2, kExitOther = 1;

std::string lib_dir() {
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return "";
    std::string exe(buf, std::size_t(n));
    const auto slash = exe.rfind('/');
    return (slash == std::string::npos ? std::string(".") : exe.substr(0, slash)) + "/../lib";
}
}  // namespace

int main(int argc, char** argv) {
    int dim = 2;
    bool restarted = false;
    if (const char* e = std::getenv(kDimensionEnv)) {
        dim = std::atoi(e) == 3 ? 3 : 2;
        restarted = true;
        ::unsetenv(kDimensionEnv);
    }
    const std::string file = lib_dir() + (dim == 2 ? "/libseisph-cli.so" : "/libseisph-cli-3d.so");
    void* lib = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        if (dim == 3 && ::access(file.c_str(), F_OK) != 0) {
            std::fprintf(stderr,
                         "seisph: error: 3D was asked for (a case with [case] dimension = 3, or "
                         "--dimension 3), and this seisph was built without 3D (no %s; "
                         "configure with -DSEISPH_BUILD_3D=ON)\n",
                         file.c_str());
            return kExitBadInput;
        }
        std::fprintf(stderr, "seisph: error: cannot load the %dD command line %s: %s\n", dim,
                     file.c_str(), ::dlerror());
        return kExitOther;
    }
    using Entry = int (*)(int, char**, int, int*, char*, std::size_t);
    auto entry = reinterpret_cast<Entry>(::dlsym(lib, "seisph_cli_main"));
    if (!entry) {
        std::fprintf(stderr, "seisph: error: %s has no seisph_cli_main: %s\n", file.c_str(),
                     ::dlerror());
        return kExitOther;
    }
    int wanted = 0;
    // One switch at most: a restarted process reports a case of the other dimension (a study
    // that mixes 2D and 3D cases) as an input error.
    char why[2048];
    const int rc = entry(argc, argv, restarted ? 0 : 1, &wanted, why, sizeof why);
    if (wanted == 0 || wanted == dim) return rc;
    if (wanted == 3 && ::access((lib_dir() + "/libseisph-cli-3d.so").c_str(), F_OK) != 0) {
        std::fprintf(stderr,
                     "seisph: error: %s; and this seisph was built without 3D (no %s; "
                     "configure with -DSEISPH_BUILD_3D=ON)\n",
                     why, (lib_dir() + "/libseisph-cli-3d.so").c_str());
        return kExitBadInput;
    }
    std::fflush(stdout);
    std::fflush(stderr);
    ::setenv(kDimensionEnv, std::to_string(wanted).c_str(), 1);
    ::execv("/proc/self/exe", argv);
    std::fprintf(stderr, "seisph: error: cannot restart seisph for the %dD case: %s\n", wanted,
                 std::strerror(errno));
    return kExitOther;
}
