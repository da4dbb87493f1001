// Unit tests of the optional rolling dashpot of src_ext/kernels/rolling_kernel.h.
//
// Closed form: with both sphere centres held still, the rolling displacement u (du/dt = W) of the
// contact obeys J*u'' = -k_r*u - c*u', J = 1/(R1/I1 + R2/I2), k_r = 2*Jn*N, c = 2*beta*sqrt(k_r*J):
// a damped oscillator of natural frequency w0 = sqrt(k_r/J) and damping ratio beta. Integrated
// with pair_step (the DEM contact loop's kernel) + add_dashpot and the rotations stepped as
// fix nve/sphere does, the logarithmic decrement of successive peaks of the spring moment,
// delta = ln(x_k/x_{k+1}), gives the damping ratio delta/sqrt(4*pi^2 + delta^2) = beta, and the
// peak spacing is the damped period 2*pi/(w0*sqrt(1 - beta^2)).
#include "rolling_kernel.h"
#include "check.h"

#include <cmath>
#include <vector>

using namespace geomech::rolling;

static const double PI = 3.14159265358979323846;
static const double NO_CAP_ETA = 1e300;     // the slider never acts: the linear oscillator
static const double JN = 0.8;               // seed 003 Table 1
static const double RHO = 2650.0;           // quartz [kg/m^3]

static Params params(double eta = NO_CAP_ETA) { Params p; p.Jn = JN; p.eta = eta; return p; }
static double sphere_mass(double R) { return RHO * 4.0 / 3.0 * PI * R * R * R; }

struct Decay {
  double zeta;        // damping ratio from the logarithmic decrement of the first peaks
  double period;      // mean spacing of the positive peaks
  int npeaks;
  double energy_end;  // rotational kinetic + spring energy at the end / at the start
};

// Two spheres with fixed centres touching along n = x (from 1 to 2), distance R1 + R2; rotations
// about y. Symplectic Euler (moment from the current rates, then the rates), dt = period/steps.
static Decay pair_decay(double R1, double R2, double beta, double w1y0, double w2y0, bool twist_axis,
                        int nsteps_per_period = 4000, int nperiods = 6) {
  const double n[3] = {1.0, 0.0, 0.0};
  const double m1 = sphere_mass(R1), m2 = sphere_mass(R2);
  const double I1 = 0.4 * m1 * R1 * R1, I2 = 0.4 * m2 * R2 * R2;
  const double N = 10.0;
  const Params p = params();
  const double kr = stiffness(p, N);
  const double J = pair_inertia_per_length(m1, R1, m2, R2);
  CHECK_REL(J, 1.0 / (R1 / I1 + R2 / I2), 1e-14);
  const double w0 = std::sqrt(kr / J);
  const double T = 2 * PI / w0;
  const double dt = T / nsteps_per_period;
  const double c = dashpot_coefficient(p, beta, N, J);
  CHECK_REL(c, 2 * beta * std::sqrt(kr * J), 1e-14);
  const int axis = twist_axis ? 0 : 1;
  double w1[3] = {0, 0, 0}, w2[3] = {0, 0, 0};
  w1[axis] = w1y0; w2[axis] = w2y0;
  const double dv[3] = {0, 0, 0};
  State s; zero_state(s);
  const double inv_d = 1.0 / (R1 + R2);
  std::vector<double> peak_t, peak_v;
  double prev2 = 0, prev1 = 0;
  const double E0 = 0.5 * I1 * w1y0 * w1y0 + 0.5 * I2 * w2y0 * w2y0;
  double E = E0;
  const int nsteps = nperiods * nsteps_per_period;
  for (int it = 0; it < nsteps; ++it) {
    double M[3];
    const bool sl = pair_step(s, p, n, w1, w2, dv, R1, R2, inv_d, N, dt, true, M);
    CHECK(!sl);
    double W[3];
    pair_step_rolling_velocity(n, w1, w2, dv, R1, R2, inv_d, true, W);
    add_dashpot(sl, c, W, M);
    for (int k = 0; k < 3; ++k) { w1[k] += dt * M[k] / I1; w2[k] -= dt * M[k] / I2; }
    // spring moment (stored state) along the oscillating axis, positive peaks
    const double x = twist_axis ? s.Mtw : s.Mt[axis];
    if (it >= 2 && prev1 > prev2 && prev1 >= x && prev1 > 0) {
      // parabola through the three samples: peak time and height
      const double den = prev2 - 2 * prev1 + x;
      const double off = den != 0 ? 0.5 * (prev2 - x) / den : 0.0;
      peak_t.push_back((it - 1 + off) * dt);
      peak_v.push_back(prev1 - 0.25 * (prev2 - x) * off);
    }
    prev2 = prev1; prev1 = x;
    const double xs = x;   // spring energy x^2/(2 k_r) per rolling displacement... in moment form
    E = 0.5 * I1 * (w1[0] * w1[0] + w1[1] * w1[1] + w1[2] * w1[2]) +
        0.5 * I2 * (w2[0] * w2[0] + w2[1] * w2[1] + w2[2] * w2[2]) + xs * xs / (2 * kr);
  }
  Decay d;
  d.npeaks = (int)peak_v.size();
  d.zeta = 0; d.period = 0;
  if (d.npeaks >= 3) {
    const double delta = std::log(peak_v[0] / peak_v[2]) / 2.0;   // over two periods
    d.zeta = delta / std::sqrt(4 * PI * PI + delta * delta);
    d.period = (peak_t[d.npeaks - 1] - peak_t[0]) / (d.npeaks - 1);
  }
  d.energy_end = E / E0;
  // expected damped period
  const double Td = T / std::sqrt(1 - beta * beta);
  if (d.npeaks >= 3) CHECK_REL(d.period, Td, 2e-3);
  return d;
}

// beta = 0: the model below the cap is an undamped spring (no decay, period 2*pi*sqrt(J/k_r))
static void test_undamped_rings() {
  Decay d = pair_decay(1e-3, 1e-3, 0.0, 1.0, -1.0, false);
  CHECK(d.npeaks >= 5);
  CHECK(std::fabs(d.zeta) < 1e-3);
  CHECK_REL(d.energy_end, 1.0, 5e-3);
}

// log decrement = damping ratio; equal and unequal spheres (J = 1/(R1/I1 + R2/I2)), rolling and twist
static void test_log_decrement() {
  const double betas[] = {0.02, 0.1, 0.3};
  for (double beta : betas) {
    Decay a = pair_decay(1e-3, 1e-3, beta, 1.0, -1.0, false);
    CHECK(a.npeaks >= 3);
    CHECK_REL(a.zeta, beta, 5e-3);
    // unequal radii and masses, only sphere 1 spinning at first (the other mode, the pair's
    // angular momentum I1*w1 + I2*w2 about y, is free and does not oscillate)
    Decay b = pair_decay(1e-3, 2.5e-3, beta, 3.0, 0.0, false);
    CHECK(b.npeaks >= 3);
    CHECK_REL(b.zeta, beta, 5e-3);
    CHECK(b.energy_end < 1.0);
  }
  // twist about n, equal radii (the twisting rate R*(w1 - w2).n has the same J)
  Decay t = pair_decay(1e-3, 1e-3, 0.1, 1.0, -1.0, true);
  CHECK(t.npeaks >= 3);
  CHECK_REL(t.zeta, 0.1, 5e-3);
}

// wall contact, centre held still: W = R1*w1, J = I1/R1; same decrement
static void test_wall_decrement() {
  const double R1 = 2e-3, m1 = sphere_mass(R1), I1 = 0.4 * m1 * R1 * R1;
  const double N = 5.0, beta = 0.15;
  const Params p = params();
  const double J = wall_inertia_per_length(m1, R1);
  CHECK_REL(J, I1 / R1, 1e-14);
  const double kr = stiffness(p, N), w0 = std::sqrt(kr / J), T = 2 * PI / w0, dt = T / 4000;
  const double c = dashpot_coefficient(p, beta, N, J);
  const double n[3] = {0, 0, -1}, vw[3] = {0, 0, 0}, v1[3] = {0, 0, 0};
  double w1[3] = {2.0, 0, 0};
  State s; zero_state(s);
  std::vector<double> pk;
  double prev2 = 0, prev1 = 0;
  for (int it = 0; it < 4 * 4000; ++it) {
    double W[3];
    wall_rolling_velocity(R1, w1, v1, vw, n, W);
    StepResult r = step(s, p, n, W, N, R1, 1e300, dt);
    double M[3] = {r.M[0], r.M[1], r.M[2]};
    add_dashpot(r.sliding, c, W, M);
    for (int k = 0; k < 3; ++k) w1[k] += dt * M[k] / I1;
    const double x = s.Mt[0];
    if (it >= 2 && prev1 > prev2 && prev1 >= x && prev1 > 0) pk.push_back(prev1);
    prev2 = prev1; prev1 = x;
  }
  CHECK(pk.size() >= 3);
  if (pk.size() >= 3) {
    const double delta = std::log(pk[0] / pk[2]) / 2.0;
    CHECK_REL(delta / std::sqrt(4 * PI * PI + delta * delta), beta, 5e-3);
  }
}

// the dashpot adds nothing while the slider acts: the moment stays at the cap
static void test_no_dashpot_when_sliding() {
  const Params p = params(0.15);
  const double R = 1e-3, N = 10.0, Mmax = moment_cap(p, R, R, N);
  const double n[3] = {1, 0, 0}, dv[3] = {0, 0, 0};
  const double w1[3] = {0, 50.0, 0}, w2[3] = {0, -50.0, 0};
  State s; zero_state(s);
  const double c = dashpot_coefficient(p, 0.5, N, pair_inertia_per_length(1e-5, R, 1e-5, R));
  int nslide = 0;
  for (int it = 0; it < 200; ++it) {
    double M[3];
    const bool sl = pair_step(s, p, n, w1, w2, dv, R, R, 1.0 / (2 * R), N, 1e-5, true, M);
    double W[3];
    pair_step_rolling_velocity(n, w1, w2, dv, R, R, 1.0 / (2 * R), true, W);
    double Md[3] = {M[0], M[1], M[2]};
    add_dashpot(sl, c, W, Md);
    if (sl) {
      ++nslide;
      CHECK(Md[0] == M[0] && Md[1] == M[1] && Md[2] == M[2]);
      CHECK_REL(norm3(Md), Mmax, 1e-12);
    } else {
      CHECK_REL(Md[1], M[1] - c * W[1], 1e-14);   // below the cap: spring + dashpot
    }
  }
  CHECK(nslide > 100);
}

// beta = 0 changes nothing, bit for bit
static void test_zero_beta_is_exact() {
  const Params p = params(0.15);
  const double M0[3] = {1.25e-6, -3.5e-7, 2e-8};
  double M[3] = {M0[0], M0[1], M0[2]};
  const double W[3] = {0.3, -0.7, 0.1};
  add_dashpot(false, dashpot_coefficient(p, 0.0, 10.0, 1e-6), W, M);
  for (int k = 0; k < 3; ++k) CHECK(M[k] == M0[k]);
}

int main() {
  test_undamped_rings();
  test_log_decrement();
  test_wall_decrement();
  test_no_dashpot_when_sliding();
  test_zero_beta_is_exact();
  return check_summary("test_rolling_dashpot");
}
