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
//         k' = e*k + (1-e)*F/Kk,          e = exp(-Kk*dt/Ck)
//     Maxwell dashpot, implicit (exact for constant F):  c' = c + F*dt/Cm
//     Maxwell spring:                                     a' = F/Km
//     compatibility u' = u + du  =>  F_trial = (a + du + (1-e)*k) / D,
//         D = 1/Km + dt/Cm + (1-e)/Kk    (the step compliance; 1/D <= Km is the step stiffness).
// The update is unconditionally stable (D > 0, e in (0,1]) and, for a constant force, reproduces
// Eq 7 to round-off for ANY dt. For a prescribed displacement history (relaxation) it is first order
// in dt (the force changes inside the step).
//
// Coulomb slider: if |F_trial| > Fmax = mu*N, then F = F_trial*Fmax/|F_trial|. The Kelvin and the
// Maxwell spring are updated with the capped F (so they stay consistent with the force they carry);
// the rest of the displacement, slip = D*(F_trial - F) (parallel to F, so slider work F.slip >= 0),
// is booked as irreversible displacement together with the Maxwell dashpot flow:
//     c' = c + F*dt/Cm + slip,       so u' = a' + c' + k' holds exactly.
// Unloading after slip therefore recovers only the spring parts, like the Maxwell dashpot would.
//
// Contact-plane rotation: stored vectors are projected onto the current tangent plane before the step
// (v -= (v.n) n), as LIGGGHTS's `tangential history` does for its shear displacement.
//
// Hertz-Mindlin phase (before creep, seed 003 §2.1.1 and §2.2.3): a single elastic spring kt with the
// same slider: s += du; F = kt*s; if |F| > Fmax: F scaled to Fmax and s = F/kt (tangential history).
// Conversion at creep switch-on (§2.2.3): Km = fm*kt, Kk = fk*kt (the paper: fm = fk = 2, so the
// series stiffness 1/(1/Km + 1/Kk) = kt is unchanged); a = F/Km, k = F/Kk (Kelvin at rest), c = 0:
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

// Per-contact Burgers state; all vectors live in the contact plane.
struct State {
  double a[3];  // Maxwell spring elongation (F = Km*a)
  double k[3];  // Kelvin displacement
  double c[3];  // Maxwell dashpot displacement + accumulated slider slip (irreversible part)
};

struct StepResult {
  double F[3];          // force carried by the elements (force on particle 1 is -F)
  double slip[3];       // slider slip of this step (zero unless sliding)
  bool sliding;         // |F_trial| > Fmax
  double maxwell_work;  // energy dissipated in the Maxwell dashpot this step, |F|^2*dt/Cm
  double kelvin_work;   // energy dissipated in the Kelvin dashpot this step (exact for constant F)
  double slider_work;   // energy dissipated by the slider this step, F.slip
  double stiffness;     // step stiffness 1/D (force per unit displacement increment)
};

inline double dot3(const double x[3], const double y[3]) { return x[0]*y[0] + x[1]*y[1] + x[2]*y[2]; }
inline double norm3(const double x[3]) { return std::sqrt(dot3(x, x)); }

// v -= (v.n) n  (n a unit vector)
inline void project_to_plane(double v[3], const double n[3]) {
  const double vn = dot3(v, n);
  v[0] -= vn*n[0]; v[1] -= vn*n[1]; v[2] -= vn*n[2];
}

// Kelvin decay factor over dt: e = exp(-Kk*dt/Ck).
inline double kelvin_decay(const Params& p, double dt) { return std::exp(-p.Kk*dt/p.Ck); }

// Step compliance D = 1/Km + dt/Cm + (1-e)/Kk.
inline double step_compliance(const Params& p, double dt) {
  const double e = kelvin_decay(p, dt);
  return 1.0/p.Km + dt/p.Cm + (1.0 - e)/p.Kk;
}

inline void zero_state(State& s) {
  for (int d = 0; d < 3; ++d) { s.a[d] = 0.0; s.k[d] = 0.0; s.c[d] = 0.0; }
}

// Rotate the stored vectors with the contact plane (projection onto the plane normal to n).
inline void rotate_state(State& s, const double n[3]) {
  project_to_plane(s.a, n); project_to_plane(s.k, n); project_to_plane(s.c, n);
}

// One Burgers step (see header): updates s in place from the displacement increment du.
// Fmax = mu*N >= 0 is the slider limit.
inline StepResult step(State& s, const Params& p, const double du[3], double dt, double Fmax) {
  StepResult r;
  const double e = kelvin_decay(p, dt);
  const double D = 1.0/p.Km + dt/p.Cm + (1.0 - e)/p.Kk;
  double Ftr[3];
  for (int d = 0; d < 3; ++d) Ftr[d] = (s.a[d] + du[d] + (1.0 - e)*s.k[d]) / D;
  const double Ftr_mag = norm3(Ftr);
  r.sliding = Ftr_mag > Fmax;
  const double scale = r.sliding ? (Ftr_mag > 0.0 ? Fmax/Ftr_mag : 0.0) : 1.0;
  double kelvin_gap[3];  // k - F/Kk at the start of the step (drives the Kelvin dashpot)
  for (int d = 0; d < 3; ++d) {
    const double F = Ftr[d]*scale;
    r.F[d] = F;
    r.slip[d] = r.sliding ? D*(Ftr[d] - F) : 0.0;
    kelvin_gap[d] = s.k[d] - F/p.Kk;
    s.k[d] = e*s.k[d] + (1.0 - e)*F/p.Kk;
    s.a[d] = F/p.Km;
    s.c[d] += F*dt/p.Cm + r.slip[d];
  }
  const double F2 = dot3(r.F, r.F);
  r.maxwell_work = F2*dt/p.Cm;
  r.kelvin_work = 0.5*p.Kk*dot3(kelvin_gap, kelvin_gap)*(1.0 - e*e);
  r.slider_work = dot3(r.F, r.slip);
  r.stiffness = 1.0/D;
  return r;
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

// s += du; F = kt*s; slider at Fmax (s reset to F/kt when sliding).
inline ElasticStepResult elastic_step(double s[3], const double du[3], double kt, double Fmax) {
  ElasticStepResult r;
  for (int d = 0; d < 3; ++d) s[d] += du[d];
  const double F_mag = kt*norm3(s);
  r.sliding = F_mag > Fmax;
  const double scale = r.sliding ? (F_mag > 0.0 ? Fmax/F_mag : 0.0) : 1.0;
  for (int d = 0; d < 3; ++d) {
    r.F[d] = kt*s[d]*scale;
    if (r.sliding) s[d] = kt > 0.0 ? r.F[d]/kt : 0.0;
  }
  return r;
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
    out.c[d] = 0.0;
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
