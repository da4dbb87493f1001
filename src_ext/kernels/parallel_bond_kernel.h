// parallel_bond_kernel.h -- engine-independent arithmetic of the parallel bond
// (Potyondy & Cundall 2004, IJRMMS 41:1329, "A bonded-particle model for rock", Sec. 2.2).
//
// Pure inline functions on POD structs, C++11, no LIGGGHTS includes. The LIGGGHTS adaptor is
// src_ext/cohesion_model_parallel_bond.h; tests in tests/kernels/test_parallel_bond.cpp.
//
// Geometry (3D):   R̄ = λ·min(R1, R2),  A = π R̄²,  I = π R̄⁴/4,  J = π R̄⁴/2.
//
// SIGN CONVENTION (written down once, used everywhere in this project):
//   n      unit normal from particle j to particle i:  n = (x_i − x_j)/|x_i − x_j|.
//   Fn     scalar normal bond force, POSITIVE IN COMPRESSION (P&C 2004 convention);
//          force of the bond on i is  +Fn·n + Fs,  on j it is the opposite.
//   Fs     shear force vector acting ON i (⊥ n), global frame.
//   Mt     scalar twisting moment ON i about n (moment vector Mt·n on i, −Mt·n on j).
//   Mb     bending moment vector ON i (⊥ n); −Mb on j.
//   Stresses are positive in tension:
//     σ̄max = −Fn/A + |Mb|·R̄/I        (maximum tensile normal stress on the bond periphery)
//     τ̄max = |Fs|/A + |Mt|·R̄/J        (maximum shear stress on the bond periphery)
//   Break: σ̄max ≥ σ̄c → tensile; else τ̄max ≥ τ̄c → shear (tensile is tested first).
//
// Incremental law (per DEM step dt, P&C 2004 Eq. 6-9), with the contact point at the bond
// centre x_c = x_j + d_j·n, d_i = r·R_i/(R_i+R_j), d_j = r·R_j/(R_i+R_j):
//   relative velocity of i w.r.t. j at x_c:   v = v_i − v_j − (d_i ω_i + d_j ω_j) × n
//   ΔUn = (v·n) dt (> 0 opening),  ΔUs = (v − (v·n)n) dt,  Δθ = (ω_i − ω_j) dt
//   ΔFn = −k̄n·A·ΔUn,  ΔFs = −k̄s·A·ΔUs,  ΔMt = −k̄s·J·(Δθ·n),  ΔMb = −k̄n·I·(Δθ − (Δθ·n)n)
//   k̄n, k̄s are stiffnesses per unit area [Pa/m].
// Before the increment the stored Fs and Mb are carried with the bond plane: projected onto
// the plane ⊥ to the current n with their magnitude kept, then turned about n by the mean
// spin of the pair (½(ω_i+ω_j)·n)·dt.
//
// Torques on the particles from the bond (force applied at x_c plus the bond moments):
//   T_i = −d_i n × Fs + Mt n + Mb,     T_j = −d_j n × Fs − Mt n − Mb.
//
// COST (profiled with perf/callgrind on tools/bench.py parallel_bond_cost): the update is bound
// by the latency of divisions, square roots and cos/sin. The functions below therefore use one
// cos/sin pair per bond (series for the ~1e-7 rad turns of a DEM step), a series for the
// projection scale, stress factors with one division set per radius, and a division-free
// break pre-test (may_break) whose decision equals max_stress + break_mode. All agree with
// the direct formulas to round-off (tests/kernels/test_parallel_bond.cpp).
#ifndef GEOMECH_PARALLEL_BOND_KERNEL_H
#define GEOMECH_PARALLEL_BOND_KERNEL_H

#include <cmath>
#include <cstdint>

// The per-bond functions are called once per bond and DEM step; GCC's -O2 heuristics leave some
// of them out of line, and the call boundary then costs store-forwarding stalls on the State
// struct. PBOND_INLINE forces them inline (GCC/Clang), plain inline elsewhere.
#if defined(__GNUC__)
#define PBOND_INLINE inline __attribute__((always_inline))
#else
#define PBOND_INLINE inline
#endif

namespace geomech {
namespace pbond {

static const double kPi = 3.14159265358979323846;

struct Geometry { double R, A, I, J; };        // bond radius, area, inertia, polar inertia

struct State {                                 // what the bond carries between steps
  double Fn;        // normal force, + compression
  double Fs[3];     // shear force on i
  double Mt;        // twisting moment on i about n
  double Mb[3];     // bending moment on i
};

struct Stiffness { double kn, ks; };           // per unit area [Pa/m]

struct Stress { double sigma, tau; };          // σ̄max, τ̄max (+ tension)

enum BreakMode { BREAK_NONE = 0, BREAK_TENSILE = 1, BREAK_SHEAR = 2 };

PBOND_INLINE double dot3(const double a[3], const double b[3]) { return a[0]*b[0] + a[1]*b[1] + a[2]*b[2]; }
PBOND_INLINE double norm3(const double a[3]) { return std::sqrt(dot3(a, a)); }
PBOND_INLINE void cross3(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1]*b[2] - a[2]*b[1]; c[1] = a[2]*b[0] - a[0]*b[2]; c[2] = a[0]*b[1] - a[1]*b[0];
}

PBOND_INLINE Geometry geometry_from_radius(double R) {
  Geometry g;
  g.R = R;
  g.A = kPi * R * R;
  g.I = 0.25 * kPi * R * R * R * R;
  g.J = 0.5 * kPi * R * R * R * R;
  return g;
}

inline double bond_radius(double lambda, double Ri, double Rj) { return lambda * (Ri < Rj ? Ri : Rj); }

inline void zero_state(State &s) {
  s.Fn = 0.0; s.Mt = 0.0;
  for (int k = 0; k < 3; ++k) { s.Fs[k] = 0.0; s.Mb[k] = 0.0; }
}

// project v onto the plane ⊥ n keeping |v| (first-order rotation with the plane):
//   v ← (v − (v·n)n)·s,   s = |v|/|v − (v·n)n| = sqrt(1 + y),  y = (v·n)²/|v − (v·n)n|²  (|n| = 1).
// In a DEM step the bond plane turns by ~1e-7 rad, so y ~ 1e-14: below kSeriesY the series
// s = 1 + y/2 − y²/8 is used (first omitted term y³/16 < 1e-19, below double rounding), which
// saves the square root; the general case takes sqrt(|v|²/|v − (v·n)n|²). Both equal the
// direct |v|/|v − (v·n)n| to round-off.
static const double kSeriesY = 1e-6;
PBOND_INLINE void project_keep_magnitude(double v[3], const double n[3]) {
  const double m2 = dot3(v, v);
  if (m2 == 0.0) return;
  const double vn = dot3(v, n);
  for (int k = 0; k < 3; ++k) v[k] -= vn * n[k];
  const double mnew2 = dot3(v, v);
  if (mnew2 == 0.0) return;
  const double vn2 = vn * vn;
  double s;
  if (vn2 < kSeriesY * mnew2) {
    const double y = vn2 / mnew2;
    s = 1.0 + y * (0.5 - 0.125 * y);
  } else {
    s = std::sqrt(m2 / mnew2);
  }
  for (int k = 0; k < 3; ++k) v[k] *= s;
}

// cos and sin of a rotation angle. Below kSeriesAngle the Taylor series to phi^4 / phi^5 is
// used: the first omitted terms (phi^6/720, phi^7/5040) are < 2e-21 relative there, far below
// the double precision rounding (1.1e-16), so the result is the libm value to round-off; a DEM
// step turns a bond by ~|omega|*dt ~ 1e-7 rad, so the libm call is almost never needed.
static const double kSeriesAngle = 1e-3;
PBOND_INLINE void small_angle_sincos(double phi, double &c, double &s) {
  if (std::fabs(phi) < kSeriesAngle) {
    const double p2 = phi * phi;
    c = 1.0 - 0.5 * p2 * (1.0 - p2 * (1.0 / 12.0));
    s = phi * (1.0 - p2 * (1.0 / 6.0) * (1.0 - p2 * (1.0 / 20.0)));
  } else {
    c = std::cos(phi);
    s = std::sin(phi);
  }
}

// rotate v (⊥ n) by the angle with cosine cs and sine sn about n (Rodrigues, v·n = 0)
PBOND_INLINE void rotate_about_cs(double v[3], const double n[3], double cs, double sn) {
  double c[3]; cross3(n, v, c);
  for (int k = 0; k < 3; ++k) v[k] = v[k] * cs + c[k] * sn;
}

// rotate v (⊥ n) about n by angle phi (Rodrigues, v·n = 0)
PBOND_INLINE void rotate_about(double v[3], const double n[3], double phi) {
  if (phi == 0.0) return;
  double cs, sn;
  small_angle_sincos(phi, cs, sn);
  rotate_about_cs(v, n, cs, sn);
}

// carry the stored shear force and bending moment with the bond plane
// (one cos/sin evaluation for both vectors)
PBOND_INLINE void rotate_with_bond_plane(State &s, const double n[3], const double omega_i[3],
                                   const double omega_j[3], double dt) {
  project_keep_magnitude(s.Fs, n);
  project_keep_magnitude(s.Mb, n);
  const double spin = 0.5 * (dot3(omega_i, n) + dot3(omega_j, n)) * dt;
  if (spin == 0.0) return;
  double cs, sn;
  small_angle_sincos(spin, cs, sn);
  rotate_about_cs(s.Fs, n, cs, sn);
  rotate_about_cs(s.Mb, n, cs, sn);
}

// relative velocity of i w.r.t. j at the bond centre
PBOND_INLINE void contact_velocity(const double n[3], double di, double dj, const double v_i[3],
                             const double v_j[3], const double omega_i[3], const double omega_j[3],
                             double vrel[3]) {
  double w[3];
  for (int k = 0; k < 3; ++k) w[k] = di * omega_i[k] + dj * omega_j[k];
  double wxn[3]; cross3(w, n, wxn);
  for (int k = 0; k < 3; ++k) vrel[k] = v_i[k] - v_j[k] - wxn[k];
}

// one incremental step of the force-displacement law (no rotation; call rotate first)
PBOND_INLINE void increment(State &s, const Geometry &g, const Stiffness &k, const double n[3],
                      const double vrel[3], const double omega_i[3], const double omega_j[3],
                      double dt) {
  const double vn = dot3(vrel, n);
  s.Fn -= k.kn * g.A * vn * dt;
  for (int c = 0; c < 3; ++c) s.Fs[c] -= k.ks * g.A * (vrel[c] - vn * n[c]) * dt;
  double dth[3];
  for (int c = 0; c < 3; ++c) dth[c] = (omega_i[c] - omega_j[c]) * dt;
  const double dtn = dot3(dth, n);
  s.Mt -= k.ks * g.J * dtn;
  for (int c = 0; c < 3; ++c) s.Mb[c] -= k.kn * g.I * (dth[c] - dtn * n[c]);
}

PBOND_INLINE Stress max_stress(const State &s, const Geometry &g) {
  Stress st;
  st.sigma = -s.Fn / g.A + norm3(s.Mb) * g.R / g.I;
  st.tau = norm3(s.Fs) / g.A + std::fabs(s.Mt) * g.R / g.J;
  return st;
}

// the same stresses with the divisions by A, I, J done once per bond radius:
// invA = 1/A, RI = R̄/I, RJ = R̄/J = RI/2 (J = 2I exactly in floating point, see geometry_from_radius)
struct StressFactors { double invA, RI, RJ; };
PBOND_INLINE StressFactors stress_factors(const Geometry &g) {
  StressFactors f;
  f.invA = 1.0 / g.A;
  f.RI = g.R / g.I;
  f.RJ = 0.5 * f.RI;
  return f;
}
PBOND_INLINE Stress max_stress(const State &s, const StressFactors &f) {
  Stress st;
  st.sigma = -s.Fn * f.invA + norm3(s.Mb) * f.RI;
  st.tau = norm3(s.Fs) * f.invA + std::fabs(s.Mt) * f.RJ;
  return st;
}

// the stress that drives stress corrosion (pbCorrosionStress): Potyondy's (2007) maximum tensile
// stress σ̄max = −F̄n/Ā + |M̄b|·R̄/Ī (bending included, the default), or the axial part −F̄n/Ā only
// (issue 16's alternative: bending then breaks bonds but does not corrode them)
enum CorrosionStress { CORROSION_MAX = 0, CORROSION_AXIAL = 1 };
PBOND_INLINE double corrosion_stress(int mode, const State &s, const StressFactors &f, const Stress &st) {
  return mode == CORROSION_AXIAL ? -s.Fn * f.invA : st.sigma;
}

PBOND_INLINE int break_mode(const Stress &st, double sigma_c, double tau_c) {
  if (st.sigma >= sigma_c) return BREAK_TENSILE;
  if (st.tau >= tau_c) return BREAK_SHEAR;
  return BREAK_NONE;
}

// Cheap conservative pre-test of the break criteria without divisions or square roots:
// false only if BOTH σ̄max < σ̄c and τ̄max < τ̄c hold with a relative margin kSafeMargin, far above
// the rounding of either formulation; true means "evaluate max_stress and break_mode exactly".
// With I/A = R̄²/4 and A·R̄/J = 2/R̄ the criteria read (all terms ≥ 0 on the right):
//   σ̄max ≥ σ̄c  ⇔  |Mb| ≥ (σ̄c·A + Fn)·R̄/4
//   τ̄max ≥ τ̄c  ⇔  |Fs|·R̄ ≥ τ̄c·A·R̄ − 2|Mt|
// so an intact bond far from failure costs no division and no square root in its stress check,
// and the break decision is exactly that of max_stress + break_mode.
static const double kSafeMargin = 1e-11;
PBOND_INLINE bool may_break(const State &s, const Geometry &g, double sigma_c, double tau_c) {
  const double ac = sigma_c * g.A;
  const double mb_cap = (ac + s.Fn) * g.R * 0.25;                       // bending capacity left
  const double mb_tol = kSafeMargin * (ac + std::fabs(s.Fn)) * g.R * 0.25;
  const double mb_lim = mb_cap - mb_tol;
  if (!(mb_lim > 0.0) || dot3(s.Mb, s.Mb) >= mb_lim * mb_lim) return true;
  const double tr = tau_c * g.A * g.R, mt2 = 2.0 * std::fabs(s.Mt);
  const double fs_lim = (tr - mt2) - kSafeMargin * (tr + mt2);         // |Fs|·R̄ capacity left
  if (!(fs_lim > 0.0) || dot3(s.Fs, s.Fs) * g.R * g.R >= fs_lim * fs_lim) return true;
  return false;
}

// force on i (force on j = −F_i) and torques on i and j
PBOND_INLINE void loads(const State &s, const double n[3], double di, double dj, double F_i[3],
                  double T_i[3], double T_j[3]) {
  double nxF[3]; cross3(n, s.Fs, nxF);
  for (int k = 0; k < 3; ++k) {
    F_i[k] = s.Fn * n[k] + s.Fs[k];
    T_i[k] = -di * nxF[k] + s.Mt * n[k] + s.Mb[k];
    T_j[k] = -dj * nxF[k] - s.Mt * n[k] - s.Mb[k];
  }
}

// ---- per-bond strengths: deterministic from the two atom tags and a seed ---------------
// The key is symmetric in (tag_a, tag_b), so the same bond gets the same strength whatever
// the rank count or the pair order in the neighbour list.
static const uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ULL;   // splitmix64 increment
static const double kTwoPow53Inv = 1.0 / 9007199254740992.0;  // 2^-53

inline uint64_t splitmix64(uint64_t z) {
  z += kGoldenGamma;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// uniform in (0,1) for bond (tag_a, tag_b), seed and stream index
inline double bond_uniform(long tag_a, long tag_b, long seed, int stream) {
  const uint64_t lo = (uint64_t)(tag_a < tag_b ? tag_a : tag_b);
  const uint64_t hi = (uint64_t)(tag_a < tag_b ? tag_b : tag_a);
  uint64_t h = splitmix64((uint64_t)seed);
  h = splitmix64(h ^ lo);
  h = splitmix64(h ^ (hi << 1));
  h = splitmix64(h ^ (uint64_t)stream);
  return ((double)(h >> 11) + 0.5) * kTwoPow53Inv;
}

// standard normal via Box-Muller from two streams (2*stream, 2*stream+1)
inline double bond_normal(long tag_a, long tag_b, long seed, int stream) {
  const double u1 = bond_uniform(tag_a, tag_b, seed, 2 * stream);
  const double u2 = bond_uniform(tag_a, tag_b, seed, 2 * stream + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// strength ~ N(mean, sd), truncated at zero (a negative draw gives a bond of zero strength)
inline double draw_strength(double mean, double sd, long tag_a, long tag_b, long seed, int stream) {
  if (sd <= 0.0) return mean;
  const double v = mean + sd * bond_normal(tag_a, tag_b, seed, stream);
  return v > 0.0 ? v : 0.0;
}

// Weibull strength with a given mean and standard deviation (issue 16: a heavier weak tail than
// the normal draw, no truncation). CDF F(s) = 1 − exp(−(s/λ)^m); mean = λ·Γ(1 + 1/m),
// cv² = Γ(1 + 2/m)/Γ(1 + 1/m)² − 1, which falls monotonically with m: m is found by bisection on
// ln m in [1e-2, 1e4] (cv from ~1e92 down to 1.3e-4; a smaller cv returns the largest m).
inline double weibull_cv2(double m) {
  const double a = std::lgamma(1.0 + 2.0 / m), b = std::lgamma(1.0 + 1.0 / m);
  return std::expm1(a - 2.0 * b);
}
inline double weibull_modulus(double cv) {
  double lo = std::log(1e-2), hi = std::log(1e4);
  const double target = cv * cv;
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (weibull_cv2(std::exp(mid)) > target) lo = mid; else hi = mid;
  }
  return std::exp(0.5 * (lo + hi));
}
inline double draw_strength_weibull(double mean, double sd, long tag_a, long tag_b, long seed, int stream) {
  if (sd <= 0.0 || mean <= 0.0) return mean;
  const double m = weibull_modulus(sd / mean);
  const double scale = mean / std::exp(std::lgamma(1.0 + 1.0 / m));
  const double u = bond_uniform(tag_a, tag_b, seed, 2 * stream);   // the normal draw's first stream
  return scale * std::pow(-std::log(u), 1.0 / m);
}

enum StrengthDistribution { STRENGTH_NORMAL = 0, STRENGTH_WEIBULL = 1 };
inline double draw_strength(int dist, double mean, double sd, long tag_a, long tag_b, long seed, int stream) {
  return dist == STRENGTH_WEIBULL ? draw_strength_weibull(mean, sd, tag_a, tag_b, seed, stream)
                                  : draw_strength(mean, sd, tag_a, tag_b, seed, stream);
}

}  // namespace pbond
}  // namespace geomech

#endif
