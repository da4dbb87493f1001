// burgers_kernel.h -- engine-independent Burgers tangential creep kernel (C++11, header only).
//
// Model (seed 003 = Wang, Lau & Gao 2014, Granular Matter 16, DOI 10.1007/s10035-014-0514-4, §2.1.2,
// Fig 2b, Eq 3-8): a Maxwell element (spring Km in series with dashpot Cm) in series with a Kelvin
// element (spring Kk in parallel with dashpot Ck), in series with a Coulomb slider at mu*N.
// One force F (the magnitude of the tangential contact force, a vector in the contact plane) passes
// through every element:
//     F = Km*a                      Maxwell spring, elongation a                 (Eq 5)
//     F = Cm*dc/dt                  Maxwell dashpot, displacement c              (Eq 5)
//     F = Kk*k + Ck*dk/dt           Kelvin element, displacement k               (Eq 3)
//     u = a + c + k                 total tangential displacement                (Eq 6, 7)
// Under a constant force T from rest this gives (Eq 7)
//     u(t) = T/Km + T*t/Cm + (T/Kk)*(1 - exp(-Kk*t/Ck)),   du/dt = T/Cm + (T/Ck)*exp(-Kk*t/Ck) (Eq 8).
// The contact force acting on particle 1 is -F (it opposes the displacement u of 1 relative to 2).
//
// Time integration of one step dt, given the displacement increment du (3-vector, contact plane),
// with the force taken at its end-of-step value F over the step ("implicit in F"):
//     Kelvin, exact for a constant F (exponential update):
//         k' = e*k + (1-e)*F/Kk = k + q*(F/Kk - k),   e = exp(-Kk*dt/Ck), q = 1 - e
//     Maxwell dashpot, implicit (exact for constant F):  c' = c + F*dt/Cm
//     Maxwell spring:                                     a' = F/Km
//     compatibility u' = u + du  =>  F_trial = (a + du + q*k) / D,
//         D = 1/Km + dt/Cm + q/Kk    (the step compliance; 1/D <= Km is the step stiffness).
// The update is unconditionally stable (D > 0, q in [0,1)) and, for a constant force, reproduces
// Eq 7 to round-off for ANY dt. For a prescribed displacement history (relaxation) it is first order
// in dt (the force changes inside the step).
// q = 1 - exp(-x), x = Kk*dt/Ck, is evaluated without cancellation (one_minus_exp_neg): a Taylor
// polynomial for x < KELVIN_SERIES_MAX (in DEM x is ~1e-5: no exp() call, and 1 - exp(-x) would keep
// only ~11 of 16 digits there), -expm1(-x) above.
// Cost per contact and step (step_force): two divisions for 1/Km and 1/Kk, one for 1/D, no square
// root unless the slider acts (|F_trial|^2 is compared with Fmax^2).
//
// Coulomb slider: if |F_trial| > Fmax = mu*N, then F = F_trial*Fmax/|F_trial|. The Kelvin and the
// Maxwell spring are updated with the capped F (so they stay consistent with the force they carry);
// the rest of the displacement, slip = D*(F_trial - F) (parallel to F, so slider work F.slip >= 0),
// is irreversible displacement, like the Maxwell dashpot flow:
//     c' = c + F*dt/Cm + slip,       so u' = a' + c' + k' holds exactly.
// Unloading after slip therefore recovers only the spring parts, like the Maxwell dashpot would.
// The irreversible displacement c does not enter the law (the force depends on a and k only), so it
// is not part of the State: step() reports its increment (StepResult::irreversible) for callers that
// want to track it.
//
// Contact-plane rotation: stored vectors are projected onto the current tangent plane before the step
// (v -= (v.n) n), as LIGGGHTS's `tangential history` does for its shear displacement: elastic_step and
// the step_force overload with the normal n do it; the DEM adaptor (tangential_model_burgers.h) calls
// only those, so the tested code is the code that runs.
//
// Hertz-Mindlin phase (before creep, seed 003 §2.1.1 and §2.2.3): a single elastic spring kt with the
// same slider: s += du; F = kt*s; if |F| > Fmax: F scaled to Fmax and s = F/kt (tangential history).
// Conversion at creep switch-on (§2.2.3): Km = fm*kt, Kk = fk*kt (the paper: fm = fk = 2, so the
// series stiffness 1/(1/Km + 1/Kk) = kt is unchanged); a = F/Km, k = F/Kk (Kelvin at rest):
// the force, and hence the equilibrium, is unchanged by the conversion.
//
// Units: any consistent set (SI: N, m, s; Km, Kk in N/m; Cm, Ck in N*s/m).
#ifndef GEOMECH_BURGERS_KERNEL_H
#define GEOMECH_BURGERS_KERNEL_H

#include <cmath>

namespace geomech {
namespace burgers {

struct Params {
  double Km;  // Maxwell spring stiffness            [force/length]
  double Kk;  // Kelvin spring stiffness             [force/length]
  double Cm;  // Maxwell dashpot viscosity           [force*time/length]
  double Ck;  // Kelvin dashpot viscosity            [force*time/length]
};

// Per-contact Burgers state; both vectors live in the contact plane.
struct State {
  double a[3];  // Maxwell spring elongation (F = Km*a)
  double k[3];  // Kelvin displacement
};

// Coefficients of one step of one contact (step_coeffs): everything that depends on Km, Kk, Cm, Ck
// and dt but not on the state.
struct StepCoeffs {
  double inv_Km;  // 1/Km
  double inv_Kk;  // 1/Kk
  double q;       // 1 - e, e = exp(-Kk*dt/Ck)
  double dt_Cm;   // dt/Cm
  double D;       // step compliance 1/Km + dt/Cm + q/Kk
  double inv_D;   // step stiffness 1/D
};

struct StepResult {
  double F[3];           // force carried by the elements (force on particle 1 is -F)
  double slip[3];        // slider slip of this step (zero unless sliding)
  double irreversible[3];// increment of the irreversible displacement c: F*dt/Cm + slip
  bool sliding;          // |F_trial| > Fmax
  double maxwell_work;   // energy dissipated in the Maxwell dashpot this step, |F|^2*dt/Cm
  double kelvin_work;    // energy dissipated in the Kelvin dashpot this step (exact for constant F)
  double slider_work;    // energy dissipated by the slider this step, F.slip
  double stiffness;      // step stiffness 1/D (force per unit displacement increment)
};

inline double dot3(const double x[3], const double y[3]) { return x[0]*y[0] + x[1]*y[1] + x[2]*y[2]; }
inline double norm3(const double x[3]) { return std::sqrt(dot3(x, x)); }

// v -= (v.n) n  (n a unit vector)
inline void project_to_plane(double v[3], const double n[3]) {
  const double vn = dot3(v, n);
  v[0] -= vn*n[0]; v[1] -= vn*n[1]; v[2] -= vn*n[2];
}

// Below this x the Taylor polynomial of 1 - exp(-x) with the terms up to x^7 is exact to round-off:
// the first omitted term is x^8/8!, relative to q ~ x below x^7/8! < 2.5e-19 (double round-off 1.1e-16).
static const double KELVIN_SERIES_MAX = 1e-2;
// Taylor coefficients of 1 - exp(-x) = sum_k (-1)^(k+1) x^k / k!, k = 1..7
static const double KELVIN_SERIES_C2 = -1.0/2.0;
static const double KELVIN_SERIES_C3 = 1.0/6.0;
static const double KELVIN_SERIES_C4 = -1.0/24.0;
static const double KELVIN_SERIES_C5 = 1.0/120.0;
static const double KELVIN_SERIES_C6 = -1.0/720.0;
static const double KELVIN_SERIES_C7 = 1.0/5040.0;

// q = 1 - exp(-x) for x >= 0, accurate to round-off (no cancellation for small x).
inline double one_minus_exp_neg(double x) {
  if (x < KELVIN_SERIES_MAX) {
    // Horner form of x + C2 x^2 + ... + C7 x^7
    return x*(1.0 + x*(KELVIN_SERIES_C2 + x*(KELVIN_SERIES_C3 + x*(KELVIN_SERIES_C4 + x*(KELVIN_SERIES_C5 +
             x*(KELVIN_SERIES_C6 + x*KELVIN_SERIES_C7))))));
  }
  return -std::expm1(-x);
}

// Step coefficients from the contact's stiffnesses and dt/Cm, dt/Ck (a caller with per-type-pair
// viscosities and a fixed dt keeps dt/Cm and dt/Ck in a table: no division by Cm, Ck per contact).
inline StepCoeffs step_coeffs(double Km, double Kk, double dt_over_Cm, double dt_over_Ck) {
  StepCoeffs c;
  c.inv_Km = 1.0/Km;
  c.inv_Kk = 1.0/Kk;
  c.q = one_minus_exp_neg(Kk*dt_over_Ck);
  c.dt_Cm = dt_over_Cm;
  c.D = c.inv_Km + dt_over_Cm + c.q*c.inv_Kk;
  c.inv_D = 1.0/c.D;
  return c;
}
inline StepCoeffs step_coeffs(const Params& p, double dt) {
  return step_coeffs(p.Km, p.Kk, dt/p.Cm, dt/p.Ck);
}

// Step compliance D = 1/Km + dt/Cm + (1-e)/Kk.
inline double step_compliance(const Params& p, double dt) { return step_coeffs(p, dt).D; }

inline void zero_state(State& s) {
  for (int d = 0; d < 3; ++d) { s.a[d] = 0.0; s.k[d] = 0.0; }
}

// Rotate the stored vectors with the contact plane (projection onto the plane normal to n).
inline void rotate_state(State& s, const double n[3]) {
  project_to_plane(s.a, n); project_to_plane(s.k, n);
}

// Trial force of a step (no slider): F_trial = (a + du + q*k)/D.
inline void trial_force(const State& s, const StepCoeffs& c, const double du[3], double Ftr[3]) {
  for (int d = 0; d < 3; ++d) Ftr[d] = (s.a[d] + du[d] + c.q*s.k[d])*c.inv_D;
}

// One Burgers step, the law only (what a DEM contact needs): updates s in place from the
// displacement increment du, writes the force F, returns whether the slider acts (Fmax = mu*N >= 0).
inline bool step_force(State& s, const StepCoeffs& c, const double du[3], double Fmax, double F[3]) {
  double Ftr[3];
  trial_force(s, c, du, Ftr);
  const double Ftr2 = dot3(Ftr, Ftr);
  const bool sliding = Ftr2 > Fmax*Fmax;
  // sliding implies |F_trial| > Fmax >= 0, so the square root is > 0
  const double scale = sliding ? Fmax/std::sqrt(Ftr2) : 1.0;
  for (int d = 0; d < 3; ++d) {
    F[d] = Ftr[d]*scale;
    s.k[d] += c.q*(F[d]*c.inv_Kk - s.k[d]);
    s.a[d] = F[d]*c.inv_Km;
  }
  return sliding;
}

// One Burgers step with the diagnostics (slip, irreversible displacement, dissipated energies, step
// stiffness); the state update is step_force's, bit for bit.
inline StepResult step(State& s, const StepCoeffs& c, const double du[3], double Fmax) {
  StepResult r;
  const State old = s;
  r.sliding = step_force(s, c, du, Fmax, r.F);
  double Ftr[3];
  trial_force(old, c, du, Ftr);
  double kelvin_gap[3];  // k - F/Kk at the start of the step (drives the Kelvin dashpot)
  for (int d = 0; d < 3; ++d) {
    r.slip[d] = r.sliding ? c.D*(Ftr[d] - r.F[d]) : 0.0;
    r.irreversible[d] = r.F[d]*c.dt_Cm + r.slip[d];
    kelvin_gap[d] = old.k[d] - r.F[d]*c.inv_Kk;
  }
  const double F2 = dot3(r.F, r.F);
  r.maxwell_work = F2*c.dt_Cm;
  // 0.5*Kk*|gap|^2*(1 - e^2), 1 - e^2 = q*(2 - q)
  r.kelvin_work = 0.5*dot3(kelvin_gap, kelvin_gap)/c.inv_Kk*(c.q*(2.0 - c.q));
  r.slider_work = dot3(r.F, r.slip);
  r.stiffness = c.inv_D;
  return r;
}
inline StepResult step(State& s, const Params& p, const double du[3], double dt, double Fmax) {
  return step(s, step_coeffs(p, dt), du, Fmax);
}

// Force carried by a Burgers state (no step): F = Km*a.
inline void force(const State& s, const Params& p, double F[3]) {
  for (int d = 0; d < 3; ++d) F[d] = p.Km*s.a[d];
}

// ---- Hertz-Mindlin phase: elastic spring kt with slider (LIGGGHTS `tangential history`) ----
struct ElasticStepResult {
  double F[3];    // force carried by the spring (force on particle 1 is -F)
  bool sliding;
};

// Slider on a force vector: if |F| > Fmax, F is scaled to |F| = Fmax. Returns whether it acts.
// (Force of a stored state in a pass that must not update history.)
inline bool cap_force(double F[3], double Fmax) {
  const double Fm = norm3(F);
  if (!(Fm > Fmax)) return false;
  const double scale = Fmax/Fm;  // Fm > Fmax >= 0
  for (int d = 0; d < 3; ++d) F[d] *= scale;
  return true;
}

// Force of the spring s: F = kt*s, capped by the slider at Fmax (|kt*s| > Fmax: F scaled to Fmax).
// With reset (a step that updates history) a sliding spring is reset to s = F/kt, so that it
// carries the capped force. Same operations, in the same order, as LIGGGHTS's `tangential history`.
inline bool elastic_force(double s[3], double kt, double Fmax, bool reset, double F[3]) {
  const double s_mag = norm3(s);
  for (int d = 0; d < 3; ++d) F[d] = kt*s[d];
  const double F_mag = kt*s_mag;
  const bool sliding = F_mag > Fmax;
  if (sliding) {
    if (s_mag != 0.0) {
      const double ratio = Fmax/F_mag;
      for (int d = 0; d < 3; ++d) F[d] *= ratio;
      if (reset)
        for (int d = 0; d < 3; ++d) s[d] = F[d]/kt;
    } else {
      F[0] = F[1] = F[2] = 0.0;  // only for Fmax < 0 (not a physical input)
    }
  }
  return sliding;
}

// One Hertz-Mindlin step in the current contact plane (unit normal n):
//     s += du;  s -= (s.n) n  (the stored displacement follows the rotating contact plane);
//     F = kt*s; slider at Fmax (s reset to F/kt when sliding).
// The projection keeps the in-plane part only: under a rigid rotation of the contact plane by a
// small angle theta per step about an axis normal to s, |s| shrinks by cos(theta) per step
// (|s| cos^N(theta) after N steps, -> |s| for theta -> 0 at a fixed total angle) and s turns with
// the plane; a rotation about n (twist) leaves s fixed in space. This is `tangential history`'s
// update, operation for operation (tests/kernels/test_burgers.cpp compares it bit for bit).
inline ElasticStepResult elastic_step(double s[3], const double du[3], const double n[3], double kt, double Fmax) {
  ElasticStepResult r;
  for (int d = 0; d < 3; ++d) s[d] += du[d];
  project_to_plane(s, n);
  r.sliding = elastic_force(s, kt, Fmax, true, r.F);
  return r;
}

// One Burgers step in the current contact plane (unit normal n): the stored vectors a, k are
// projected onto the plane (rotate_state), then step_force. du must lie in that plane (the
// tangential relative velocity times dt).
inline bool step_force(State& s, const StepCoeffs& c, const double n[3], const double du[3], double Fmax,
                       double F[3]) {
  rotate_state(s, n);
  return step_force(s, c, du, Fmax, F);
}

// Conversion at creep switch-on: from the Hertz-Mindlin spring (displacement s, stiffness kt) to a
// Burgers state carrying the same force, Km = fm*kt, Kk = fk*kt (paper: fm = fk = 2).
inline void from_elastic(const double s[3], double kt, double fm, double fk, State& out, Params& p) {
  p.Km = fm*kt;
  p.Kk = fk*kt;
  for (int d = 0; d < 3; ++d) {
    const double F = kt*s[d];
    out.a[d] = F/p.Km;
    out.k[d] = F/p.Kk;
  }
}

// Back-conversion (creep switched off again): the elastic displacement that carries the same force.
inline void to_elastic(const State& s, const Params& p, double kt, double out_s[3]) {
  for (int d = 0; d < 3; ++d) out_s[d] = kt > 0.0 ? p.Km*s.a[d]/kt : 0.0;
}

// ---- closed forms (seed 003 Eq 7, 8 and the standard Burgers relaxation function) ----
// Creep displacement under a constant force T applied at t = 0 from rest (Eq 7).
inline double creep_displacement(const Params& p, double T, double t) {
  return T/p.Km + T*t/p.Cm + (T/p.Kk)*(1.0 - std::exp(-p.Kk*t/p.Ck));
}
// Creep rate (Eq 8).
inline double creep_rate(const Params& p, double T, double t) {
  return T/p.Cm + (T/p.Ck)*std::exp(-p.Kk*t/p.Ck);
}
// Force at a displacement u0 held fixed from t = 0 (applied as a step from rest):
// p1 = Cm/Km + Cm/Kk + Ck/Kk, p2 = Cm*Ck/(Km*Kk), q1 = Cm, q2 = Cm*Ck/Kk, A = sqrt(p1^2 - 4 p2),
// r1,2 = (p1 -+ A)/(2 p2), F(t) = (u0/A)*[(q1 - q2 r1) e^(-r1 t) - (q1 - q2 r2) e^(-r2 t)].
inline double relaxation_force(const Params& p, double u0, double t) {
  const double p1 = p.Cm/p.Km + p.Cm/p.Kk + p.Ck/p.Kk;
  const double p2 = p.Cm*p.Ck/(p.Km*p.Kk);
  const double q1 = p.Cm;
  const double q2 = p.Cm*p.Ck/p.Kk;
  const double A = std::sqrt(p1*p1 - 4.0*p2);
  const double r1 = (p1 - A)/(2.0*p2);
  const double r2 = (p1 + A)/(2.0*p2);
  return (u0/A)*((q1 - q2*r1)*std::exp(-r1*t) - (q1 - q2*r2)*std::exp(-r2*t));
}

}  // namespace burgers
}  // namespace geomech

#endif  // GEOMECH_BURGERS_KERNEL_H
