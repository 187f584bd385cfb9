// checkpoint.cpp and the engine state it carries: checksums against published test vectors,
// the file's round trip and its refusals, the case hash and the changes a resume accepts, and
// Engine::save_state / load_state continuing bit for bit. Resume through the command line
// (signals, outputs, locks) is tested in tests/cli/test_checkpoint.cpp.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "seisph/checkpoint.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

namespace fs = std::filesystem;
using namespace seisph;

namespace {

std::span<const std::uint8_t> bytes(const std::string& s) {
    return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

std::vector<std::uint8_t> read_bytes(const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const fs::path& f, const std::vector<std::uint8_t>& b) {
    std::ofstream(f, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

// The message of the InputError read_checkpoint throws on `f` ("" when it reads).
std::string refusal(const fs::path& f) {
    try {
        read_checkpoint(f);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

Checkpoint sample_checkpoint() {
    Checkpoint ck;
    ck.case_hash = 0x0123456789abcdefull;
    ck.resolved_toml = "[case]\nname = \"x\"\n";
    ck.time = 0.1 + 0.2;  // not a short decimal: the bits must survive
    ck.steps = 777;
    ck.engine = {1, 2, 3, 0, 255};
    ck.writer = {9, 8};
    return ck;
}

std::string ck_case() {
    return (test::source_dir() / "tests/data/checkpoint_case.toml").string();
}

// Every particle field of two engines, bit for bit.
bool same_particles(const Engine& a, const Engine& b) {
    const ParticleStore &p = a.particles(), &q = b.particles();
    if (p.size() != q.size() || p.field_count() != q.field_count() || p.id != q.id) return false;
    for (FieldId f = 0; f < p.field_count(); ++f)
        for (int k = 0; k < p.components(f); ++k)
            if (std::memcmp(p.data(f, k), q.data(f, k), p.size() * sizeof(double)) != 0) {
                MESSAGE("field " << p.name(f) << "[" << k << "] differs");
                return false;
            }
    return true;
}

}  // namespace

TEST_CASE("checkpoint: CRC-32 and FNV-1a 64 against their published check values") {
    CHECK(crc32(bytes("123456789")) == 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
    CHECK(crc32(bytes("")) == 0u);
    CHECK(fnv1a64("") == 0xcbf29ce484222325ull);  // the offset basis
    CHECK(fnv1a64("a") == 0xaf63dc4c8601ec8cull);
    CHECK(fnv1a64("foobar") == 0x85944171f73967e8ull);
}

TEST_CASE(
    "checkpoint: written and read back field for field, atomically, in the documented layout") {
    const fs::path dir = test::temp_dir("unit-ckpt");
    const fs::path f = dir / "checkpoint.bin";
    const Checkpoint ck = sample_checkpoint();
    write_checkpoint(f, ck);
    CHECK(!fs::exists(dir / "checkpoint.bin.tmp"));
    const Checkpoint back = read_checkpoint(f);
    CHECK(back.case_hash == ck.case_hash);
    CHECK(back.resolved_toml == ck.resolved_toml);
    CHECK(std::memcmp(&back.time, &ck.time, sizeof(double)) == 0);
    CHECK(back.steps == ck.steps);
    CHECK(back.engine == ck.engine);
    CHECK(back.writer == ck.writer);

    // The header of checkpoint.hpp: magic, version, dimension, hash, payload size, CRC, 0.
    const std::vector<std::uint8_t> b = read_bytes(f);
    REQUIRE(b.size() > 40);
    auto u32 = [&](std::size_t at) {
        std::uint32_t v;
        std::memcpy(&v, b.data() + at, 4);
        return v;
    };
    auto u64 = [&](std::size_t at) {
        std::uint64_t v;
        std::memcpy(&v, b.data() + at, 8);
        return v;
    };
    CHECK(std::string(b.begin(), b.begin() + 8) == "SEISPHCK");
    CHECK(u32(8) == kCheckpointFormatVersion);
    CHECK(u32(12) == std::uint32_t(kDim));
    CHECK(u64(16) == ck.case_hash);
    CHECK(u64(24) == b.size() - 40);
    CHECK(u32(36) == 0u);
    // The CRC covers the header with its own field read as 0, then the payload.
    std::vector<std::uint8_t> zeroed = b;
    std::fill(zeroed.begin() + 32, zeroed.begin() + 36, 0);
    CHECK(u32(32) == crc32(zeroed));

    // A second write replaces the first whole.
    Checkpoint later = ck;
    later.steps = 778;
    later.engine.assign(1000, 7);
    write_checkpoint(f, later);
    CHECK(read_checkpoint(f).engine == later.engine);
    CHECK(!fs::exists(dir / "checkpoint.bin.tmp"));
}

TEST_CASE("checkpoint: any one flipped byte, a truncation or a foreign file is refused") {
    const fs::path dir = test::temp_dir("unit-ckpt-bad");
    const fs::path good = dir / "good.bin", bad = dir / "bad.bin";
    write_checkpoint(good, sample_checkpoint());
    const std::vector<std::uint8_t> b = read_bytes(good);
    // Every byte, header and payload: the CRC or an earlier check catches each.
    for (std::size_t at = 0; at < b.size(); ++at) {
        std::vector<std::uint8_t> c = b;
        c[at] ^= 0x10;
        write_bytes(bad, c);
        const std::string msg = refusal(bad);
        INFO("byte " << at << ": " << msg);
        CHECK(msg.rfind(bad.string() + ": not a usable checkpoint: ", 0) == 0);
        if (at >= 40)
            CHECK(msg.find("the checksum does not match (corrupted)") != std::string::npos);
    }
    auto poke = [&](std::size_t at, std::uint8_t x) {
        std::vector<std::uint8_t> c = b;
        c[at] ^= x;
        write_bytes(bad, c);
        return refusal(bad);
    };
    CHECK(poke(0, 1).find("magic") != std::string::npos);
    CHECK(poke(8, 1).find("format version 2, this seisph reads version 3") != std::string::npos);
    CHECK(poke(12, 4).find("written by a 6D build, this is 2D") != std::string::npos);
    // 2 -> 3: a dimension seisph has, but the checksum says the word was corrupted
    CHECK(poke(12, 1).find("checksum does not match") != std::string::npos);
    CHECK(poke(20, 1).find("checksum does not match") != std::string::npos);  // the case hash
    std::vector<std::uint8_t> cut(b.begin(), b.end() - 1);
    write_bytes(bad, cut);
    CHECK(refusal(bad).find("truncated") != std::string::npos);
    write_bytes(bad, {});
    CHECK(refusal(bad).find("magic") != std::string::npos);
    fs::remove(bad);
    CHECK(refusal(bad).find("no checkpoint to resume from") != std::string::npos);
    fs::create_directory(bad);
    CHECK(refusal(bad).find("bad.bin: is a directory") != std::string::npos);
}

TEST_CASE("checkpoint: the case hash ignores what a resume may change, and differences are named") {
    const std::string a =
        "[case]\nname = \"x\"\ndescription = \"one\"\n[output]\nmonitor_interval = 0.01\n"
        "[materials.soil]\ndensity = 2000.0\n"
        "[[stages]]\nduration = 1.0\n[[stages]]\nduration = 2.0\n";
    auto edit = [&](const std::string& from, const std::string& to) {
        std::string s = a;
        const auto at = s.find(from);
        REQUIRE(at != std::string::npos);
        return s.replace(at, from.size(), to);
    };
    const std::string safe = edit("description = \"one\"", "description = \"two\"");
    const std::string cadence = edit("monitor_interval = 0.01", "monitor_interval = 0.02");
    const std::string longer = edit("duration = 2.0", "duration = 3.0");
    const std::string first = edit("duration = 1.0", "duration = 1.5");
    const std::string denser = edit("density = 2000.0", "density = 2100.0");
    CHECK(case_hash(safe) == case_hash(a));
    CHECK(case_hash(cadence) == case_hash(a));
    CHECK(case_hash(longer) == case_hash(a));  // the last stage's duration: the end time
    CHECK(case_hash(first) != case_hash(a));
    CHECK(case_hash(denser) != case_hash(a));

    CHECK(case_differences(a, a).empty());
    CHECK(case_differences(a, first) == std::vector<std::string>{"stages[0].duration"});
    CHECK(case_differences(a, denser) == std::vector<std::string>{"materials.soil.density"});
    CHECK(case_differences(a, a + "[post]\nmagnitude = 6.9\n") == std::vector<std::string>{"post"});

    CHECK(safe_resume_change("stages[1].duration", 2));
    CHECK(!safe_resume_change("stages[0].duration", 2));
    CHECK(!safe_resume_change("stages[1].duration", 3));
    CHECK(safe_resume_change("output.snapshot_interval", 2));
    CHECK(safe_resume_change("post", 2));
    CHECK(safe_resume_change("case.description", 2));
    CHECK(!safe_resume_change("case.name", 2));
    CHECK(!safe_resume_change("outputs.x", 2));  // a prefix of a word is not its table
    CHECK(!safe_resume_change("materials.soil.density", 2));
    CHECK_THROWS_AS(case_hash("[case"), InputError);
}

TEST_CASE("checkpoint: an engine state saved, written, read and loaded continues bit for bit") {
    // checkpoint_case.toml's shaking stage (Drucker-Prager, fixity base driven by a harmonic
    // motion from t = 0.05 s, free-field sides): 300 steps (t = 0.06 s), saved through a
    // checkpoint file into a fresh engine, then 60 more steps on each.
    Registry reg;
    test::use_build_plugins(reg);
    const std::string text = test::read_file(ck_case());
    const Case c = parse_case(text, "checkpoint_case.toml", {}, reg);
    Engine a(c, reg);
    a.begin_stage(1);
    for (int k = 0; k < 300; ++k) a.step();
    REQUIRE(a.time() > 0.055);  // shaking
    std::vector<std::uint8_t> state;
    a.save_state(state);

    const fs::path f = test::temp_dir("unit-ckpt-engine") / "checkpoint.bin";
    Checkpoint ck;
    ck.case_hash = case_hash(c.resolved_toml);
    ck.resolved_toml = c.resolved_toml;
    ck.time = a.time();
    ck.steps = a.stats().steps;
    ck.engine = state;
    write_checkpoint(f, ck);
    const Checkpoint back = read_checkpoint(f);
    CHECK(back.case_hash == case_hash(back.resolved_toml));

    Engine b(parse_case(back.resolved_toml, "resolved.toml", {}, reg), reg);
    b.load_state(back.engine);
    CHECK(b.resumed());
    std::vector<std::uint8_t> again;
    b.save_state(again);
    // The state reads back as itself but for the phase timers (wall-clock seconds), to which
    // the neighbour rebuild inside load_state adds its own time: masked, found by their bytes.
    REQUIRE(again.size() == state.size());
    const auto& timers = a.stats().timers.seconds;
    const auto* tb = reinterpret_cast<const std::uint8_t*>(timers.data());
    const auto at = std::search(state.begin(), state.end(), tb, tb + sizeof timers);
    REQUIRE(at != state.end());
    const auto off = at - state.begin();
    std::fill_n(state.begin() + off, sizeof timers, 0);
    std::fill_n(again.begin() + off, sizeof timers, 0);
    CHECK(again == state);
    CHECK(b.stats().timers.seconds[PhaseTimers::neighbours] >= timers[PhaseTimers::neighbours]);
    CHECK(b.time() == a.time());
    CHECK(b.stage() == 1);
    CHECK(same_particles(a, b));

    b.begin_stage(b.stage());
    for (int k = 0; k < 60; ++k) a.step(), b.step();
    CHECK(b.time() == a.time());
    CHECK(b.dt() == a.dt());
    CHECK(b.stats().steps == a.stats().steps);
    CHECK(b.stats().neighbour_rebuilds == a.stats().neighbour_rebuilds);
    CHECK(same_particles(a, b));
    CHECK(b.base_motion(b.time()).disp[0] == a.base_motion(a.time()).disp[0]);
}

// Moved from tests/cli/test_checkpoint.cpp (unchanged): Engine::load_state alone.
// A checkpoint whose checksum holds but whose particles are not the case's (found by the
// fuzz_load_state target: a material index past the case's materials was used as an index).
TEST_CASE("an engine state with foreign particles is refused, not trusted") {
    Registry reg;
    test::use_build_plugins(reg);
    const std::string text = test::read_file(ck_case());
    Engine e(parse_case(text, "checkpoint_case.toml", {}, reg), reg);
    e.begin_stage(0);
    for (int k = 0; k < 3; ++k) e.step();
    std::vector<std::uint8_t> state;
    e.save_state(state);
    const std::size_t n = e.particles().size();
    // Layout: u32 version, u64 n, then kind, material, group, id as (u64 length, values).
    const std::size_t kind0 = 4 + 8 + 8, material0 = kind0 + n + 8, group0 = material0 + n + 8,
                      id0 = group0 + 2 * n + 8;
    REQUIRE(state.size() > id0 + 4 * n);
    const std::vector<std::pair<const char*, std::function<void(std::vector<std::uint8_t>&)>>>
        edits = {
            {"differs from the case's", [&](auto& b) { b[material0] = 200; }},  // no such material
            {"differs from the case's", [&](auto& b) { b[kind0] = 3; }},  // soil made free-field
            {"permutation", [&](auto& b) { std::copy_n(b.begin() + id0, 4, b.begin() + id0 + 4); }},
        };
    for (const auto& [fragment, edit] : edits) {
        CAPTURE(fragment);
        std::vector<std::uint8_t> bad = state;
        edit(bad);
        Engine fresh(parse_case(text, "checkpoint_case.toml", {}, reg), reg);
        try {
            fresh.load_state(bad);
            FAIL("accepted");
        } catch (const InputError& err) {
            CHECK(std::string(err.what()).find(fragment) != std::string::npos);
        }
    }
    Engine fresh(parse_case(text, "checkpoint_case.toml", {}, reg), reg);
    CHECK_NOTHROW(fresh.load_state(state));  // the unedited state loads
}
