#include "seisph/checkpoint.hpp"

#include <fcntl.h>
#include <toml++/toml.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "seisph/errors.hpp"
#include "seisph/plugin.hpp"
#include "seisph/types.hpp"

namespace fs = std::filesystem;

namespace seisph {

namespace {
constexpr char kMagic[8] = {'S', 'E', 'I', 'S', 'P', 'H', 'C', 'K'};
constexpr std::size_t kHeaderBytes = 40;

template <class T>
void put_raw(std::vector<std::uint8_t>& out, std::size_t at, const T& v) {
    std::memcpy(out.data() + at, &v, sizeof(T));
}
template <class T>
T get_raw(const std::vector<std::uint8_t>& in, std::size_t at) {
    T v;
    std::memcpy(&v, in.data() + at, sizeof(T));
    return v;
}

std::string leaf_text(const toml::node& n) {
    std::ostringstream os;
    n.visit([&](const auto& v) { os << v; });
    return os.str();
}

void diff(const toml::node* a, const toml::node* b, const std::string& path,
          std::vector<std::string>& out) {
    if (!a || !b) {
        out.push_back(path);
        return;
    }
    if (a->type() != b->type()) {
        out.push_back(path);
        return;
    }
    if (const auto* ta = a->as_table()) {
        const auto* tb = b->as_table();
        auto sub = [&](std::string_view k) {
            return path.empty() ? std::string(k) : path + "." + std::string(k);
        };
        for (const auto& [k, v] : *ta) diff(&v, tb->get(k.str()), sub(k.str()), out);
        for (const auto& [k, v] : *tb)
            if (!ta->contains(k.str())) out.push_back(sub(k.str()));
        return;
    }
    if (const auto* aa = a->as_array()) {
        const auto* ab = b->as_array();
        if (aa->size() != ab->size()) {
            out.push_back(path);
            return;
        }
        for (std::size_t i = 0; i < aa->size(); ++i)
            diff(aa->get(i), ab->get(i), path + "[" + std::to_string(i) + "]", out);
        return;
    }
    if (leaf_text(*a) != leaf_text(*b)) out.push_back(path);
}

toml::table parse_resolved(const std::string& text, const char* which) {
    try {
        return toml::parse(text);
    } catch (const toml::parse_error& e) {
        throw InputError(
            std::string(which).append(" case does not parse: ").append(e.description()));
    }
}
// CRC-32 of the header with its CRC field (bytes 32-35) read as zero, then the payload.
std::uint32_t checkpoint_crc(std::span<const std::uint8_t> head,
                             std::span<const std::uint8_t> payload) {
    static_assert(kHeaderBytes == 40, "the CRC field is bytes 32-35 of a 40-byte header");
    const std::uint8_t zero[4] = {0, 0, 0, 0};
    uLong c = ::crc32_z(0L, Z_NULL, 0);
    c = ::crc32_z(c, head.data(), 32);
    c = ::crc32_z(c, zero, 4);
    c = ::crc32_z(c, head.data() + 36, kHeaderBytes - 36);
    c = ::crc32_z(c, payload.data(), payload.size());
    return static_cast<std::uint32_t>(c);
}
}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> data) {
    return static_cast<std::uint32_t>(::crc32_z(::crc32_z(0L, Z_NULL, 0), data.data(), data.size()));
}

std::uint64_t fnv1a64(std::string_view data) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char ch : data) h = (h ^ ch) * 0x100000001b3ull;
    return h;
}

std::uint64_t case_hash(const std::string& resolved_toml) {
    toml::table t = parse_resolved(resolved_toml, "the");
    t.erase("output");
    t.erase("post");
    if (auto* c = t["case"].as_table()) c->erase("description");
    if (auto* st = t["stages"].as_array(); st && !st->empty())
        if (auto* last = st->back().as_table()) last->erase("duration");
    std::ostringstream os;
    os << t;
    return fnv1a64(os.str());
}

std::vector<std::string> case_differences(const std::string& old_toml,
                                          const std::string& new_toml) {
    const toml::table a = parse_resolved(old_toml, "the checkpointed");
    const toml::table b = parse_resolved(new_toml, "the new");
    std::vector<std::string> out;
    diff(&a, &b, "", out);
    return out;
}

bool safe_resume_change(const std::string& key, std::size_t stage_count) {
    auto starts = [&](std::string_view p) { return key.rfind(p, 0) == 0; };
    if (starts("output.") || key == "output" || starts("post.") || key == "post" ||
        key == "case.description")
        return true;
    // A checkpoint from before [case] dimension existed has none (2D, which its header says).
    if (key == "case.dimension") return true;
    return stage_count > 0 && key == "stages[" + std::to_string(stage_count - 1) + "].duration";
}

void write_checkpoint(const fs::path& file, const Checkpoint& ck) {
    std::vector<std::uint8_t> payload;
    StateWriter w{payload};
    w.put_string(ck.resolved_toml);
    w.put(ck.time);
    w.put(ck.steps);
    w.put_vector(ck.engine);
    w.put_vector(ck.writer);

    std::vector<std::uint8_t> head(kHeaderBytes, 0);
    std::memcpy(head.data(), kMagic, 8);
    put_raw(head, 8, kCheckpointFormatVersion);
    put_raw(head, 12, static_cast<std::uint32_t>(kDim));
    put_raw(head, 16, ck.case_hash);
    put_raw(head, 24, static_cast<std::uint64_t>(payload.size()));
    put_raw(head, 32, checkpoint_crc(head, payload));

    const fs::path tmp = file.string() + ".tmp";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
        throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
    auto write_all = [&](const std::vector<std::uint8_t>& buf) {
        std::size_t done = 0;
        while (done < buf.size()) {
            const ssize_t k = ::write(fd, buf.data() + done, buf.size() - done);
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) {
                const std::string why = std::strerror(errno);
                ::close(fd);
                std::error_code ec;
                fs::remove(tmp, ec);
                throw std::runtime_error("writing " + tmp.string() +
                                         " failed (disk full?): " + why);
            }
            done += static_cast<std::size_t>(k);
        }
    };
    write_all(head);
    write_all(payload);
    if (::fsync(fd) != 0 || ::close(fd) != 0) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw std::runtime_error("writing " + tmp.string() + " failed: " + std::strerror(errno));
    }
    fs::rename(tmp, file);
    // Make the rename itself durable.
    if (const int dfd = ::open(file.parent_path().empty() ? "." : file.parent_path().c_str(),
                               O_RDONLY | O_CLOEXEC);
        dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

Checkpoint read_checkpoint(const fs::path& file) {
    const std::string where = file.string();
    if (std::error_code ec; fs::exists(file, ec) && !fs::is_regular_file(file, ec))
        throw InputError(
            where + (fs::is_directory(file, ec) ? ": is a directory" : ": not a regular file") +
            ", not a checkpoint (a run writes checkpoint.bin as a file)");
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw InputError(where +
                         ": no checkpoint to resume from (the run wrote none: set [output] "
                         "checkpoint_interval, or interrupt it with Ctrl-C)");
    std::vector<std::uint8_t> buf((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    auto bad = [&](const std::string& what) {
        throw InputError(where + ": not a usable checkpoint: " + what);
    };
    if (buf.size() < kHeaderBytes || std::memcmp(buf.data(), kMagic, 8) != 0)
        bad("it does not start with the seisph checkpoint magic");
    const auto version = get_raw<std::uint32_t>(buf, 8);
    if (version != kCheckpointFormatVersion)
        bad("format version " + std::to_string(version) + ", this seisph reads version " +
            std::to_string(kCheckpointFormatVersion) +
            (version < kCheckpointFormatVersion
                 ? std::string(" (it was written by an older seisph: finish the run with that "
                               "seisph, or start it again with this one)")
                 : std::string(" (it was written by a newer seisph)")));
    const auto dim = get_raw<std::uint32_t>(buf, 12);
    // A run of the other dimension (2 or 3) is told apart after the checksum below, so that a
    // corrupted dimension word is a corrupted file.
    const bool other_dim = (dim == 2 || dim == 3) && dim != static_cast<std::uint32_t>(kDim);
    if (dim != static_cast<std::uint32_t>(kDim) && !other_dim)
        bad("written by a " + std::to_string(dim) + "D build, this is " + std::to_string(kDim) +
            "D");
    const auto size = get_raw<std::uint64_t>(buf, 24);
    if (size != buf.size() - kHeaderBytes)
        bad("the payload is " + std::to_string(buf.size() - kHeaderBytes) +
            " bytes, the header says " + std::to_string(size) + " (truncated?)");
    const std::span<const std::uint8_t> payload(buf.data() + kHeaderBytes,
                                                buf.size() - kHeaderBytes);
    if (checkpoint_crc(buf, payload) != get_raw<std::uint32_t>(buf, 32))
        bad("the checksum does not match (corrupted)");
    if (get_raw<std::uint32_t>(buf, 36) != 0) bad("its reserved header word is not 0 (corrupted)");
    // A whole checkpoint of the other dimension: the command line runs --resume in that core.
    if (other_dim)
        throw DimensionError(static_cast<int>(dim),
                             file.string() + ": the checkpoint is of a " + std::to_string(dim) +
                                 "D run and this seisph core is " + std::to_string(kDim) + "D");
    Checkpoint ck;
    ck.case_hash = get_raw<std::uint64_t>(buf, 16);
    try {
        StateReader r{payload};
        ck.resolved_toml = r.get_string();
        ck.time = r.get<double>();
        ck.steps = r.get<std::uint64_t>();
        ck.engine = r.get_vector<std::uint8_t>();
        ck.writer = r.get_vector<std::uint8_t>();
        if (!r.done()) bad("unexpected bytes after the payload");
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        bad(e.what());
    }
    return ck;
}

}  // namespace seisph
