// Stress-servo law for a rigid wall (engine-independent kernel, used by fix servo/wall/stress).
//
// Seed 001 §2.3, Eq. 6-9 (the PFC-style wall servo written for stress control):
//   u_dot = G * (sigma_measured - sigma_target)                        (6)
//   d_sigma_wall = kn_w * Nc * u_dot * dt / A                           (7)
//   |d_sigma_wall| < alpha * |sigma_measured - sigma_target|            (8)
//   G = alpha * A / (kn_w * Nc * dt)                                    (9)
// Sign convention used here: v_in is the wall velocity along its inward normal (towards the
// specimen, positive = compressing), stresses are compressive-positive, so
//   v_in = G * (sigma_target - sigma_measured) = -u_dot.
// With a purely elastic wall contact (total stiffness K = kn_w*Nc) the stress error after one
// step is e1 = (1 - alpha*K_true/K_est) * e0: monotone (no overshoot) for alpha*K_true/K_est <= 1,
// stable for < 2.
//
// Viscous contact dashpots (LIGGGHTS hertz/hooke damping from the coefficient of restitution)
// add C*v_wall to the measured force at once, C = sum of the normal damping coefficients of the
// wall's contacts. The sampled loop then reads (a = G K dt/A, b = G C/A)
//   e_{n+1} = (1 - a - b) e_n + b e_{n-1},
// which is stable iff a + 2b < 2 and b < 1; Eq. 9 alone (C ignored) gives b >> 1 for stiff
// dashpots and a period-2 chatter at the velocity cap. The gain used here extends Eq. 9 to
//   G = alpha A / (K dt + 2 C)          (reduces to Eq. 9 for C = 0)
// so that a + 2b = alpha <= 1 (stable, the alternating root -b/(1-a-b+...) decays fast).
#pragma once
#include <cmath>

namespace geomech {
namespace servo {

// relaxation factor alpha must lie in (0, 1] (Eq. 8: the wall may remove at most the whole error)
inline bool alpha_valid(double alpha) { return alpha > 0.0 && alpha <= 1.0; }

// Eq. 9 with the total wall-contact stiffness k_sum = kn_w * Nc (force/length) and the total
// normal damping c_sum of those contacts (force*time/length, 0 = pure Eq. 9).
// Returns 0 when k_sum <= 0 (gain undefined: caller must use the velocity cap instead).
inline double gain(double alpha, double area, double k_sum, double dt, double c_sum = 0.0)
{
  if (!(k_sum > 0.0) || !(dt > 0.0)) return 0.0;
  const double c = c_sum > 0.0 ? c_sum : 0.0;
  return alpha * area / (k_sum * dt + 2.0 * c);
}

inline double clamp_abs(double v, double vmax)
{
  if (v > vmax) return vmax;
  if (v < -vmax) return -vmax;
  return v;
}

// Inward wall velocity for one step.
//  n_contacts == 0: no stress can be measured, the wall approaches the specimen at the cap
//  (free travel); k_sum <= 0 with contacts (contacts of zero overlap): the gain is unbounded,
//  the wall moves at the cap in the direction that reduces the error. Never returns NaN for
//  finite inputs.
inline double inward_velocity(double alpha, double area, double k_sum, double dt,
                              double sigma_measured, double sigma_target, double vmax,
                              long n_contacts, double c_sum = 0.0)
{
  if (n_contacts <= 0) return vmax;
  const double err = sigma_target - sigma_measured;
  const double g = gain(alpha, area, k_sum, dt, c_sum);
  if (g <= 0.0) {
    if (err > 0.0) return vmax;
    if (err < 0.0) return -vmax;
    return 0.0;
  }
  const double v = g * err;
  if (std::isnan(v)) return 0.0;
  return clamp_abs(v, vmax);
}

// ---- the full control law of one wall and one step (what fix servo/wall/stress runs) ----
//
// Extensions of Eq. 6 (both off by default, fix servo/wall/stress keywords 'feedforward contacts'
// and 'integral T'):
//   feed-forward:  v_in = v_ff + G e,  e = sigma_target - sigma_measured, v_ff the stiffness-weighted
//                  mean inward velocity of the particles touching the wall. The spring force then
//                  changes by K (v_in - v_ff) dt per step, so the error again decays as (1 - alpha)
//                  while the specimen surface moves; without it a surface receding at u leaves the
//                  steady lag e_ss = u K dt / (alpha A).
//   integral (PI): v_in = [v_ff] + G (e + I/T),  I += e dt  (conditional integration: I keeps its
//                  value while the velocity it would command, v_try, lies at or beyond the cap, unless
//                  the error would pull v_try back, e v_try < 0 -- anti-windup). At steady state e = 0
//                  with I = T e_ss (the lag the integral replaces).
//   Finally v_in = clamp(v, -vmax, vmax); without contacts, or with a gain that is not > 0, the
//   plain law (inward_velocity) decides and I is left unchanged.
struct Law {
  double alpha;      // relaxation factor, (0, 1]
  double vmax;       // velocity cap > 0 [length/time]
  bool feedforward;  // add v_ff
  double tau_i;      // integral time T > 0 [time]; 0 = no integral term
};

struct Measurement {
  double area;            // wall area A [length^2]
  double k_sum;           // total contact stiffness kn_w Nc [force/length]
  double c_sum;           // total contact dashpot cn_w Nc [force*time/length]
  double dt;              // time step [time]
  double sigma_measured;  // wall stress, compression positive [force/length^2]
  double sigma_target;    // target stress [force/length^2]
  double v_ff;            // feed-forward velocity (used only with Law::feedforward) [length/time]
  long n_contacts;        // Nc
};

// Inward wall velocity of the next step; ierr (the error integral I) is updated in place.
inline double command_velocity(const Law &law, const Measurement &m, double &ierr)
{
  double v_in = inward_velocity(law.alpha, m.area, m.k_sum, m.dt, m.sigma_measured, m.sigma_target,
                                law.vmax, m.n_contacts, m.c_sum);
  if (!(law.feedforward || law.tau_i > 0.0) || m.n_contacts <= 0) return v_in;
  const double g = gain(law.alpha, m.area, m.k_sum, m.dt, m.c_sum);
  if (!(g > 0.0)) return v_in;
  const double err = m.sigma_target - m.sigma_measured;
  double v = (law.feedforward ? m.v_ff : 0.0) + g * err;
  if (law.tau_i > 0.0) {
    // conditional integration (anti-windup): the integral does not grow while the velocity it
    // would command lies beyond the cap
    const double ierr_new = ierr + err * m.dt;
    const double v_try = v + g * ierr_new / law.tau_i;
    if (std::fabs(v_try) < law.vmax || err * v_try < 0.0) ierr = ierr_new;
    v += g * ierr / law.tau_i;
  }
  if (std::isfinite(v)) v_in = clamp_abs(v, law.vmax);
  return v_in;
}

// stress increment (Eq. 7) caused by an inward move v_in*dt against total stiffness k_sum
inline double stress_increment(double k_sum, double v_in, double dt, double area)
{
  return k_sum * v_in * dt / area;
}

// effective modulus of a sphere-wall pair: 1/E* = (1-nu_p^2)/E_p + (1-nu_w^2)/E_w
inline double effective_modulus(double E_p, double nu_p, double E_w, double nu_w)
{
  return 1.0 / ((1.0 - nu_p * nu_p) / E_p + (1.0 - nu_w * nu_w) / E_w);
}

// Hertz sphere-wall law F = 4/3 E* sqrt(R) delta^1.5 (wall radius infinite, R = particle radius);
// tangent (incremental) normal stiffness dF/d(delta) = 2 E* sqrt(R delta).
inline double hertz_tangent_stiffness(double E_star, double radius, double overlap)
{
  if (!(overlap > 0.0) || !(radius > 0.0)) return 0.0;
  return 2.0 * E_star * std::sqrt(radius * overlap);
}

// damping ratio term of LIGGGHTS' hertz/hooke models: |beta| = |ln e| / sqrt(ln^2 e + pi^2)
inline double beta_from_restitution(double e)
{
  if (!(e > 0.0) || e >= 1.0) return 0.0;
  const double le = std::log(e);
  const double pi = 3.14159265358979323846;
  return std::fabs(le) / std::sqrt(le * le + pi * pi);
}

// normal dashpot of a sphere-wall contact (wall mass infinite, m_eff = particle mass):
// c = 2 sqrt(5/6) |beta| sqrt(S_n m), S_n the Hertz tangent stiffness
inline double hertz_damping(double beta, double k_tangent, double mass)
{
  if (!(k_tangent > 0.0) || !(mass > 0.0)) return 0.0;
  return 2.0 * std::sqrt(5.0 / 6.0) * std::fabs(beta) * std::sqrt(k_tangent * mass);
}

inline double hertz_force(double E_star, double radius, double overlap)
{
  if (!(overlap > 0.0)) return 0.0;
  return 4.0 / 3.0 * E_star * std::sqrt(radius) * overlap * std::sqrt(overlap);
}

// ---- cylinder geometry of a mantle of n_s rigid sectors between two platens ----
// (fix servo/wall/stress 'cylinder R0 lo hi' with 'area sector' / 'area disc'.) Sector k moves
// along its inward axis n_k; its outward displacement is u_k = -n_k . (p_k - p_lo), p_k its mesh
// reference point (on the axis at the start, where the arc radius is R0) and p_lo the lower
// platen's reference point (on the axis). The current radius is R = R0 + mean_k u_k; the force a
// uniform lateral stress s puts on one sector of a cylinder of radius R and height H along its
// bisector is s 2 R sin(pi/n_s) H (the projected area: the chord times the height, exact also for a
// facetted sector), and on a platen s pi R^2.
inline double sector_outward_displacement(const double *n_inward, const double *p_ref, const double *p_axis)
{
  return -(n_inward[0] * (p_ref[0] - p_axis[0]) + n_inward[1] * (p_ref[1] - p_axis[1]) +
           n_inward[2] * (p_ref[2] - p_axis[2]));
}

inline double cylinder_radius(double R0, double u_sum, int n_sectors)
{
  return R0 + u_sum / n_sectors;
}

inline double sector_area(double R, int n_sectors, double H)
{
  const double pi = 3.14159265358979323846;
  return 2.0 * R * std::sin(pi / n_sectors) * H;
}

inline double disc_area(double R)
{
  const double pi = 3.14159265358979323846;
  return pi * R * R;
}

}  // namespace servo
}  // namespace geomech
