// Kernel test of the stress-servo law (src_ext/kernels/servo_kernel.h): seed 001 Eq. 6-9.
#include "check.h"
#include "servo_kernel.h"
#include <limits>

using namespace servo_kernel;

int main()
{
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
