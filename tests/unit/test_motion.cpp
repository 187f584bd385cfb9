// motion.cpp: processing, filters, integration and sampling of ground motions, against closed
// forms. The readers (PEER, K-NET, CSV) are tested with the record plugin
// (plugins/ground_motion/record/test_record.cpp), which uses them.
#include <doctest/doctest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "seisph/errors.hpp"
#include "seisph/motion.hpp"

using namespace seisph;
namespace m = seisph::motion;

namespace {
constexpr double pi = std::numbers::pi;

// |H(e^{i 2 pi f dt})|^2 of a cascade, evaluated from its coefficients:
// H_k(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
double gain2(const std::vector<m::Biquad>& s, double f, double dt) {
    const std::complex<double> zi = std::polar(1.0, -2 * pi * f * dt);  // z^-1
    std::complex<double> h = 1;
    for (const m::Biquad& q : s)
        h *= (q.b0 + q.b1 * zi + q.b2 * zi * zi) / (1.0 + q.a1 * zi + q.a2 * zi * zi);
    return std::norm(h);
}

// A motion given by a sampled acceleration (SampledMotion), built from the samples here.
class Samples final : public m::SampledMotion {
  public:
    Samples(double dt, std::vector<double> a, double start, int axis = 0) {
        track_.k = m::integrate({dt, std::move(a)});
        track_.start = start;
        track_.axis = axis;
    }
};
}  // namespace

// Moved from plugins/ground_motion/record/test_record.cpp (unchanged): motion:: alone.
TEST_CASE("processing: integration, taper, zero-phase high-pass, polynomial detrend") {
    // Symplectic Euler of a = 1: v_n = n dt, u_n = dt^2 n (n + 1) / 2.
    const m::Kinematics k = m::integrate({0.1, std::vector<double>(10, 1.0)});
    REQUIRE(k.u.size() == 11);
    CHECK(k.v[10] == doctest::Approx(1.0));
    CHECK(k.u[10] == doctest::Approx(0.01 * 55));
    CHECK(m::interpolate(k.v, 0.1, 0.25) == doctest::Approx(0.25));

    std::vector<double> ones(101, 1.0);
    m::cosine_taper(ones, 0.01, 0.1);
    CHECK(ones[0] == 0.0);
    CHECK(ones[100] == 0.0);
    CHECK(ones[5] == doctest::Approx(0.5));
    CHECK(ones[50] == 1.0);

    // Forward-backward Butterworth: |H|^2 = 1/2 at the corner, ~1 a decade above, ~0 a decade
    // below.
    const double dt = 0.01, fc = 0.5;
    auto gain = [&](double f) {
        std::vector<double> x(6000);
        for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * M_PI * f * double(i) * dt);
        m::highpass_zero_phase(x, dt, fc, 4);
        double peak = 0;
        for (std::size_t i = 2000; i < 4000; ++i) peak = std::max(peak, std::abs(x[i]));
        return peak;
    };
    CHECK(gain(fc) == doctest::Approx(0.5).epsilon(0.01));
    CHECK(gain(10 * fc) == doctest::Approx(1.0).epsilon(0.01));
    CHECK(gain(0.1 * fc) < 1e-6);

    // A constant offset drifts as t^2, a basis function: the detrend removes it entirely.
    std::vector<double> offset(2000, 0.01);
    m::detrend_polynomial(offset, 0.01);
    CHECK(m::peak_abs(offset) < 1e-10);
    CHECK_THROWS_AS(m::butterworth_highpass(60, 0.01, 4), InputError);
}

TEST_CASE("motion: Butterworth sections have the bilinear-transformed Butterworth response") {
    // With the corner pre-warped, K = tan(pi fc dt), the digital Butterworth of order N has
    // |H|^2 = 1 / (1 + (W / K)^2N) (low-pass) and 1 / (1 + (K / W)^2N) (high-pass), where
    // W = tan(pi f dt): 1/2 at the corner, 1 and 0 at f = 0 and at Nyquist.
    const double dt = 0.01, fc = 2.0, K = std::tan(pi * fc * dt);
    for (int order : {1, 2, 3, 4}) {
        CAPTURE(order);
        const auto lp = m::butterworth_lowpass(fc, dt, order);
        const auto hp = m::butterworth_highpass(fc, dt, order);
        CHECK(lp.size() == std::size_t((order + 1) / 2));  // pole pairs, and one real pole
        CHECK(gain2(lp, fc, dt) == doctest::Approx(0.5).epsilon(1e-12));
        CHECK(gain2(hp, fc, dt) == doctest::Approx(0.5).epsilon(1e-12));
        CHECK(gain2(lp, 0.0, dt) == doctest::Approx(1.0).epsilon(1e-12));
        CHECK(gain2(hp, 0.0, dt) < 1e-20);
        CHECK(gain2(hp, 0.5 / dt, dt) == doctest::Approx(1.0).epsilon(1e-12));
        CHECK(gain2(lp, 0.5 / dt, dt) < 1e-20);
        for (double f : {0.3, 1.0, 5.0, 20.0, 45.0}) {
            const double r = std::tan(pi * f * dt) / K;
            CHECK(gain2(lp, f, dt) == doctest::Approx(1 / (1 + std::pow(r, 2 * order))));
            CHECK(gain2(hp, f, dt) == doctest::Approx(1 / (1 + std::pow(1 / r, 2 * order))));
        }
    }
    CHECK_THROWS_AS(m::butterworth_lowpass(50.0, dt, 4), InputError);  // at Nyquist
    CHECK_THROWS_AS(m::butterworth_lowpass(0.0, dt, 4), InputError);
    CHECK_THROWS_AS(m::butterworth_highpass(1.0, dt, 0), InputError);
}

TEST_CASE("motion: filter runs the recursion y_n = b0 x_n + b1 x_(n-1) - a1 y_(n-1)") {
    // One first-order section y_n = x_n + 0.5 y_(n-1): the impulse response is 0.5^n; a second
    // section (a pure gain of 2) doubles it.
    std::vector<double> x = {1, 0, 0, 0, 0};
    const std::vector<m::Biquad> s = {{1, 0, 0, -0.5, 0}, {2, 0, 0, 0, 0}};
    m::filter(s, x);
    CHECK(x == std::vector<double>{2, 1, 0.5, 0.25, 0.125});
    // Zero-phase low-pass of a constant (padded with its end values) is the constant, to the
    // filter's start-up transient left after the 1.5 N / fc pad (measured 3e-7 relative).
    std::vector<double> c(500, 3.0);
    m::lowpass_zero_phase(c, 0.01, 5.0, 4);
    for (double v : c) CHECK(v == doctest::Approx(3.0).epsilon(1e-6));
}

TEST_CASE("motion: peak, scale, mean and taper by hand") {
    std::vector<double> x = {1, -4, 2};
    CHECK(m::peak_abs(x) == 4);
    m::scale_to_peak(x, 2);  // factor 2 / 4
    CHECK(x == std::vector<double>{0.5, -2, 1});
    m::scale(x, -2);
    CHECK(x == std::vector<double>{-1, 4, -2});
    std::vector<double> zero(4, 0.0);
    m::scale_to_peak(zero, 5);  // all zero: no-op, not NaN
    CHECK(zero == std::vector<double>(4, 0.0));
    std::vector<double> y = {1, 2, 3, 6};  // mean 3
    m::remove_mean(y);
    CHECK(y == std::vector<double>{-2, -1, 0, 3});
    // Taper over 0.04 s at dt = 0.01: m = 4 samples, w_k = (1 - cos(pi k / 4)) / 2.
    std::vector<double> t(20, 1.0);
    m::cosine_taper(t, 0.01, 0.04);
    CHECK(t[0] == 0.0);
    CHECK(t[1] == doctest::Approx((1 - std::cos(pi / 4)) / 2));
    CHECK(t[2] == doctest::Approx(0.5));
    CHECK(t[18] == doctest::Approx((1 - std::cos(pi / 4)) / 2));
    CHECK(t[4] == 1.0);
    CHECK(t[15] == 1.0);
    CHECK(m::to_si(m::Units::g) == m::kStandardGravity);
    CHECK(m::to_si(m::Units::gal) == 0.01);
    CHECK(m::to_si(m::parse_units("m/s2")) == 1.0);
    CHECK_THROWS_AS(m::parse_units("m/s^2"), InputError);
    CHECK(m::parse_axis("vertical") == kDim - 1);
    CHECK_THROWS_AS(m::parse_baseline("linear"), InputError);
}

TEST_CASE("motion: integrate a ramp, interpolate and resample a linear signal exactly") {
    // a_k = k (dt = 0.5): v_(n+1) = v_n + dt n, so v_n = dt n (n - 1) / 2; u_(n+1) = u_n + dt
    // v_(n+1), so u_n = dt^2 sum_(j=1..n) j (j - 1) / 2 = dt^2 (n - 1) n (n + 1) / 6.
    const m::Kinematics k = m::integrate({0.5, {0, 1, 2, 3, 4, 5}});
    REQUIRE(k.a.size() == 7);
    CHECK(k.a.back() == 0.0);  // the closing zero
    CHECK(k.duration() == 3.0);
    for (int n = 0; n <= 6; ++n) {
        CHECK(k.v[n] == doctest::Approx(0.5 * n * (n - 1) / 2.0));
        CHECK(k.u[n] == doctest::Approx(0.25 * (n - 1) * n * (n + 1) / 6.0));
    }

    // x(t) = 3 + 2 t on t = 0, 0.1, .., 1: linear interpolation is exact; t is clamped.
    std::vector<double> x;
    for (int i = 0; i <= 10; ++i) x.push_back(3 + 2 * (0.1 * i));
    for (double t : {0.0, 0.03, 0.25, 0.5, 0.77, 0.999, 1.0})
        CHECK(m::interpolate(x, 0.1, t) == doctest::Approx(3 + 2 * t));
    CHECK(m::interpolate(x, 0.1, -1.0) == x.front());
    CHECK(m::interpolate(x, 0.1, 7.0) == x.back());
    CHECK(m::interpolate({}, 0.1, 0.5) == 0.0);

    // x = 1 + 4 t at uneven times: resampled on the mean step (0.4 / 4 = 0.1) from t = 0 with
    // as many samples, each exactly 1 + 4 t_k.
    const std::vector<double> tu = {0.0, 0.05, 0.2, 0.3, 0.4};
    std::vector<double> xu;
    for (double t : tu) xu.push_back(1 + 4 * t);
    const m::Series s = m::resample_uniform(tu, xu);
    CHECK(s.dt == doctest::Approx(0.1));
    REQUIRE(s.size() == 5);
    for (std::size_t i = 0; i < 5; ++i) CHECK(s.x[i] == doctest::Approx(1 + 4 * 0.1 * double(i)));
}

TEST_CASE("motion: acceleration from a velocity, and the peak of a sampled sine is A omega") {
    // v = 2 + 3 t: a = 3 on every interval, without a low-pass and with one at or above Nyquist.
    std::vector<double> t, v;
    for (int i = 0; i <= 50; ++i) t.push_back(0.01 * i + (i % 3 == 1 ? 0.002 : 0.0));
    t.back() = 0.5;
    for (double ti : t) v.push_back(2 + 3 * ti);
    for (double lp : {0.0, 50.0, 80.0}) {
        const m::Series a = m::acceleration_from_velocity(t, v, lp);
        REQUIRE(a.size() == t.size() - 1);
        for (double ak : a.x) CHECK(ak == doctest::Approx(3.0).epsilon(1e-9));
    }
    CHECK(m::acceleration_from_velocity(std::vector<double>{0, 1}, std::vector<double>{0, 1}, 0)
              .x.empty());  // fewer than 3 samples

    // v = A cos(omega t), 4 cycles of 2 Hz every 1 ms: |a| peaks at A omega (interior, where v
    // crosses zero). The difference quotient reads A 2 sin(omega dt / 2) / dt = A omega (1 -
    // (omega dt)^2 / 24), 7e-6 low; a 50 Hz low-pass passes 2 Hz with |H|^2 = 1 / (1 + 0.04^8).
    const double A = 0.3, w = 2 * pi * 2.0, dt = 1e-3;
    std::vector<double> ts, vs;
    for (int i = 0; i <= 2000; ++i) ts.push_back(dt * i), vs.push_back(A * std::cos(w * dt * i));
    CHECK(m::peak_acceleration(ts, vs, 0.0) == doctest::Approx(A * w).epsilon(1e-4));
    CHECK(m::peak_acceleration(ts, vs, 50.0) == doctest::Approx(A * w).epsilon(1e-3));
}

TEST_CASE("motion: exact integrals of sines, and a constant term") {
    // a = sin(tau) from rest at 0: v = 1 - cos(tau), u = tau - sin(tau).
    const m::Sine s{1.0, 1.0, 0.0};
    for (double tau : {0.5, pi, 4.0}) {
        const m::State1 st = m::integrate_sines({&s, 1}, 0.0, 0.0, 0.0, tau);
        CHECK(st.a == doctest::Approx(std::sin(tau)));
        CHECK(st.v == doctest::Approx(1 - std::cos(tau)));
        CHECK(st.u == doctest::Approx(tau - std::sin(tau)));
    }
    // A constant 3 (omega = 0, phase pi / 2) from tau0 = 1 with v0 = 2, u0 = 5, to tau = 3:
    // h = 2, v = 2 + 3 h = 8, u = 5 + 2 h + 1.5 h^2 = 15.
    const m::Sine c{3.0, 0.0, pi / 2};
    const m::State1 st = m::integrate_sines({&c, 1}, 1.0, 2.0, 5.0, 3.0);
    CHECK(st.a == doctest::Approx(3.0));
    CHECK(st.v == doctest::Approx(8.0));
    CHECK(st.u == doctest::Approx(15.0));
}

TEST_CASE("motion: a track is at rest before its start, sampled during, held at its end") {
    // a = 2 for 5 samples of 0.1 s from t = 1: v(1 + 0.5) = 1, u_5 = dt^2 2 (1 + .. + 5) = 0.3.
    const Samples rec(0.1, std::vector<double>(5, 2.0), 1.0, kDim - 1);
    const BaseMotion before = rec.at(0.99);
    CHECK(before.acc[kDim - 1] == 0.0);
    CHECK(before.disp[kDim - 1] == 0.0);
    const BaseMotion mid = rec.at(1.25);  // between samples 2 and 3: v = 0.5
    CHECK(mid.acc[kDim - 1] == doctest::Approx(2.0));
    CHECK(mid.vel[kDim - 1] == doctest::Approx(0.5));
    CHECK(mid.acc[0] == 0.0);  // the other axis
    const BaseMotion after = rec.at(9.0);
    CHECK(after.acc[kDim - 1] == 0.0);
    CHECK(after.vel[kDim - 1] == 0.0);
    CHECK(after.disp[kDim - 1] == doctest::Approx(0.3));
    CHECK(rec.sample_grid().origin == 1.0);
    CHECK(rec.sample_grid().dt == 0.1);

    // Two motions applied together: their sum, on their grid when they share one.
    const Samples h(0.1, std::vector<double>(5, 1.0), 1.0, 0);
    const m::SumOfMotions both({&rec, &h});
    const BaseMotion b = both.at(1.25);
    CHECK(b.acc[0] == doctest::Approx(1.0));
    CHECK(b.acc[kDim - 1] == doctest::Approx(2.0));
    CHECK(both.sample_grid().dt == 0.1);
    const Samples other(0.05, std::vector<double>(5, 1.0), 1.0, 0);
    CHECK(m::SumOfMotions({&rec, &other}).sample_grid().dt == 0.0);  // none shared
}

TEST_CASE("motion: the input of a run: the motion's samples in one stage, 0.5 ms for several") {
    // Samples at 1.0, 1.1, .., 1.5 (the closing zero included); a stage over [1.15, 1.4] takes
    // those at 1.2, 1.3, 1.4.
    const Samples rec(0.1, {1, 2, 3, 4, 5}, 1.0);
    const m::AppliedMotion one{&rec, 1.15, 1.4};
    const m::InputMotion in = m::sample_input({&one, 1});
    CHECK(in.t0 == doctest::Approx(1.2));
    CHECK(in.dt == 0.1);
    REQUIRE(in.ax.size() == 3);
    CHECK(in.ax[0] == doctest::Approx(3.0));
    CHECK(in.ax[2] == doctest::Approx(5.0));
    CHECK(in.pga_horizontal() == doctest::Approx(5.0));
    CHECK(in.pga_vertical() == 0.0);
    // Two stages, [1.0, 1.1] and [1.3, 1.4]: every 0.5 ms from 1.0 to 1.4 (801 samples), zero
    // in between.
    const m::AppliedMotion two[] = {{&rec, 1.0, 1.1}, {&rec, 1.3, 1.4}};
    const m::InputMotion in2 = m::sample_input(two);
    CHECK(in2.dt == m::kAnalyticInputDt);
    CHECK(in2.t0 == 1.0);
    REQUIRE(in2.ax.size() == 801);
    CHECK(in2.ax[400] == 0.0);                     // t = 1.2, between the windows
    CHECK(in2.ax[100] == doctest::Approx(1.5));    // t = 1.05: halfway from 1 to 2
    CHECK(in2.ax[700] == doctest::Approx(4.5));    // t = 1.35
    CHECK(m::sample_input({}).empty());            // no stage
    const m::AppliedMotion empty{&rec, 2.0, 2.0};  // a window of no length
    CHECK(m::sample_input({&empty, 1}).empty());
}
