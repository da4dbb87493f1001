// bond_kelvin_kernel.h -- creep of the parallel-bond cement: a Kelvin element in series with the
// bond's elastic springs, advanced by a PHYSICAL creep time increment dt_c (seconds of creep,
// the creep clock's increment, not the DEM time step).
//
// Pure inline functions, C++11, no LIGGGHTS includes. Tests: tests/kernels/test_bond_kelvin.cpp.
// Adaptor: src_ext/cohesion_model_parallel_bond.h (deck parameters pbKelvinRatio, pbKelvinTime).
//
// WHY. Stress corrosion (bond_degradation_kernel.h, law 1) makes creep strain only by breaking
// bonds; on the seed 000 direct-shear box that costs ~1e-5 shear strain per per cent of the
// specimen's bonds at 100 kPa (validation/results/seed000.md, "Where the bonds go"), so a rock
// that creeps ~1e-3 per stage AND keeps its cohesion cannot be represented. A Kelvin element
// gives decelerating creep of every loaded bond without consuming its strength (the cement's
// viscoelastic deformation; the Burgers model's Kelvin part, here on the bond, not the contact).
//
// MODEL. Normal and shear parts alike (the bond moments stay elastic). Total relative
// displacement of the bond u = u_e + u_k: the elastic spring (stiffness k̄·A, the parallel
// bond's) in series with a Kelvin element (spring K_k = k̄·A/φ, dashpot η_k):
//     F = k̄·A·u_e,        η_k·du_k/dt = F − K_k·u_k.
// In force units, K ≡ k̄·A·u_k (the force the Kelvin deformation has taken off the spring):
//     dK/dt = (φ·F − K)/τ,           τ = η_k/K_k   the retardation time [s],
//                                    φ = k̄·A/K_k   the creep ratio [-]: long-time creep
//                                                  displacement / elastic displacement.
// Step over dt_c with F frozen (exact for a constant F):
//     a = 1 − exp(−dt_c/τ),   d = (φ·F − K)·a,   K ← K + d,   F ← F − d
// (the spring unloads by what the Kelvin element takes up at fixed total displacement; the DEM
// steps that follow re-establish equilibrium, which is how the specimen creeps).
// The shear part is the same with vectors F_s, K_s ⊥ n; K_s is carried with the bond plane
// like F_s (projection keeping the magnitude, turn by the mean spin; carry_with_bond_plane).
//
// CLOSED FORMS (tests):
//  * constant force P (load control, F restored to P by equilibrium after each step):
//        u(t) = P/(k̄A) · [1 + φ·(1 − e^(−t/τ))]                    exact for any dt_c;
//  * fixed total displacement (relaxation, F + K = F0):
//        F(t) = F0 · [1 + φ·e^(−(1+φ)·t/τ)]/(1 + φ)                  (standard linear solid),
//    the frozen-force step converges to it with error O((1+φ)·dt_c/τ).
// STEP CONTROL: dt_c ≤ f·τ/(1+φ) (f the creep clock's fraction) keeps the relaxation error of a
// step below ~f and the force change per step below f·|φF − K|.
// UNITS: F, K in N; τ, dt_c in s; φ dimensionless. φ = 0 switches the element off.
#ifndef GEOMECH_BOND_KELVIN_KERNEL_H
#define GEOMECH_BOND_KELVIN_KERNEL_H

#include <cmath>
#include <limits>

#include "parallel_bond_kernel.h"

namespace geomech {
namespace bkelvin {

struct KelvinParams {
  double ratio;   // φ [-], >= 0 (0: off)
  double time;    // τ [s] of creep time, > 0
};

inline bool params_valid(const KelvinParams &p) { return p.ratio >= 0.0 && (p.ratio == 0.0 || p.time > 0.0); }
inline bool active(const KelvinParams &p) { return p.ratio > 0.0; }

// the fraction a = 1 − exp(−dt/τ) of the way to the Kelvin element's equilibrium in one step
inline double step_fraction(double dt, const KelvinParams &p) { return -std::expm1(-dt / p.time); }

// one creep step of a scalar force F with Kelvin state K (see above); a = step_fraction(dt)
inline void step(double &F, double &K, double phi, double a) {
  const double d = (phi * F - K) * a;
  K += d;
  F -= d;
}

inline void step3(double F[3], double K[3], double phi, double a) {
  for (int c = 0; c < 3; ++c) step(F[c], K[c], phi, a);
}

// largest creep increment of the step control (infinite when the element is off)
inline double max_dt(const KelvinParams &p, double fraction) {
  if (!active(p)) return std::numeric_limits<double>::infinity();
  return fraction * p.time / (1.0 + p.ratio);
}

// carry a vector ⊥ n with the bond plane over one DEM step, exactly as the bond carries F_s:
// projection onto the plane ⊥ the current n keeping |v|, turn about n by the pair's mean spin
inline void carry_with_bond_plane(double v[3], const double n[3], const double omega_i[3],
                                  const double omega_j[3], double dt) {
  pbond::project_keep_magnitude(v, n);
  const double spin = 0.5 * (pbond::dot3(omega_i, n) + pbond::dot3(omega_j, n)) * dt;
  if (spin == 0.0) return;
  double cs, sn;
  pbond::small_angle_sincos(spin, cs, sn);
  pbond::rotate_about_cs(v, n, cs, sn);
}

// closed forms of the header, for the tests and the docs
inline double creep_displacement_constant_force(double P, double kA, const KelvinParams &p, double t) {
  return P / kA * (1.0 + p.ratio * (-std::expm1(-t / p.time)));
}
inline double relaxation_force_fixed_displacement(double F0, const KelvinParams &p, double t) {
  return F0 * (1.0 + p.ratio * std::exp(-(1.0 + p.ratio) * t / p.time)) / (1.0 + p.ratio);
}

}  // namespace bkelvin
}  // namespace geomech

#endif
