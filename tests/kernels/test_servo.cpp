// Kernel test of the stress-servo law (src_ext/kernels/servo_kernel.h): seed 001 Eq. 6-9.
#include "check.h"
#include "servo_kernel.h"
#include <limits>

using namespace geomech::servo;

// ---- the full control law (command_velocity): P, feed-forward, PI with anti-windup ----
// Wall against a linear spring of true total stiffness K_true (quasi-static): sigma' = sigma +
// K_true (v_in - u) dt / A, u the speed at which the specimen surface recedes from the wall.
static Measurement meas(double area, double k_est, double dt, double sm, double st, double v_ff, long nc)
{
  Measurement m;
  m.area = area; m.k_sum = k_est; m.c_sum = 0.0; m.dt = dt;
  m.sigma_measured = sm; m.sigma_target = st; m.v_ff = v_ff; m.n_contacts = nc;
  return m;
}

static void test_command_velocity()
{
  const double dt = 1.0e-6, area = 4.0e-4, K = 1.0e6, st = 1.0e5;
  const long nc = 50;
  // pure P (no feed-forward, no integral) is exactly the plain law
  {
    const Law law = {0.5, 10.0, false, 0.0};
    double I = 7.0;
    for (double sm = 0.0; sm < 2.0e5; sm += 1.7e4) {
      const double v = command_velocity(law, meas(area, K, dt, sm, st, 0.3, nc), I);
      CHECK(v == inward_velocity(0.5, area, K, dt, sm, st, 10.0, nc));
    }
    CHECK(I == 7.0);   // no integral term: the integral is not touched
  }
  // pure P gain on a linear spring whose true stiffness is 1.5x the estimate: the error shrinks by
  // the predicted ratio r = 1 - alpha K_true/K_est = 0.4 each step (geometric convergence)
  {
    const double alpha = 0.4, Ktrue = 1.5 * K, r = 1.0 - alpha * Ktrue / K;
    const Law law = {alpha, 1e9, false, 0.0};
    double sm = 0.0, I = 0.0;
    // 12 steps: the error stays > 1e-5 of the target, far above the round-off of st - sm
    for (int n = 1; n <= 12; ++n) {
      const double e0 = st - sm;
      sm += Ktrue * command_velocity(law, meas(area, K, dt, sm, st, 0.0, nc), I) * dt / area;
      CHECK_REL((st - sm) / e0, r, 1e-9);
    }
    CHECK_REL(st - sm, st * std::pow(r, 12), 1e-9);
  }
  // feed-forward on a known stiffness (K_true = K_est, alpha = 1) reaches the target in ONE step
  // although the surface recedes at u; without it the P law settles at the lag e_ss = u K dt/(alpha A)
  {
    const double u = 0.02;   // m/s, receding surface
    double sm = 0.3 * st, I = 0.0;
    const Law ff = {1.0, 1e9, true, 0.0};
    sm += K * (command_velocity(ff, meas(area, K, dt, sm, st, u, nc), I) - u) * dt / area;
    CHECK_REL(sm, st, 1e-12);
    const double alpha = 0.5;
    const Law p = {alpha, 1e9, false, 0.0};
    sm = 0.3 * st;
    for (int n = 0; n < 200; ++n)
      sm += K * (command_velocity(p, meas(area, K, dt, sm, st, u, nc), I) - u) * dt / area;
    const double lag = u * K * dt / (alpha * area);
    CHECK_REL(st - sm, lag, 1e-9);
    // PI removes the lag; the integral settles at I = T e_ss (closed form of the steady state)
    const double T = 20.0 * dt;
    const Law pi = {alpha, 1e9, false, T};
    sm = 0.3 * st; I = 0.0;
    for (int n = 0; n < 4000; ++n)
      sm += K * (command_velocity(pi, meas(area, K, dt, sm, st, u, nc), I) - u) * dt / area;
    CHECK(std::fabs(st - sm) < 1e-9 * lag);
    CHECK_REL(I, T * lag, 1e-6);
  }
  // anti-windup: while the commanded velocity lies beyond the cap the integral keeps its value
  // (clamped), and it is allowed to unwind when the error pulls the command back inside
  {
    const double vmax = 0.05, T = 50.0 * dt;
    const Law pi = {0.5, vmax, false, T};
    const double g = gain(0.5, area, K, dt);
    double I = 0.0, sm = 0.0;
    int n_sat = 0;
    // far from the target: saturated, I stays exactly 0
    for (int n = 0; n < 1000 && std::fabs(g * (st - sm)) > vmax; ++n) {
      const double v = command_velocity(pi, meas(area, K, dt, sm, st, 0.0, nc), I);
      CHECK(v == vmax);
      CHECK(I == 0.0);
      ++n_sat;
      sm += K * v * dt / area;
    }
    CHECK(n_sat > 10);
    // then it converges with a small overshoot ...
    double peak = 0.0;
    for (int n = 0; n < 3000; ++n) {
      const double v = command_velocity(pi, meas(area, K, dt, sm, st, 0.0, nc), I);
      CHECK(std::fabs(v) <= vmax);
      sm += K * v * dt / area;
      if (sm > peak) peak = sm;
    }
    CHECK_REL(sm, st, 1e-9);
    // ... whereas a naive integral (always integrating) winds up during the approach and overshoots
    double In = 0.0, sn = 0.0, peak_naive = 0.0;
    for (int n = 0; n < n_sat + 3000; ++n) {
      const double e = st - sn;
      In += e * dt;
      const double v = clamp_abs(g * (e + In / T), vmax);
      sn += K * v * dt / area;
      if (sn > peak_naive) peak_naive = sn;
    }
    std::printf("anti-windup: %d saturated steps, overshoot %.3g %% (naive integral %.3g %%)\n",
                n_sat, 100.0 * (peak - st) / st, 100.0 * (peak_naive - st) / st);
    CHECK(peak - st < 0.01 * st);
    CHECK(peak_naive - st > 10.0 * (peak - st) + 0.01 * st);
    // a wound-up integral that pulls against the cap unwinds (e v_try < 0 branch)
    double Iw = -1e3 * T * st;     // would command a large outward velocity
    const double I0 = Iw;
    const double v = command_velocity(pi, meas(area, K, dt, 0.5 * st, st, 0.0, nc), Iw);
    CHECK(v == -vmax);
    CHECK(Iw == I0 + 0.5 * st * dt);   // integrated although the command is beyond the cap
  }
  // without contacts the plain law decides (free approach at the cap) and I is untouched
  {
    const Law pi = {0.5, 0.05, true, 1e-4};
    double I = 3.0;
    CHECK(command_velocity(pi, meas(area, 0.0, dt, 0.0, st, 0.01, 0), I) == 0.05);
    CHECK(I == 3.0);
  }
}

int main()
{
  test_command_velocity();
  const double dt = 1.0e-6, area = 4.0e-4, kn = 2.0e4;
  const long nc = 50;
  const double ksum = kn * nc;

  // Eq. 9: G = alpha A / (kn Nc dt)
  CHECK_REL(gain(0.5, area, ksum, dt), 0.5 * area / (kn * nc * dt), 1e-14);
  CHECK(gain(0.5, area, 0.0, dt) == 0.0);
  CHECK(gain(0.5, area, -1.0, dt) == 0.0);

  // alpha range (0, 1]
  CHECK(alpha_valid(0.5));
  CHECK(alpha_valid(1.0));
  CHECK(!alpha_valid(0.0));
  CHECK(!alpha_valid(1.2));
  CHECK(!alpha_valid(-0.3));

  // Eq. 6 with sign convention (inward positive): measured below target -> move in
  const double vmax = 10.0;
  const double st = 1.0e5;
  double v = inward_velocity(0.5, area, ksum, dt, 0.9e5, st, vmax, nc);
  CHECK_REL(v, gain(0.5, area, ksum, dt) * (st - 0.9e5), 1e-14);
  CHECK(v > 0.0);
  v = inward_velocity(0.5, area, ksum, dt, 1.1e5, st, vmax, nc);
  CHECK(v < 0.0);

  // Eq. 7-8: the stress change of one step is exactly alpha times the error (linear wall springs)
  for (double alpha = 0.1; alpha <= 1.0001; alpha += 0.1) {
    const double sm = 0.6e5;
    const double vin = inward_velocity(alpha, area, ksum, dt, sm, st, 1e9, nc);
    CHECK_REL(stress_increment(ksum, vin, dt, area), alpha * (st - sm), 1e-12);
  }

  // quasi-static spring model: error decays geometrically as (1-alpha)^n, no overshoot for alpha<=1
  {
    const double alpha = 0.5;
    double sm = 0.0, e0 = st;
    for (int n = 1; n <= 20; ++n) {
      const double vin = inward_velocity(alpha, area, ksum, dt, sm, st, 1e9, nc);
      sm += stress_increment(ksum, vin, dt, area);
      CHECK(sm <= st * (1.0 + 1e-12));
      if (n == 20) CHECK_REL(st - sm, e0 * std::pow(1.0 - alpha, 20), 1e-9);
    }
  }
  // an underestimated stiffness by a factor 3 with alpha = 0.5 overshoots but stays stable
  {
    const double alpha = 0.5;
    double sm = 0.0;
    for (int n = 0; n < 60; ++n) {
      const double vin = inward_velocity(alpha, area, ksum, dt, sm, st, 1e9, nc);
      sm += stress_increment(3.0 * ksum, vin, dt, area);
    }
    CHECK_REL(sm, st, 1e-9);
  }

  // viscous dashpot: G = alpha A/(K dt + 2C); sampled loop e' = (1-a-b)e + b e_prev stays stable
  {
    const double csum = 40.0 * ksum * dt;   // dashpot-dominated, as for e = 0.5 Hertz contacts
    CHECK_REL(gain(0.5, area, ksum, dt, csum), 0.5 * area / (ksum * dt + 2 * csum), 1e-14);
    CHECK_REL(gain(0.5, area, ksum, dt, 0.0), gain(0.5, area, ksum, dt), 1e-15);
    // simulate sigma_{n+1} = sigma_n + K v_n dt/A + C (v_n - v_{n-1})/A
    for (int withC = 0; withC < 2; ++withC) {
      double sm = 0.0, vprev = 0.0, peak = 0.0;
      for (int n = 0; n < 4000; ++n) {
        const double vin = inward_velocity(0.5, area, ksum, dt, sm, st, 1e9, nc, withC ? csum : 0.0);
        sm += (ksum * vin * dt + csum * (vin - vprev)) / area;
        vprev = vin;
        if (std::fabs(sm) > peak) peak = std::fabs(sm);
        if (peak > 1e3 * st) break;
      }
      if (withC) { CHECK_REL(sm, st, 1e-6); CHECK(peak < 1.05 * st); }
      else CHECK(peak > 10.0 * st);          // Eq. 9 alone diverges against a stiff dashpot
    }
    // restitution -> beta, dashpot of a contact
    CHECK_REL(beta_from_restitution(0.5), std::log(2.0) / std::sqrt(std::log(2.0) * std::log(2.0) + M_PI * M_PI), 1e-14);
    CHECK(beta_from_restitution(1.0) == 0.0);
    CHECK_REL(hertz_damping(0.2, 1e4, 1e-5), 2.0 * std::sqrt(5.0 / 6.0) * 0.2 * std::sqrt(0.1), 1e-14);
  }

  // velocity cap
  v = inward_velocity(1.0, area, ksum, dt, 0.0, 1e12, 0.05, nc);
  CHECK_REL(v, 0.05, 1e-15);
  v = inward_velocity(1.0, area, ksum, dt, 1e12, 1.0, 0.05, nc);
  CHECK_REL(v, -0.05, 1e-15);

  // Nc = 0: approach at the cap, never NaN (even with a NaN-prone zero stiffness)
  v = inward_velocity(0.5, area, 0.0, dt, 0.0, st, 0.05, 0);
  CHECK_REL(v, 0.05, 1e-15);
  CHECK(!std::isnan(v));
  // contacts of zero overlap (k_sum = 0): cap in the error's direction
  CHECK_REL(inward_velocity(0.5, area, 0.0, dt, 0.0, st, 0.05, 3), 0.05, 1e-15);
  CHECK_REL(inward_velocity(0.5, area, 0.0, dt, 2 * st, st, 0.05, 3), -0.05, 1e-15);
  CHECK(inward_velocity(0.5, area, 0.0, dt, st, st, 0.05, 3) == 0.0);

  // Hertz: tangent stiffness is dF/d(delta), checked by a central difference
  {
    const double E_star = effective_modulus(5e7, 0.3, 5e7, 0.3);
    CHECK_REL(E_star, 5e7 / (2.0 * (1.0 - 0.09)), 1e-14);
    const double R = 1e-3, d = 4e-5, h = 1e-9;
    const double fd = (hertz_force(E_star, R, d + h) - hertz_force(E_star, R, d - h)) / (2 * h);
    CHECK_REL(hertz_tangent_stiffness(E_star, R, d), fd, 1e-6);
    CHECK(hertz_tangent_stiffness(E_star, R, 0.0) == 0.0);
    CHECK(hertz_tangent_stiffness(E_star, R, -1e-6) == 0.0);
  }
  return check_summary("test_servo");
}
