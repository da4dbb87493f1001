// bond_degradation_kernel.h -- time-dependent weakening of a parallel bond, advanced by a
// PHYSICAL creep time increment dt_c (seconds of creep, not the DEM time step).
//
// Pure inline functions, C++11, no LIGGGHTS includes. Tests: tests/kernels/test_bond_degradation.cpp.
//
// 1. PSC, parallel-bond stress corrosion (Potyondy 2007; seed 000 Eq 1). The bond DIAMETER D̄
//    shrinks:
//        dD̄/dt = 0                              σ̄ <  σ̄a
//              = −β1·exp(β2·σ̄/σ̄c)              σ̄a ≤ σ̄ < σ̄c
//              = −∞  (the bond breaks)          σ̄ ≥ σ̄c
//    σ̄ = σ̄max, the bond's maximum tensile stress (parallel_bond_kernel.h; pbCorrosionStress 1:
//    the axial stress −F̄n/Ā instead, geomech::pbond::corrosion_stress), σ̄a the corrosion
//    (activation) threshold, σ̄c the bond's tensile strength, β1 [m/s] the rate (deck parameter
//    pbPscRate), β2 [-] the stress exponent (pbPscExponent); σ̄a is pbCorrosionThreshold [Pa].
//    Integration: explicit step with σ̄ frozen over dt_c, D̄ ← max(0, D̄ + (dD̄/dt)·dt_c).
//    Stress rises as D̄ shrinks (A, I, J follow D̄ = 2R̄); the caller recomputes σ̄ each step.
//
// 2. Bond ageing (Tran et al. 2009, as used by seed 004 Eq 1). The bond STRENGTHS decay:
//        σ̄b(t) = σ̄b0·[1 − β3·∫ g dt],  τ̄b(t) = τ̄b0·[1 − β3·∫ g dt]   while β1σ̄b0 ≤ σn ≤ σ̄b0
//        g = exp(β2·(σn/σ̄b0 − β1))       (the reading chosen here, see below)
//    and nothing changes while σn < β1·σ̄b0; σn > σ̄b0 breaks the bond. σn = σ̄max.
//    β1 [-] the activation (threshold) ratio (deck parameter pbAgeingThreshold), β2 [-] the
//    exponent (pbAgeingExponent), β3 [1/s] the rate of strength loss (pbAgeingRate).
//    (Until Dec 2026 both laws read their β's from pbBeta1/2/3, so pbBeta1 was a rate in m/s for
//    PSC and a stress ratio for ageing; the old names are still read, with a deprecation warning.)
//
//    WHICH READING OF THE GARBLED EXPONENT. The extracted seed 004 text reads
//    "exp(β2·σn/σb0 − β1)", which is either (a) exp(β2·σn/σ̄b0 − β1) or (b) exp(β2·(σn/σ̄b0 − β1)).
//    With Table I (β1 0.4, β2 40, β3 5e-11 /s) and a constant stress ratio s = σn/σ̄b0 the bond
//    fails when 1 − β3·g·t = s, i.e. after t_f = (1 − s)/(β3·g):
//        s      (a) t_f          (b) t_f
//        0.40   2.0e3 s          1.2e10 s
//        0.50   31 s             1.8e8 s
//        0.70   6e-3 s           3.7e4 s
//        0.73   2e-3 s           1.0e4 s
//        0.80   8e-5 s           450 s
//    (a) breaks every activated bond within ~2000 s, most of them inside ONE of the paper's
//    100 s degradation steps, so the 10,000 s creep curves of seed 004 (Figs 3, 6, 9: events at
//    10-40 min, displacements still growing at 10,000 s) could not be resolved with that step, and
//    its β1 inside the exponent would only rescale β3 (a redundant parameter). (b) spreads the
//    failure times over 10^2 ... 10^5 s for s ≈ 0.7 ... 0.8, exactly the window between the 100 s
//    step and the 10,000 s test length, and makes g = 1 at the activation stress (β1 is the
//    activation ratio in both places). We therefore implement (b).
//
// 3. Creep-step control: the largest dt_c such that no bond loses more than a fraction f of
//    its CURRENT diameter (PSC) or strength (ageing); +inf when the bond does not degrade.
//    Accuracy of the frozen-stress step under a constant force: the relative error of the time
//    to failure is about f·β2·σ̄/σ̄c for PSC (the rate grows by that much within one step):
//    f = 1e-3 gives ~0.4 %, f = 1e-4 ~0.04 % with β2 = 4 (tests/kernels/test_bond_degradation.cpp).
#ifndef GEOMECH_BOND_DEGRADATION_KERNEL_H
#define GEOMECH_BOND_DEGRADATION_KERNEL_H

#include <cmath>
#include <limits>

namespace geomech {
namespace bdeg {

enum Mode { DEGRADE_NONE = 0, DEGRADE_PSC = 1, DEGRADE_AGEING = 2 };

inline double unlimited() { return std::numeric_limits<double>::infinity(); }

struct PscParams {
  double sigma_a;   // corrosion threshold σ̄a [Pa]                     (pbCorrosionThreshold)
  double rate;      // β1, rate prefactor of the diameter loss [m/s]   (pbPscRate)
  double exponent;  // β2, stress exponent [-]                         (pbPscExponent)
};

// dD̄/dt for a bond of tensile strength sigma_c under maximum tensile stress sigma (< sigma_c)
inline double psc_rate(double sigma, double sigma_c, const PscParams &p) {
  if (sigma < p.sigma_a || sigma_c <= 0.0) return 0.0;
  if (sigma >= sigma_c) return -unlimited();
  return -p.rate * std::exp(p.exponent * sigma / sigma_c);
}

inline double psc_advance(double D, double sigma, double sigma_c, const PscParams &p, double dt) {
  const double r = psc_rate(sigma, sigma_c, p);
  if (r == 0.0) return D;
  const double Dn = D + r * dt;
  return Dn > 0.0 ? Dn : 0.0;
}

inline double psc_max_dt(double D, double sigma, double sigma_c, const PscParams &p, double f) {
  const double r = psc_rate(sigma, sigma_c, p);
  if (r == 0.0) return unlimited();
  return f * D / (-r);
}

struct AgeingParams {
  double threshold;  // β1, activation ratio σn/σ̄b0 [-], in [0, 1)    (pbAgeingThreshold)
  double exponent;   // β2, exponent [-]                                (pbAgeingExponent)
  double rate;       // β3, rate of strength loss [1/s]                 (pbAgeingRate)
};

// integrand g of the ageing integral (0 below activation)
inline double ageing_integrand(double sigma_n, double sigma_b0, const AgeingParams &p) {
  if (sigma_b0 <= 0.0) return 0.0;
  const double s = sigma_n / sigma_b0;
  if (s < p.threshold) return 0.0;
  return std::exp(p.exponent * (s - p.threshold));
}

// advance the integral G = ∫ g dt over dt (stress frozen over the step)
inline double ageing_advance(double G, double sigma_n, double sigma_b0, const AgeingParams &p, double dt) {
  return G + ageing_integrand(sigma_n, sigma_b0, p) * dt;
}

// strength factor σ̄b(t)/σ̄b0 = τ̄b(t)/τ̄b0 = max(0, 1 − β3·G)
inline double ageing_factor(double G, const AgeingParams &p) {
  const double f = 1.0 - p.rate * G;
  return f > 0.0 ? f : 0.0;
}

inline double ageing_max_dt(double G, double sigma_n, double sigma_b0, const AgeingParams &p, double f) {
  const double g = ageing_integrand(sigma_n, sigma_b0, p);
  if (g == 0.0 || p.rate <= 0.0) return unlimited();
  return f * ageing_factor(G, p) / (p.rate * g);
}

}  // namespace bdeg
}  // namespace geomech

#endif
