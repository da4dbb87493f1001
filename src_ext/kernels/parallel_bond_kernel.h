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
#ifndef GEOMECH_PARALLEL_BOND_KERNEL_H
#define GEOMECH_PARALLEL_BOND_KERNEL_H

#include <cmath>
#include <cstdint>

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

inline double dot3(const double a[3], const double b[3]) { return a[0]*b[0] + a[1]*b[1] + a[2]*b[2]; }
inline double norm3(const double a[3]) { return std::sqrt(dot3(a, a)); }
inline void cross3(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1]*b[2] - a[2]*b[1]; c[1] = a[2]*b[0] - a[0]*b[2]; c[2] = a[0]*b[1] - a[1]*b[0];
}

inline Geometry geometry_from_radius(double R) {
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

// project v onto the plane ⊥ n keeping |v| (first-order rotation with the plane)
inline void project_keep_magnitude(double v[3], const double n[3]) {
  const double mag = norm3(v);
  if (mag == 0.0) return;
  const double vn = dot3(v, n);
  for (int k = 0; k < 3; ++k) v[k] -= vn * n[k];
  const double mnew = norm3(v);
  if (mnew == 0.0) return;
  const double s = mag / mnew;
  for (int k = 0; k < 3; ++k) v[k] *= s;
}

// rotate v (⊥ n) about n by angle phi (Rodrigues, v·n = 0)
inline void rotate_about(double v[3], const double n[3], double phi) {
  if (phi == 0.0) return;
  double c[3]; cross3(n, v, c);
  const double cs = std::cos(phi), sn = std::sin(phi);
  for (int k = 0; k < 3; ++k) v[k] = v[k] * cs + c[k] * sn;
}

// carry the stored shear force and bending moment with the bond plane
inline void rotate_with_bond_plane(State &s, const double n[3], const double omega_i[3],
                                   const double omega_j[3], double dt) {
  project_keep_magnitude(s.Fs, n);
  project_keep_magnitude(s.Mb, n);
  const double spin = 0.5 * (dot3(omega_i, n) + dot3(omega_j, n)) * dt;
  rotate_about(s.Fs, n, spin);
  rotate_about(s.Mb, n, spin);
}

// relative velocity of i w.r.t. j at the bond centre
inline void contact_velocity(const double n[3], double di, double dj, const double v_i[3],
                             const double v_j[3], const double omega_i[3], const double omega_j[3],
                             double vrel[3]) {
  double w[3];
  for (int k = 0; k < 3; ++k) w[k] = di * omega_i[k] + dj * omega_j[k];
  double wxn[3]; cross3(w, n, wxn);
  for (int k = 0; k < 3; ++k) vrel[k] = v_i[k] - v_j[k] - wxn[k];
}

// one incremental step of the force-displacement law (no rotation; call rotate first)
inline void increment(State &s, const Geometry &g, const Stiffness &k, const double n[3],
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

inline Stress max_stress(const State &s, const Geometry &g) {
  Stress st;
  st.sigma = -s.Fn / g.A + norm3(s.Mb) * g.R / g.I;
  st.tau = norm3(s.Fs) / g.A + std::fabs(s.Mt) * g.R / g.J;
  return st;
}

inline int break_mode(const Stress &st, double sigma_c, double tau_c) {
  if (st.sigma >= sigma_c) return BREAK_TENSILE;
  if (st.tau >= tau_c) return BREAK_SHEAR;
  return BREAK_NONE;
}

// force on i (force on j = −F_i) and torques on i and j
inline void loads(const State &s, const double n[3], double di, double dj, double F_i[3],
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

}  // namespace pbond

#endif
