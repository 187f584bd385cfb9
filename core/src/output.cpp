#include "seisph/output.hpp"

#include <fcntl.h>
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "seisph/csv.hpp"
#include "seisph/errors.hpp"
#include "seisph/motion.hpp"
#include "seisph/plot.hpp"
#include "seisph/registry.hpp"

namespace fs = std::filesystem;

namespace seisph {

std::size_t peak_rss_bytes() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<std::size_t>(ru.ru_maxrss) * 1024;  // Linux reports KiB
}

// On a failure (a full disk, a file-size limit) the temporary is removed and the message names
// the file and the system's reason; the previous file, if any, stays whole.
void write_file_atomic(const fs::path& path, const std::string& content) {
    const fs::path tmp = path.string() + ".tmp";
    const auto fail = [&](int err) {
        ::unlink(tmp.c_str());
        throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(err) +
                                 (err == ENOSPC   ? " (the disk is full)"
                                  : err == EFBIG  ? " (a file-size limit, ulimit -f?)"
                                  : err == EDQUOT ? " (a disk quota)"
                                                  : ""));
    };
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
        throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
    const char* p = content.data();
    std::size_t left = content.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int err = n < 0 ? errno : EIO;
            ::close(fd);
            fail(err);
        }
        p += n, left -= static_cast<std::size_t>(n);
    }
    if (::close(fd) != 0) fail(errno);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) fail(ec.value());
}

namespace {
// VTK binary inline data: base64 of (UInt32 byte count, raw little-endian data).
std::string base64(const std::vector<unsigned char>& in) {
    static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((in.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        const unsigned v = in[i] << 16 | in[i + 1] << 8 | in[i + 2];
        out += tbl[v >> 18 & 63], out += tbl[v >> 12 & 63], out += tbl[v >> 6 & 63],
            out += tbl[v & 63];
    }
    if (i + 1 == in.size()) {
        const unsigned v = in[i] << 16;
        out += tbl[v >> 18 & 63], out += tbl[v >> 12 & 63], out += "==";
    } else if (i + 2 == in.size()) {
        const unsigned v = in[i] << 16 | in[i + 1] << 8;
        out += tbl[v >> 18 & 63], out += tbl[v >> 12 & 63], out += tbl[v >> 6 & 63], out += '=';
    }
    return out;
}

template <class T>
std::string vtk_block(const std::vector<T>& data) {
    std::vector<unsigned char> raw(4 + data.size() * sizeof(T));
    const std::uint32_t bytes = static_cast<std::uint32_t>(data.size() * sizeof(T));
    std::memcpy(raw.data(), &bytes, 4);
    std::memcpy(raw.data() + 4, data.data(), data.size() * sizeof(T));
    return base64(raw);
}

template <class T>
void vtk_array(std::ostringstream& os, const char* type, const std::string& name, int comps,
               const std::vector<T>& d) {
    os << "<DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\""
       << comps << "\" format=\"binary\">\n"
       << vtk_block(d) << "\n</DataArray>\n";
}
}  // namespace

RunWriter::RunWriter(fs::path dir, bool progress_on_terminal, bool quiet)
    : dir_(std::move(dir)), tty_(progress_on_terminal), quiet_(quiet) {}

void RunWriter::on_start(const Engine& e) {
    fs::create_directories(dir_ / "vtk");
    fs::create_directories(dir_ / "particles");
    for (std::size_t k = 0; k < e.monitor_ids().size(); ++k) {
        MonitorSeries s;
        s.name = e.config().monitors[k].name;
        s.particle_id = e.monitor_ids()[k];
        monitors_.push_back(std::move(s));
    }
    for (const auto& st : e.config().stages) shaken_ = shaken_ || st.shaken();
    le_ = slope_limit_equilibrium(e.config());
    if (shaken_ && le_.applicable) {
        const ParticleStore& ps = e.particles();
        const FieldId f0 = ps.require(field::pos0);
        std::vector<Kind> kind(ps.size());
        std::array<std::vector<double>, kDim> pos0;
        for (int d = 0; d < kDim; ++d) pos0[d].resize(ps.size());
        for (std::size_t i = 0; i < ps.size(); ++i) {
            kind[ps.id[i]] = ps.kind[i];
            for (int d = 0; d < kDim; ++d) pos0[d][ps.id[i]] = ps.data(f0, d)[i];
        }
        in_mass_ = sliding_mass_members(le_, kind, pos0);
    }
}

void RunWriter::on_monitor_sample(const Engine& e) {
    const double t_slip = e.config().post.primary_slip_time;
    if (t_slip > 0 && primary_slip_.members() == nullptr && e.time() >= t_slip * (1 - 1e-12))
        primary_slip_ = primary_slip_metrics(e.config(), post_particles(e));
    if (shaken_) {
        // The input motion as a monitor of its own: the base, in the same time base.
        const BaseMotion b = e.base_motion(e.time());
        base_.name = "base_input";
        base_.t.push_back(e.time());
        constexpr int up = kDim - 1;  // the "y" columns are the vertical ones (z in 3D)
        base_.x.push_back(b.disp[0]), base_.y.push_back(b.disp[up]);
        base_.ux.push_back(b.disp[0]), base_.uy.push_back(b.disp[up]);
        base_.vx.push_back(b.vel[0]), base_.vy.push_back(b.vel[up]);
        base_.ax.push_back(b.acc[0]), base_.ay.push_back(b.acc[up]);
    }
    const ParticleStore& ps = e.particles();
    const FieldId fp = ps.require(field::pos), fr = e.displacement_reference(),
                  fv = ps.require(field::vel), fa = ps.require(field::acc);
    if (!in_mass_.empty()) {
        // Mass-weighted means over the sliding mass: centroid, displacement, velocity and
        // acceleration (total force over total mass, the k_ave g of Makdisi & Seed 1978).
        const double* mass = ps.data(ps.require(field::mass));
        double M = 0, s[4][kDim] = {};
        for (std::size_t i = 0; i < ps.size(); ++i) {
            if (!in_mass_[ps.id[i]]) continue;
            const double mi = mass[i];
            M += mi;
            for (int d = 0; d < kDim; ++d) {
                s[0][d] += mi * ps.data(fp, d)[i];
                s[1][d] += mi * (ps.data(fp, d)[i] - ps.data(fr, d)[i]);
                s[2][d] += mi * ps.data(fv, d)[i];
                s[3][d] += mi * ps.data(fa, d)[i];
            }
        }
        const double w = M > 0 ? 1.0 / M : 0.0;
        sliding_.name = "sliding_mass";
        sliding_.t.push_back(e.time());
        sliding_.x.push_back(w * s[0][0]), sliding_.y.push_back(w * s[0][kDim - 1]);
        sliding_.ux.push_back(w * s[1][0]), sliding_.uy.push_back(w * s[1][kDim - 1]);
        sliding_.vx.push_back(w * s[2][0]), sliding_.vy.push_back(w * s[2][kDim - 1]);
        sliding_.ax.push_back(w * s[3][0]), sliding_.ay.push_back(w * s[3][kDim - 1]);
    }
    for (auto& m : monitors_) {
        const std::uint32_t i = e.index_of(m.particle_id);
        m.t.push_back(e.time());
        m.x.push_back(ps.data(fp, 0)[i]);
        constexpr int up = kDim - 1;  // the "y" columns are the vertical ones (z in 3D)
        m.y.push_back(ps.data(fp, up)[i]);
        m.ux.push_back(ps.data(fp, 0)[i] - ps.data(fr, 0)[i]);
        m.uy.push_back(ps.data(fp, up)[i] - ps.data(fr, up)[i]);
        m.vx.push_back(ps.data(fv, 0)[i]);
        m.vy.push_back(ps.data(fv, up)[i]);
        m.ax.push_back(ps.data(fa, 0)[i]);
        m.ay.push_back(ps.data(fa, up)[i]);
    }
}

void RunWriter::on_snapshot(const Engine& e) {
    char name[64];
    std::snprintf(name, sizeof name, "snap_%05zu.vtu", snapshots_.size());
    write_vtu(e, dir_ / "vtk" / name);
    snapshots_.emplace_back(e.time(), std::string("vtk/") + name);
}

void RunWriter::on_progress(const Engine& e, double fraction) {
    if (quiet_) return;
    const double now =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    const bool final = fraction >= 1.0;
    const double every = tty_ ? 0.5 : 10.0;
    if (!final && now - last_progress_wall_ < every) return;
    const double elapsed = now - last_progress_wall_;
    const double rate =
        last_progress_wall_ > 0 ? (e.stats().steps - last_progress_steps_) / elapsed : 0;
    last_progress_wall_ = now;
    last_progress_steps_ = e.stats().steps;
    const double left = e.end_time() - e.time();
    const double eta = rate > 0 && e.dt() > 0 ? left / e.dt() / rate : 0;
    char line[200];
    std::snprintf(line, sizeof line,
                  "t = %.4g / %.4g s  (%3.0f%%)  step %zu  dt %.3g s  %.0f steps/s  ETA %.0f s",
                  e.time(), e.end_time(), 100 * fraction, e.stats().steps, e.dt(), rate, eta);
    if (tty_)
        std::cerr << "\r" << line << "   " << (final ? "\n" : "") << std::flush;
    else
        std::cerr << line << "\n";
}

void RunWriter::write_vtu(const Engine& e, const fs::path& file) const {
    const ParticleStore& ps = e.particles();
    const std::size_t n = ps.size();
    const FieldId fp = ps.require(field::pos), fr = e.displacement_reference(),
                  fv = ps.require(field::vel), fs = ps.require(field::stress),
                  frho = ps.require(field::rho);
    std::vector<double> pts(3 * n, 0.0), u(3 * n, 0.0), v(3 * n, 0.0), stress(9 * n), rho(n);
    std::vector<std::int32_t> kind(n), mat(n), id(n), conn(n), offs(n);
    std::vector<std::uint8_t> types(n, 1);  // VTK_VERTEX
    for (std::size_t i = 0; i < n; ++i) {
        for (int d = 0; d < kDim; ++d) {
            pts[3 * i + d] = ps.data(fp, d)[i];
            u[3 * i + d] = ps.data(fp, d)[i] - ps.data(fr, d)[i];
            v[3 * i + d] = ps.data(fv, d)[i];
        }
        double s[6] = {};  // xx yy zz xy xz yz (2D: the stored four, out-of-plane shears zero)
        for (int c = 0; c < kStressComponents; ++c) s[c] = ps.data(fs, c)[i];
        const double full[9] = {s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2]};
        std::copy(full, full + 9, stress.begin() + 9 * i);
        rho[i] = ps.data(frho)[i];
        kind[i] = static_cast<std::int32_t>(ps.kind[i]);
        mat[i] = ps.material[i];
        id[i] = static_cast<std::int32_t>(ps.id[i]);
        conn[i] = static_cast<std::int32_t>(i);
        offs[i] = static_cast<std::int32_t>(i + 1);
    }
    std::ostringstream os;
    os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
          "byte_order=\"LittleEndian\" "
          "header_type=\"UInt32\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\""
       << n << "\" NumberOfCells=\"" << n
       << "\">\n<PointData Scalars=\"kind\" Vectors=\"displacement\">\n";
    vtk_array(os, "Int32", "kind", 1, kind);
    vtk_array(os, "Int32", "material", 1, mat);
    vtk_array(os, "Int32", "id", 1, id);
    vtk_array(os, "Float64", "displacement", 3, u);
    vtk_array(os, "Float64", "velocity", 3, v);
    vtk_array(os, "Float64", "density", 1, rho);
    vtk_array(os, "Float64", "stress", 9, stress);
    if (ps.has(field::eps_p)) {
        const double* ep = ps.data(ps.require(field::eps_p));
        vtk_array(os, "Float64", "eps_p", 1, std::vector<double>(ep, ep + n));
    }
    os << "</PointData>\n<Points>\n";
    vtk_array(os, "Float64", "Points", 3, pts);
    os << "</Points>\n<Cells>\n";
    vtk_array(os, "Int32", "connectivity", 1, conn);
    vtk_array(os, "Int32", "offsets", 1, offs);
    vtk_array(os, "UInt8", "types", 1, types);
    os << "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    write_file_atomic(file, os.str());
}

void write_post_columns(csv::Writer& w, double shear_strain, int sheared, int moved) {
    w.g(shear_strain, 6).integer(sheared).integer(moved).end();
}

void RunWriter::write_csv(const Engine& e, const fs::path& file, const PostResult& post) const {
    const ParticleStore& ps = e.particles();
    const FieldId fp = ps.require(field::pos), f0 = ps.require(field::pos0),
                  fr = e.displacement_reference(), fv = ps.require(field::vel),
                  fs = ps.require(field::stress), frho = ps.require(field::rho);
    const FieldId fe = ps.find(field::eps_p);
    // Positions, displacements, velocities and eps_p exact (seisph post reads them back);
    // density and stress at 7 digits, the post fields at 6.
    csv::Writer w;
    w.reserve(ps.size() * 250);
    w.text(kDim == 2 ? "id,kind,material,x,y,x0,y0,ux,uy,vx,vy,density,sxx,syy,szz,sxy,eps_p,"
                       "shear_strain,sheared,moved"
                     : "id,kind,material,x,y,z,x0,y0,z0,ux,uy,uz,vx,vy,vz,density,sxx,syy,szz,"
                       "sxy,sxz,syz,eps_p,shear_strain,sheared,moved")
        .end();
    // Rows in original id order: a user comparing two runs line by line expects that.
    std::vector<std::uint32_t> by_id(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) by_id[ps.id[i]] = static_cast<std::uint32_t>(i);
    for (std::size_t k = 0; k < by_id.size(); ++k) {
        const std::uint32_t i = by_id[k];
        w.integer(ps.id[i]).text(kind_name(ps.kind[i])).text(e.group_name(i));
        for (FieldId f : {fp, f0})
            for (int d = 0; d < kDim; ++d) w.exact(ps.data(f, d)[i]);
        for (int d = 0; d < kDim; ++d) w.exact(ps.data(fp, d)[i] - ps.data(fr, d)[i]);
        for (int d = 0; d < kDim; ++d) w.exact(ps.data(fv, d)[i]);
        w.g(ps.data(frho)[i], 7);
        for (int c = 0; c < kStressComponents; ++c) w.g(ps.data(fs, c)[i], 7);
        w.exact(fe >= 0 ? ps.data(fe)[i] : 0.0);
        write_post_columns(w, post.shear_strain[k], post.sheared[k], post.moved[k]);
    }
    write_file_atomic(file, w.str());
}

void write_input_motion_csv(const fs::path& file, const motion::InputMotion& in) {
    csv::Writer w;
    w.comment("applied base acceleration, sampled " + in.grid).row({"time_s", "ax_m_s2", "ay_m_s2"});
    for (std::size_t k = 0; k < in.ax.size(); ++k)
        w.exact(in.t0 + static_cast<double>(k) * in.dt).exact(in.ax[k]).exact(in.ay[k]).end();
    write_file_atomic(file, w.str());
}

void RunWriter::write_monitors() const {
    csv::Writer w;
    w.row({"time_s", "monitor", "x_m", "y_m", "ux_m", "uy_m", "vx_m_s", "vy_m_s", "ax_m_s2",
           "ay_m_s2"});
    std::vector<const MonitorSeries*> all;
    for (const auto& m : monitors_) all.push_back(&m);
    if (shaken_) all.push_back(&base_);
    if (!sliding_.t.empty()) all.push_back(&sliding_);
    for (const MonitorSeries* mp : all) {
        const MonitorSeries& m = *mp;
        for (std::size_t k = 0; k < m.t.size(); ++k) {
            w.exact(m.t[k]).text(m.name);
            for (double v : {m.x[k], m.y[k], m.ux[k], m.uy[k], m.vx[k], m.vy[k], m.ax[k], m.ay[k]})
                w.exact(v);
            w.end();
        }
    }
    write_file_atomic(dir_ / "monitors.csv", w.str());
}

Json RunWriter::finish(const Engine& e, const std::string& status, const std::string& diagnosis,
                       double failure_time) {
    const RunStats& st = e.stats();
    const auto t0 = std::chrono::steady_clock::now();
    // Metrics, slip surfaces and pictures from the same particle arrays `seisph post` reads
    // back from the files.
    const PostParticles pp = post_particles(e);
    std::vector<motion::AppliedMotion> applied;
    for (std::size_t k = 0; k < e.stage_reports().size(); ++k)
        if (const GroundMotion* gm = e.stage_motion(static_cast<int>(k)))
            applied.push_back({gm, e.stage_reports()[k].t_start, e.stage_reports()[k].t_end});
    const motion::InputMotion input = motion::sample_input(applied);
    if (!input.empty()) write_input_motion_csv(dir_ / "input_motion.csv", input);
    const PostResult post = post_process(e.config(), pp, monitors_, base_, le_, sliding_, &input);
    write_vtu(e, dir_ / "vtk" / "final.vtu");
    if (e.config().output.particles_csv) write_csv(e, dir_ / "particles" / "final.csv", post);
    write_monitors();
    write_post_files(dir_, e.config(), pp, monitors_, base_, post, status);
    {
        std::ostringstream pvd;
        pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" "
               "version=\"0.1\">\n<Collection>\n";
        // Each time once: a snapshot taken at the end time is listed as final.vtu only.
        const auto text = [](double t) {
            std::ostringstream os;
            os << t;
            return os.str();
        };
        const std::string end = text(e.time());
        for (const auto& [t, f] : snapshots_)
            if (text(t) != end)
                pvd << "<DataSet timestep=\"" << text(t) << "\" file=\"" << f << "\"/>\n";
        pvd << "<DataSet timestep=\"" << end
            << "\" file=\"vtk/final.vtu\"/>\n</Collection>\n</VTKFile>\n";
        write_file_atomic(dir_ / "case.pvd", pvd.str());
    }
    write_file_atomic(dir_ / "resolved.toml", e.config().resolved_toml);
    if (status != "ok")
        verification_ = VerificationResult{};
    else if (e.config().verification.kind == "harmonic_amplification")
        verification_ = verify_harmonic_amplification(e, monitors_, base_);
    else if (e.config().verification.kind == "resonance")
        verification_ = verify_resonance(e, monitors_, base_);
    else
        verification_ = verify(e, monitors_);
    const double out_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    Json j = Json::object();
    j["case"] = e.config().name;
    j["status"] = status;
    if (!diagnosis.empty()) j["diagnosis"] = diagnosis;
    if (std::isfinite(failure_time)) {
        j["failure_time_s"] = failure_time;
        j["state_time_s"] = e.time();
    }
    j["dimension"] = kDim;
    j["particles"]["total"] = e.particles().size();
    j["particles"]["soil"] = e.count(Kind::soil);
    j["particles"]["boundary"] = e.particles().size() - e.count(Kind::soil);
    j["particles"]["wall"] = e.count(Kind::wall);
    j["particles"]["fixity"] = e.count(Kind::fixity);
    j["particles"]["free_field"] = e.count(Kind::free_field);
    j["steps"] = st.steps;
    j["sim_time_s"] = st.sim_time;
    j["wall_s"] = st.wall_s;
    j["threads"] = omp_get_max_threads();
    j["particle_steps_per_s"] =
        st.wall_s > 0 ? e.particles().size() * static_cast<double>(st.steps) / st.wall_s : 0.0;
    j["soil_particle_steps_per_s"] =
        st.wall_s > 0 ? st.dynamic_particles * static_cast<double>(st.steps) / st.wall_s : 0.0;
    j["peak_rss_bytes"] = peak_rss_bytes();
    j["bytes_per_particle"] = e.bytes() / std::max<std::size_t>(1, e.particles().size());
    j["dt_s"]["min"] = st.min_dt;
    j["dt_s"]["max"] = st.max_dt;
    j["neighbour_rebuilds"] = st.neighbour_rebuilds;
    {
        Json::Array stages;  // how each stage ended (stop_at_rest may end one early)
        for (std::size_t k = 0; k < e.stage_reports().size(); ++k) {
            const StageReport& r = e.stage_reports()[k];
            Json sj = Json::object();
            sj["name"] = r.name;
            sj["t_start_s"] = r.t_start;
            sj["t_end_s"] = r.t_end;
            sj["stopped_at_rest"] = r.stopped_at_rest;
            if (k < e.config().stages.size() && e.config().stages[k].stop_at_rest > 0) {
                sj["peak_kinetic_energy_J"] = r.peak_kinetic_energy;
                sj["end_kinetic_energy_J"] = r.end_kinetic_energy;
            }
            stages.push_back(std::move(sj));
        }
        j["stages"] = Json(stages);
    }
    for (int k = 0; k < PhaseTimers::count; ++k) {
        double v = st.timers.seconds[k];
        if (k == PhaseTimers::output) v += out_s;
        j["timers"][PhaseTimers::names[k]] = v;
    }
    if (const auto r = e.rank_report()) {  // across MPI ranks: rank 0's communication
        Json m = Json::object();
        m["ranks"] = r->ranks;
        m["exchange_s"] = r->exchange_s;
        m["reduce_s"] = r->reduce_s;
        m["rebuild_s"] = r->rebuild_s;
        m["gather_s"] = r->gather_s;
        m["imbalance"] = r->imbalance;
        m["ghosts"] = r->ghosts;
        m["rebalances"] = r->rebalances;
        m["rebalance_threshold"] = r->rebalance_threshold;
        j["mpi"] = m;
    }
    for (PluginKind k :
         {PluginKind::constitutive, PluginKind::boundary, PluginKind::ground_motion}) {
        Json::Array names;
        for (const auto& n : e.plugin_names(k)) names.emplace_back(n);
        j["plugins"][plugin_kind_name(k)] = Json(names);
    }
    j["metrics"] = post.metrics;
    // Read during the run (the state at its time is gone by now); null when the run ended first.
    if (e.config().post.primary_slip_time > 0) j["metrics"]["primary_slip"] = primary_slip_;
    if (verification_.kind != "none" && !verification_.kind.empty())
        j["metrics"]["verification"][verification_.kind] = verification_.values;
    write_file_atomic(dir_ / "summary.json", j.dump() + "\n");
    return j;
}

// ---------------------------------------------------------------- checkpoint state

namespace {
void put_series(StateWriter& w, const MonitorSeries& m) {
    w.put_string(m.name);
    w.put(m.particle_id);
    for (const auto* v : {&m.t, &m.x, &m.y, &m.ux, &m.uy, &m.vx, &m.vy, &m.ax, &m.ay})
        w.put_vector(*v);
}
MonitorSeries get_series(StateReader& r) {
    MonitorSeries m;
    m.name = r.get_string();
    m.particle_id = r.get<std::uint32_t>();
    for (auto* v : {&m.t, &m.x, &m.y, &m.ux, &m.uy, &m.vx, &m.vy, &m.ax, &m.ay})
        *v = r.get_vector<double>();
    return m;
}
}  // namespace

void RunWriter::save_state(std::vector<std::uint8_t>& out) const {
    StateWriter w{out};
    w.put(static_cast<std::uint64_t>(monitors_.size()));
    for (const auto& m : monitors_) put_series(w, m);
    put_series(w, base_);
    put_series(w, sliding_);
    w.put(static_cast<std::uint64_t>(snapshots_.size()));
    for (const auto& [t, f] : snapshots_) w.put(t), w.put_string(f);
    w.put_string(primary_slip_.members() ? primary_slip_.dump(0) : std::string());
}

void RunWriter::load_state(std::span<const std::uint8_t> in) {
    StateReader r{in};
    const auto n = r.get<std::uint64_t>();
    if (n != monitors_.size())
        throw InputError("checkpoint does not fit this case: " + std::to_string(n) +
                         " monitors recorded, " + std::to_string(monitors_.size()) +
                         " in the case");
    for (auto& m : monitors_) {
        MonitorSeries s = get_series(r);
        if (s.name != m.name || s.particle_id != m.particle_id)
            throw InputError("checkpoint does not fit this case: monitor '" + s.name +
                             "' where the case has '" + m.name + "'");
        m = std::move(s);
    }
    base_ = get_series(r);
    sliding_ = get_series(r);
    const auto ns = r.get<std::uint64_t>();
    snapshots_.clear();
    for (std::uint64_t k = 0; k < ns; ++k) {
        const double t = r.get<double>();
        snapshots_.emplace_back(t, r.get_string());
    }
    primary_slip_ = Json();
    if (!r.done()) {  // absent from checkpoints written before primary_slip existed
        const std::string ps = r.get_string();
        if (!ps.empty()) primary_slip_ = parse_json_text(ps, "checkpoint: primary_slip");
    }
    if (!r.done())
        throw InputError(
            "checkpoint does not fit this case: unexpected bytes after the writer state");
}

}  // namespace seisph
