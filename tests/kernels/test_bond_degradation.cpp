// Unit tests of src_ext/kernels/bond_degradation_kernel.h: PSC (seed 000 Eq 1) and bond ageing
// (seed 004 Eq 1, reading (b)) against their closed-form integrals.
#include "bond_degradation_kernel.h"
#include "check.h"

using namespace geomech::bdeg;

static const double kPi = 3.14159265358979323846;

int main() {
  // ---- PSC: zero below threshold, closed-form rate inside, -inf at strength ----
  const PscParams p = {5e6, 1e-9, 4.0};
  const double sc = 20e6;
  CHECK(psc_rate(4.99e6, sc, p) == 0.0);
  CHECK(psc_advance(1e-3, 4.99e6, sc, p, 1e9) == 1e-3);
  CHECK_REL(psc_rate(10e6, sc, p), -1e-9 * std::exp(4.0 * 0.5), 1e-14);
  CHECK(std::isinf(psc_rate(20e6, sc, p)));
  CHECK(psc_max_dt(1e-3, 1e6, sc, p, 0.01) == unlimited());
  CHECK_REL(psc_max_dt(1e-3, 10e6, sc, p, 0.01), 0.01 * 1e-3 / (1e-9 * std::exp(2.0)), 1e-14);
  // constant tensile force F on a bond of initial diameter D0: sigma = 4F/(pi D^2);
  // time to failure T = int_{Dc}^{D0} dD / (beta1 exp(beta2 sigma(D)/sc)), Dc: sigma(Dc) = sc
  {
    const double D0 = 2e-3, F = 0.6 * sc * kPi * D0 * D0 / 4.0;
    const double Dc = std::sqrt(4.0 * F / (kPi * sc));
    double T = 0.0;                                     // fine midpoint quadrature
    const int nq = 200000;
    for (int q = 0; q < nq; ++q) {
      const double D = Dc + (q + 0.5) * (D0 - Dc) / nq;
      T += (D0 - Dc) / nq / (p.rate * std::exp(p.exponent * 4.0 * F / (kPi * D * D) / sc));
    }
    double D = D0, t = 0.0;
    const double f = 1e-4;   // frozen-stress step error ~ f*beta2*sigma/sc (constant force)
    for (int it = 0; it < 10000000; ++it) {
      const double sig = 4.0 * F / (kPi * D * D);
      if (sig >= sc) break;
      const double dt = psc_max_dt(D, sig, sc, p, f);
      D = psc_advance(D, sig, sc, p, dt);
      t += dt;
    }
    CHECK_REL(t, T, 1e-3);
    std::printf("PSC time to failure: stepped %.6g s, integral %.6g s\n", t, T);
  }
  // ---- ageing (reading b): g = exp(beta2 (s - beta1)) ----
  const AgeingParams a = {0.4, 40.0, 5e-11};
  CHECK(ageing_integrand(0.39e6, 1e6, a) == 0.0);
  CHECK_REL(ageing_integrand(0.4e6, 1e6, a), 1.0, 1e-14);
  CHECK_REL(ageing_integrand(0.73e6, 1e6, a), std::exp(40.0 * 0.33), 1e-13);
  // constant s: failure when 1 - beta3 g t = s -> t_f = (1 - s)/(beta3 g); s = 0.73 -> ~1e4 s
  {
    const double s = 0.73, sb0 = 10e6, sn = s * sb0;
    const double tf = (1.0 - s) / (a.rate * std::exp(a.exponent * (s - a.threshold)));
    CHECK(tf > 5e3 && tf < 2e4);
    double G = 0.0, t = 0.0;
    const double dt = 1.0;
    while (sb0 * ageing_factor(G, a) > sn) { G = ageing_advance(G, sn, sb0, a, dt); t += dt; }
    CHECK_ABS(t, tf, dt);
    CHECK_REL(ageing_max_dt(0.0, sn, sb0, a, 0.01), 0.01 / (a.rate * std::exp(a.exponent * 0.33)), 1e-13);
    CHECK(ageing_max_dt(0.0, 0.3 * sb0, sb0, a, 0.01) == unlimited());
    std::printf("ageing s=0.73: stepped %.6g s, closed form %.6g s\n", t, tf);
  }
  CHECK(ageing_factor(1e11, a) == 0.0);
  return check_summary("test_bond_degradation");
}
