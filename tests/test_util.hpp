// Helpers shared by the test suites.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "seisph/case.hpp"
#include "seisph/registry.hpp"

namespace seisph::test {

// RFC 4648 base64, decoded here independently of the writer's encoder (core/src/output.cpp), so
// that a test reading a VTU's binary blocks checks the writer rather than repeating it.
inline std::vector<unsigned char> base64_decode(const std::string& s) {
    auto val = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+') return 62;
        if (c == '/') return 63;
        return -1;  // '=' padding and whitespace
    };
    std::vector<unsigned char> out;
    unsigned acc = 0;
    int bits = 0;
    for (char c : s) {
        const int v = val(c);
        if (v < 0) continue;
        acc = acc << 6 | static_cast<unsigned>(v), bits += 6;
        if (bits >= 8) bits -= 8, out.push_back(static_cast<unsigned char>(acc >> bits & 0xFF));
    }
    return out;
}

inline std::filesystem::path source_dir() {
    return SEISPH_SOURCE_DIR;
}

/// A registry that finds the plugins of this build tree.
inline void use_build_plugins(Registry& r) {
    r.set_search_path({SEISPH_PLUGIN_DIR});
}

inline std::string read_file(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// A fresh empty directory under the system temp dir.
inline std::filesystem::path temp_dir(const std::string& name) {
    auto d = std::filesystem::temp_directory_path() /
             ("seisph-test-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

/// Exit code and combined stdout + stderr of one `seisph ARGS` command.
struct CliResult {
    int code;
    std::string output;
};

/// Exit code and combined output of a shell command line (for a limit set before seisph, e.g.
/// "ulimit -v 400000; " + SEISPH_EXE + " run ..."); -1 when it did not exit normally.
inline CliResult shell(const std::string& command) {
    const std::string cmd = command + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) throw std::runtime_error("popen failed: " + cmd);
    std::string out;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
    const int status = pclose(p);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline CliResult seisph_cli(const std::string& args) {
    return shell(std::string(SEISPH_EXE) + " " + args);
}

}  // namespace seisph::test
