// Unit tests of src_ext/kernels/bond_kelvin_kernel.h: a Kelvin element in series with the bond
// spring, against the closed forms of the header (creep under constant force, standard-linear-
// solid relaxation at fixed displacement), the step control and the carry with the bond plane.
#include "bond_kelvin_kernel.h"
#include "check.h"

using namespace geomech::bkelvin;

int main() {
  const KelvinParams p = {1.5, 40.0 * 3600.0};            // phi 1.5, tau 40 h
  const double kA = 2e6;                                   // k_n * A [N/m]
  CHECK(params_valid(p) && active(p));
  CHECK(!params_valid(KelvinParams{-0.1, 1.0}) && !params_valid(KelvinParams{1.0, 0.0}));
  CHECK(params_valid(KelvinParams{0.0, 0.0}) && !active(KelvinParams{0.0, 0.0}));
  CHECK(std::isinf(max_dt(KelvinParams{0.0, 1.0}, 0.01)));
  CHECK_REL(max_dt(p, 0.01), 0.01 * p.time / 2.5, 1e-15);

  // ---- constant force P: F restored to P after every step (equilibrium), u = (F + K)/kA ----
  // exact for any step length (the force is constant over each step)
  {
    const double P = 3.0;
    double K = 0.0, t = 0.0;
    const double dts[] = {60.0, 3600.0, 7200.0, 36000.0, 1e5, 3e5};
    for (int rep = 0; rep < 4; ++rep)
      for (double dt : dts) {
        double F = P;
        const double K_before = K;
        step(F, K, p.ratio, step_fraction(dt, p));
        t += dt;
        CHECK_REL((P + K) / kA, creep_displacement_constant_force(P, kA, p, t), 1e-12);
        CHECK_ABS(P - F, K - K_before, 1e-15 * P * (1.0 + p.ratio));   // the spring gave up what the Kelvin took (round-off of P)
      }
    // long-time limit: creep displacement = phi x elastic displacement
    double F = P;
    step(F, K, p.ratio, step_fraction(1e9, p));
    CHECK_REL(K, p.ratio * P, 1e-12);
    // a negative (tensile) force creeps the other way, symmetric
    double Fm = -P, Km = 0.0;
    step(Fm, Km, p.ratio, step_fraction(3600.0, p));
    CHECK_REL(Km, -p.ratio * P * step_fraction(3600.0, p), 1e-14);
  }

  // ---- fixed displacement: F + K = F0 stays, F relaxes to F0/(1+phi) (SLS) ----
  {
    const double F0 = 10.0, T = 200.0 * 3600.0;
    const double fracs[] = {1e-2, 1e-3};
    for (double f : fracs) {
      double F = F0, K = 0.0, t = 0.0, errmax = 0.0;
      const double dt = max_dt(p, f);
      while (t < T) {
        step(F, K, p.ratio, step_fraction(dt, p));
        t += dt;
        CHECK_REL(F + K, F0, 1e-13);                     // total displacement unchanged
        const double e = std::fabs(F - relaxation_force_fixed_displacement(F0, p, t)) / F0;
        if (e > errmax) errmax = e;
      }
      // first-order scheme: error ~ f/2 of the relaxing part phi/(1+phi) F0 = 0.6 F0
      CHECK(errmax < 0.5 * f);
      CHECK(errmax > 0.05 * f);                          // and it is first order, not exact
      CHECK_REL(F, F0 / (1.0 + p.ratio), 1e-3);
    }
  }

  // ---- vector step: each component as the scalar one ----
  {
    double F[3] = {1.0, -2.0, 0.5}, K[3] = {0.1, 0.0, -0.2};
    double Fs[3] = {1.0, -2.0, 0.5}, Ks[3] = {0.1, 0.0, -0.2};
    const double a = step_fraction(5000.0, p);
    step3(F, K, p.ratio, a);
    for (int c = 0; c < 3; ++c) {
      step(Fs[c], Ks[c], p.ratio, a);
      CHECK(F[c] == Fs[c] && K[c] == Ks[c]);
    }
  }

  // ---- carry with the bond plane: as the bond's own shear force (rotate_with_bond_plane) ----
  {
    geomech::pbond::State s;
    geomech::pbond::zero_state(s);
    s.Fs[0] = 0.3; s.Fs[1] = -0.7; s.Fs[2] = 0.01;
    double v[3] = {0.3, -0.7, 0.01};
    const double nn[3] = {0.0, 0.1, 1.0};
    const double l = std::sqrt(1.01);
    const double n[3] = {nn[0] / l, nn[1] / l, nn[2] / l};
    const double wi[3] = {0.5, 2.0, 300.0}, wj[3] = {-1.0, 0.0, 100.0};
    geomech::pbond::rotate_with_bond_plane(s, n, wi, wj, 1e-3);
    carry_with_bond_plane(v, n, wi, wj, 1e-3);
    for (int c = 0; c < 3; ++c) CHECK(v[c] == s.Fs[c]);
    CHECK_ABS(geomech::pbond::dot3(v, n), 0.0, 1e-15);
  }
  return check_summary("bond_kelvin_kernel");
}
