// SPH smoothing kernels, normalised in kDim dimensions. Both have support radius 2h.
//   cubic B-spline (Monaghan & Lattanzio 1985), the paper's choice;
//   Wendland C2 (Wendland 1995), which does not pair at large h (Dehnen & Aly 2012).
// Evaluation is inline: kernels are called in the pair loop and must not be virtual.
#pragma once

#include <cmath>
#include <numbers>
#include <string>

#include "seisph/types.hpp"

namespace seisph {

enum class KernelType { cubic_spline, wendland_c2 };

KernelType kernel_from_name(const std::string& name);  // throws std::invalid_argument
const char* kernel_name(KernelType t);

struct CubicSpline {
    static constexpr double support_q = 2.0;
    static constexpr double sigma_unit() {
        if constexpr (kDim == 2)
            return 10.0 / (7.0 * std::numbers::pi);
        else
            return 1.0 / std::numbers::pi;
    }
    static double w_q(double q) {
        if (q < 1.0) return 1.0 - 1.5 * q * q + 0.75 * q * q * q;
        if (q < 2.0) {
            const double t = 2.0 - q;
            return 0.25 * t * t * t;
        }
        return 0.0;
    }
    static double dw_q(double q) {
        if (q < 1.0) return -3.0 * q + 2.25 * q * q;
        if (q < 2.0) {
            const double t = 2.0 - q;
            return -0.75 * t * t;
        }
        return 0.0;
    }
};

struct WendlandC2 {
    static constexpr double support_q = 2.0;
    static constexpr double sigma_unit() {
        if constexpr (kDim == 2)
            return 7.0 / (4.0 * std::numbers::pi);
        else
            return 21.0 / (16.0 * std::numbers::pi);
    }
    static double w_q(double q) {
        if (q >= 2.0) return 0.0;
        const double t = 1.0 - 0.5 * q;
        const double t2 = t * t;
        return t2 * t2 * (2.0 * q + 1.0);
    }
    static double dw_q(double q) {
        if (q >= 2.0) return 0.0;
        const double t = 1.0 - 0.5 * q;
        return -5.0 * q * t * t * t;
    }
};

/// A kernel of smoothing length h: W(r), and F(r) = (dW/dr)/r so that
/// grad_i W_ij = (x_i - x_j) F(r_ij).
template <class Shape>
class KernelT {
  public:
    explicit KernelT(double h) : h_(h), inv_h_(1.0 / h) {
        sigma_ = Shape::sigma_unit() / std::pow(h, kDim);
    }
    double h() const { return h_; }
    double support() const { return Shape::support_q * h_; }
    double W(double r) const { return sigma_ * Shape::w_q(r * inv_h_); }
    double F(double r) const {
        if (r <= 0.0) return 0.0;
        return sigma_ * Shape::dw_q(r * inv_h_) * inv_h_ / r;
    }

  private:
    double h_, inv_h_, sigma_;
};

/// Type-erased kernel for code outside hot loops (boundary set-up, diagnostics). Hot loops
/// dispatch once on type() and use KernelT<Shape> directly.
class Kernel {
  public:
    Kernel(KernelType type, double h) : type_(type), h_(h) {}
    KernelType type() const { return type_; }
    double h() const { return h_; }
    double support() const { return 2.0 * h_; }
    double W(double r) const {
        return type_ == KernelType::cubic_spline ? KernelT<CubicSpline>(h_).W(r)
                                                 : KernelT<WendlandC2>(h_).W(r);
    }
    double F(double r) const {
        return type_ == KernelType::cubic_spline ? KernelT<CubicSpline>(h_).F(r)
                                                 : KernelT<WendlandC2>(h_).F(r);
    }

  private:
    KernelType type_;
    double h_;
};

/// The artificial stress's pair factor f^n, f = W(r)/W(dx) (Monaghan 2000); 0 outside the support.
double artificial_stress_factor(const Kernel& K, double r, double dx, double n);

/// The artificial stress's first-moment ratio over a square lattice of spacing dx:
/// kappa = sum_j x_j^2 F(r_j) f_j^n / sum_j x_j^2 F(r_j), f = W(r)/W(dx). Gray's term
/// sum_j m_j f^n (R_i + R_j) grad W_ij is kappa times the divergence of a linear field R in the
/// bulk; artificial_stress_form = "consistent" uses f^n - kappa, which has no first moment.
double artificial_stress_kappa(const Kernel& K, double dx, double n);

}  // namespace seisph
