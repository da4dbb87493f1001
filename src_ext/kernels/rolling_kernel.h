// rolling_kernel.h -- engine-independent Bardet/Li rolling resistance with Iwashita-Oda type cap
// (C++11, header only). Seed 003 = Wang, Lau & Gao 2014, Granular Matter 16, §2.1.3, Eq 9-12.
//
// Equations:
//   Eq 9  (Bardet & Huang, cylinders):  M = k_theta*theta_r = 2*R*N*Jn*theta_r
//   Eq 10 (Li, two radii):              dM1 = -2*Jn*N*(R1*w1' - R2*w2')*dt = -dM2
//   Eq 12 (Li, after Iwashita-Oda Eq 11): |M| <= eta*min(R1,R2)*N
// Jn (rolling coefficient) and eta (coefficient of rotational sliding) are dimensionless; N is the
// contact normal force; dt the time step; M is the contact moment (torque) on particle 1; the moment on
// particle 2 is -M.
//
// Our reading of Eq 10 in 3D (written down because the paper gives it for 2D only):
//   * w_i' = w_i - w_c is the angular velocity of particle i relative to the rotation of the contact
//     line (branch vector), w_c = n x (v2 - v1)/d, n the unit normal from 1 to 2, d the centre
//     distance. This makes R1 w1' - R2 w2' objective (a rigid rotation of the pair gives zero) and it
//     equals the sum of the distances travelled by the contact point over both surfaces (the rolling
//     displacement of Iwashita & Oda / Kuhn & Bagi), while R1 w1' + R2 w2' is the sliding part.
//     For equal radii w_c cancels and Eq 10 is Eq 9 with theta_r = theta1 - theta2 (relative rotation).
//     Expanded: W = R1*w1 - R2*w2 + (R2 - R1)*w_c, the "rolling velocity" [length/time].
//   * Wall (R2 -> infinity, non-rotating wall moving with velocity v_w at the contact):
//     W_t = R1*w1_t + n x (v_w - v1). A sphere rolling without slip on a wall has W = 2*R1*w1.
//   * Twist (component along n): w_c has no part along n, so the frame spin about n is taken as the
//     radius-weighted mean spin; this gives W_n = 2*R1*R2/(R1+R2)*(w1 - w2).n (objective; equal radii:
//     R*(w1 - w2).n as in Eq 9; wall: 2*R1*w1.n).
//   * "Three directions" (the paper): all three components of W are used. The component along n
//     (twisting) is kept as a separate scalar Mtw so that the moment can follow the contact plane
//     without storing the old normal; the caller may drop the twist by passing W with W.n = 0.
//   * The cap (Eq 12) acts on the magnitude of the full moment vector |M_t + Mtw*n|; when it is
//     reached both parts are scaled by the same factor (rotational sliding).
//   Incremental form: M' = P_n(M) - 2*Jn*N*W*dt, then capped; P_n projects the stored tangential
//   moment onto the current contact plane (as LIGGGHTS `tangential history` rotates its shear).
//   Rolling stiffness per unit rolling displacement: k_r = 2*Jn*N [force]; for equal radii R and a
//   relative rotation theta the moment is M = 2*Jn*N*R*theta (Eq 9).
//
// How it differs from LIGGGHTS `rolling_friction epsd2`:
//   * epsd2: dM = kt*reff^2 * (w_i - w_j)_t * dt with kt the tangential stiffness and reff the
//     effective radius, cap coeffRollFrict*reff*|Fn|; no twist; its stored torque is never rotated
//     with the contact plane.
//   * here: stiffness proportional to N (2*Jn*N, Eq 9/10), kinematics R1 w1' - R2 w2' (different
//     radii weighted separately, contact-line rotation removed), cap eta*min(R1,R2)*N (Eq 12), optional
//     twist, and the stored moment is projected onto the current contact plane every step.
#ifndef GEOMECH_ROLLING_KERNEL_H
#define GEOMECH_ROLLING_KERNEL_H

#include <cmath>

namespace geomech {
namespace rolling {

// Factor 2 of Eq 9/10 (k_theta = 2*R*N*Jn).
static const double BARDET_STIFFNESS_FACTOR = 2.0;

struct Params {
  double Jn;   // rolling coefficient (Eq 9, 10), dimensionless, >= 0
  double eta;  // coefficient of rotational sliding (Eq 11, 12), dimensionless, >= 0
};

struct State {
  double Mt[3];  // moment on particle 1, part in the contact plane
  double Mtw;    // moment on particle 1, twisting part along the normal n
};

struct StepResult {
  double M[3];       // total moment on particle 1 (Mt + Mtw*n); particle 2 gets -M
  bool sliding;      // the cap of Eq 12 is active
  double slip[3];    // rolling displacement taken by the slider this step (tangential part) [length]
  double slip_tw;    // same, twisting part [length]
};

inline double dot3(const double x[3], const double y[3]) { return x[0]*y[0] + x[1]*y[1] + x[2]*y[2]; }
inline double norm3(const double x[3]) { return std::sqrt(dot3(x, x)); }
inline void cross3(const double x[3], const double y[3], double z[3]) {
  z[0] = x[1]*y[2] - x[2]*y[1];
  z[1] = x[2]*y[0] - x[0]*y[2];
  z[2] = x[0]*y[1] - x[1]*y[0];
}

inline double stiffness(const Params& p, double N) { return BARDET_STIFFNESS_FACTOR*p.Jn*N; }
inline double moment_cap(const Params& p, double R1, double R2, double N) {
  return p.eta*(R1 < R2 ? R1 : R2)*N;
}

inline void zero_state(State& s) { s.Mt[0] = s.Mt[1] = s.Mt[2] = 0.0; s.Mtw = 0.0; }

// Rolling velocity of a sphere pair (see header), n = unit normal from particle 1 to particle 2,
// inv_d = 1/d the inverse centre distance (the contact framework has it; passing it saves divisions):
//   tangential part: [R1 w1' - R2 w2']_t, w_i' = w_i - w_c, w_c = n x (v2 - v1)/d;
//   twisting part:   2*R1*R2/(R1+R2) * (w1 - w2).n  (the contact frame spins about n at the radius
//                    weighted mean (R1 w1.n + R2 w2.n)/(R1+R2), which makes the twist objective; for
//                    equal radii it is R*(w1 - w2).n, i.e. Eq 9 about the normal).
// Evaluated as W = R1*w1 - R2*w2 + (R2 - R1)*w_c (the same vector, one multiply per term).
inline void pair_rolling_velocity(double R1, double R2, const double w1[3], const double w2[3],
                                  const double v1[3], const double v2[3], const double n[3], double inv_d,
                                  double W[3]) {
  const double dv[3] = {v2[0] - v1[0], v2[1] - v1[1], v2[2] - v1[2]};
  double wc[3];
  cross3(n, dv, wc);
  const double line = (R2 - R1)*inv_d;   // (R2 - R1)/d: weight of n x (v2 - v1) in W
  for (int k = 0; k < 3; ++k) W[k] = R1*w1[k] - R2*w2[k] + line*wc[k];
  const double Wn = dot3(W, n);
  const double twist = 2.0*R1*R2/(R1 + R2)*(dot3(w1, n) - dot3(w2, n));
  for (int k = 0; k < 3; ++k) W[k] += (twist - Wn)*n[k];
}

// Wall limit R2 -> infinity of pair_rolling_velocity for a non-rotating wall whose surface moves with
// velocity vw at the contact, n = unit normal from the particle to the wall:
//   tangential part R1 w1_t + n x (vw - v1), twisting part 2*R1*(w1.n).
inline void wall_rolling_velocity(double R1, const double w1[3], const double v1[3], const double vw[3],
                                  const double n[3], double W[3]) {
  double dv[3] = {vw[0] - v1[0], vw[1] - v1[1], vw[2] - v1[2]};
  double t[3];
  cross3(n, dv, t);
  const double w1n = dot3(w1, n);
  for (int k = 0; k < 3; ++k) W[k] = R1*(w1[k] - w1n*n[k]) + t[k] + 2.0*R1*w1n*n[k];
}

// One step: rotate the stored moment into the current plane, add -2*Jn*N*W*dt (Eq 10), cap at
// Mmax = eta*min(R1,R2)*N (Eq 12) on the magnitude of the full 3D moment.
// The cap test compares squares (|M|^2 > Mmax^2, the same test as |M| > Mmax for |M|, Mmax >= 0): the
// square root, the scaling and the slip are computed only for a contact that slides.
inline StepResult step(State& s, const Params& p, const double n[3], const double W[3], double N,
                       double R1, double R2, double dt) {
  StepResult r;
  const double mt_n = dot3(s.Mt, n);
  for (int k = 0; k < 3; ++k) s.Mt[k] -= mt_n*n[k];
  const double kr = stiffness(p, N);
  const double krdt = kr*dt;
  const double Wn = dot3(W, n);
  double tr_t[3];
  for (int k = 0; k < 3; ++k) tr_t[k] = s.Mt[k] - krdt*(W[k] - Wn*n[k]);
  const double tr_tw = s.Mtw - krdt*Wn;
  const double mag2 = dot3(tr_t, tr_t) + tr_tw*tr_tw;
  const double Mmax = moment_cap(p, R1, R2, N);
  r.sliding = mag2 > Mmax*Mmax;
  if (!r.sliding) {
    for (int k = 0; k < 3; ++k) { s.Mt[k] = tr_t[k]; r.slip[k] = 0.0; }
    s.Mtw = tr_tw;
    r.slip_tw = 0.0;
  } else {
    const double mag = std::sqrt(mag2);    // > 0: mag2 > Mmax^2 >= 0
    const double scale = Mmax/mag;
    // slip = (trial - capped)/kr: the rolling displacement the slider takes (none if kr = 0)
    const double slip_per_trial = kr > 0.0 ? (1.0 - scale)/kr : 0.0;
    for (int k = 0; k < 3; ++k) {
      r.slip[k] = tr_t[k]*slip_per_trial;
      s.Mt[k] = tr_t[k]*scale;
    }
    r.slip_tw = tr_tw*slip_per_trial;
    s.Mtw = tr_tw*scale;
  }
  for (int k = 0; k < 3; ++k) r.M[k] = s.Mt[k] + s.Mtw*n[k];
  return r;
}

// pair_rolling_velocity + step in one pass, for the DEM contact loop (fewer operations, same law):
// the projection onto the contact plane is linear, so P(M) - kr*dt*P(W) = P(M - kr*dt*W~) with
// W~ = R1*w1 - R2*w2 + (R2 - R1)*inv_d*(n x dv) (W before its normal part is replaced by the twist);
// one projection then serves the stored moment and the rolling velocity. n from 1 to 2, dv = v2 - v1,
// inv_d = 1/d; twist_on = false drops the twisting rate (the stored twist is kept). Writes the moment
// on particle 1 to M and returns whether the cap acts. Same law as step(pair_rolling_velocity(...)),
// equal to round-off (tests/kernels/test_rolling.cpp).
// The result is unchanged, bit for bit, by (n, dv, s.Mtw) -> (-n, -dv, -s.Mtw) (every product changes
// sign exactly): a caller may pass the normal from 2 to 1 with dv = v1 - v2 and keep the twist along it.
inline bool pair_step(State& s, const Params& p, const double n[3], const double w1[3], const double w2[3],
                      const double dv[3], double R1, double R2, double inv_d, double N, double dt,
                      bool twist_on, double M[3]) {
  const double krdt = stiffness(p, N)*dt;
  const double line = (R2 - R1)*inv_d;
  double c[3];
  cross3(n, dv, c);
  double A[3];
  for (int k = 0; k < 3; ++k) A[k] = s.Mt[k] - krdt*(R1*w1[k] - R2*w2[k] + line*c[k]);
  const double An = dot3(A, n);
  for (int k = 0; k < 3; ++k) A[k] -= An*n[k];
  const double dw[3] = {w1[0] - w2[0], w1[1] - w2[1], w1[2] - w2[2]};
  const double Atw = twist_on ? s.Mtw - krdt*(2.0*R1*R2/(R1 + R2))*dot3(dw, n) : s.Mtw;
  const double mag2 = dot3(A, A) + Atw*Atw;
  const double Mmax = moment_cap(p, R1, R2, N);
  const bool sliding = mag2 > Mmax*Mmax;
  if (sliding) {
    const double scale = Mmax/std::sqrt(mag2);   // mag2 > Mmax^2 >= 0
    for (int k = 0; k < 3; ++k) A[k] *= scale;
    s.Mtw = Atw*scale;
  } else
    s.Mtw = Atw;
  for (int k = 0; k < 3; ++k) {
    s.Mt[k] = A[k];
    M[k] = A[k] + s.Mtw*n[k];
  }
  return sliding;
}

// Moment of a state without stepping (e.g. a pass that must not update history), re-capped at the
// current Mmax.
inline void moment(const State& s, const Params& p, const double n[3], double N, double R1, double R2,
                   double M[3]) {
  const double mt_n = dot3(s.Mt, n);
  double mt[3] = {s.Mt[0] - mt_n*n[0], s.Mt[1] - mt_n*n[1], s.Mt[2] - mt_n*n[2]};
  const double mag2 = dot3(mt, mt) + s.Mtw*s.Mtw;
  const double Mmax = moment_cap(p, R1, R2, N);
  const double scale = (mag2 > Mmax*Mmax) ? Mmax/std::sqrt(mag2) : 1.0;
  for (int k = 0; k < 3; ++k) M[k] = (mt[k] + s.Mtw*n[k])*scale;
}

// ---------------------------------------------------------------------------------------------
// Optional rolling dashpot (Iwashita & Oda 1998 put a viscous damper in parallel with the rolling
// spring; seed 003 has none). Off by default: the moment is then the spring/slider of Eq 9-12 alone,
// an undamped spring below the cap (a step load rings at the rolling period).
//
//   M_d = -c*W   while the spring is below the cap (no rolling slip this step); M_d = 0 while the
//                slider acts (the moment stays <= eta*min(R1,R2)*N: the dashpot does not add to a
//                fully mobilised moment, as Ai et al. 2011's model C with f = 0)
//   c   = 2*beta*sqrt(k_r*J)           [force*time]   (moment per rolling velocity, W in length/time)
//   k_r = 2*Jn*N                       rolling stiffness per rolling displacement (Eq 10)
//   J   = 1/(R1/I1 + R2/I2)            effective inertia per length [mass*length], I = 0.4*m*R^2
//                                      (solid spheres); wall (R2 -> inf, I2 -> inf): J = I1/R1
// beta is the damping ratio of the rolling mode with both centres held still: the rolling
// displacement u (du/dt = W, M = -k_r*u - c*du/dt on particle 1, -M on particle 2) obeys
//   J*u'' = -k_r*u - c*u'   (u'' = R1*w1' - R2*w2' = (R1/I1 + R2/I2)*M),
// a damped oscillator of natural frequency w0 = sqrt(k_r/J) and damping ratio beta. Per radian of
// relative rotation (equal radii R, I): C_r = c*R^2 = 2*beta*sqrt(I_r*k_theta) with
// k_theta = k_r*R (= 2*Jn*N*R, Eq 9) and I_r = I/2, the critical-ratio form of Iwashita & Oda.
// The same c acts on the twisting rate (W.n) when the twist is on.

// J = 1/(R1/I1 + R2/I2) of two solid spheres of masses m1, m2 and radii R1, R2
inline double pair_inertia_per_length(double m1, double R1, double m2, double R2) {
  static const double SPHERE_INERTIA = 0.4;   // I = 0.4*m*R^2 (fix nve/sphere's INERTIA)
  return SPHERE_INERTIA/(1.0/(m1*R1) + 1.0/(m2*R2));
}
// wall limit: J = I1/R1 = 0.4*m1*R1
inline double wall_inertia_per_length(double m1, double R1) {
  static const double SPHERE_INERTIA = 0.4;
  return SPHERE_INERTIA*m1*R1;
}
// c = 2*beta*sqrt(k_r*J), k_r = 2*Jn*N
inline double dashpot_coefficient(const Params& p, double beta, double N, double J) {
  const double kr = stiffness(p, N);
  return 2.0*beta*std::sqrt(kr*J);
}
// adds the dashpot moment -c*W to the moment M on particle 1 unless the slider acts
inline void add_dashpot(bool sliding, double c, const double W[3], double M[3]) {
  if (sliding) return;
  for (int k = 0; k < 3; ++k) M[k] -= c*W[k];
}
// the rolling velocity W of a pair as pair_step uses it: tangential part of R1*w1' - R2*w2' plus,
// when twist_on, the twisting rate along n (as pair_rolling_velocity). W is unchanged by
// (n, dv) -> (-n, -dv), so the caller may use pair_step's reversed orientation.
inline void pair_step_rolling_velocity(const double n[3], const double w1[3], const double w2[3],
                                       const double dv[3], double R1, double R2, double inv_d,
                                       bool twist_on, double W[3]) {
  const double line = (R2 - R1)*inv_d;
  double c[3];
  cross3(n, dv, c);
  for (int k = 0; k < 3; ++k) W[k] = R1*w1[k] - R2*w2[k] + line*c[k];
  const double Wn = dot3(W, n);
  const double dw[3] = {w1[0] - w2[0], w1[1] - w2[1], w1[2] - w2[2]};
  const double twist = twist_on ? 2.0*R1*R2/(R1 + R2)*dot3(dw, n) : 0.0;
  for (int k = 0; k < 3; ++k) W[k] += (twist - Wn)*n[k];
}

}  // namespace rolling
}  // namespace geomech

#endif  // GEOMECH_ROLLING_KERNEL_H
