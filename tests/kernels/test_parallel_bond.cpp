// Unit tests of src_ext/kernels/parallel_bond_kernel.h against closed forms (P&C 2004).
#include "parallel_bond_kernel.h"
#include "check.h"
#include <algorithm>
#include <vector>

using namespace geomech::pbond;

int main() {
  const double R = 2e-3, lambda = 0.8;
  const double Rb = bond_radius(lambda, R, 1.5 * R);
  CHECK_REL(Rb, 0.8 * R, 1e-14);
  Geometry g = geometry_from_radius(Rb);
  CHECK_REL(g.A, kPi * Rb * Rb, 1e-14);
  CHECK_REL(g.I, kPi * Rb * Rb * Rb * Rb / 4.0, 1e-14);
  CHECK_REL(g.J, 2.0 * g.I, 1e-14);

  const Stiffness k = {1e12, 4e11};
  const double n[3] = {0.0, 0.0, 1.0};
  const double zero[3] = {0.0, 0.0, 0.0};
  const double dt = 1e-7;
  const int nstep = 1000;

  // axial: i moves away from j at v -> Fn = -kn A u (tension), sigma = kn u
  {
    State s; zero_state(s);
    const double v = 1e-3, vi[3] = {0, 0, v};
    double vr[3];
    for (int t = 0; t < nstep; ++t) {
      contact_velocity(n, R, R, vi, zero, zero, zero, vr);
      increment(s, g, k, n, vr, zero, zero, dt);
    }
    const double u = v * dt * nstep;
    CHECK_REL(-s.Fn / u, k.kn * g.A, 1e-12);
    Stress st = max_stress(s, g);
    CHECK_REL(st.sigma, k.kn * u, 1e-12);
    CHECK_ABS(st.tau, 0.0, 1e-12);
    CHECK(break_mode(st, 1.01 * k.kn * u, 1e30) == BREAK_NONE);
    CHECK(break_mode(st, 0.99 * k.kn * u, 1e30) == BREAK_TENSILE);
  }
  // shear: i slides along x -> Fs = -ks A u
  {
    State s; zero_state(s);
    const double v = 1e-3, vi[3] = {v, 0, 0};
    double vr[3];
    for (int t = 0; t < nstep; ++t) {
      contact_velocity(n, R, R, vi, zero, zero, zero, vr);
      rotate_with_bond_plane(s, n, zero, zero, dt);
      increment(s, g, k, n, vr, zero, zero, dt);
    }
    const double u = v * dt * nstep;
    CHECK_REL(-s.Fs[0] / u, k.ks * g.A, 1e-12);
    CHECK_ABS(s.Fn, 0.0, 1e-20);
    Stress st = max_stress(s, g);
    CHECK_REL(st.tau, k.ks * u, 1e-12);
    CHECK(break_mode(st, 1e30, 0.99 * k.ks * u) == BREAK_SHEAR);
  }
  // bending: omega_i about x -> Mb = -kn I theta; contact velocity gets a d_i*omega term
  {
    State s; zero_state(s);
    const double w = 1e-1, wi[3] = {w, 0, 0};
    for (int t = 0; t < nstep; ++t) {
      // pure relative rotation with no shear: counter-translate so that vrel = 0
      const double vr[3] = {0, 0, 0};
      increment(s, g, k, n, vr, wi, zero, dt);
    }
    const double th = w * dt * nstep;
    CHECK_REL(-s.Mb[0] / th, k.kn * g.I, 1e-12);
    Stress st = max_stress(s, g);
    CHECK_REL(st.sigma, k.kn * th * g.R, 1e-12);   // |M| R / I = kn theta R
  }
  // twisting: omega_i about n -> Mt = -ks J theta
  {
    State s; zero_state(s);
    const double w = 1e-1, wi[3] = {0, 0, w};
    for (int t = 0; t < nstep; ++t) {
      const double vr[3] = {0, 0, 0};
      increment(s, g, k, n, vr, wi, zero, dt);
    }
    const double th = w * dt * nstep;
    CHECK_REL(-s.Mt / th, k.ks * g.J, 1e-12);
    CHECK_REL(max_stress(s, g).tau, k.ks * th * g.R, 1e-12);
  }
  // contact velocity: rolling of i about x with axis at the contact gives -d_i w x n
  {
    const double wi[3] = {1.0, 0, 0};
    double vr[3];
    contact_velocity(n, 0.5, 0.5, zero, zero, wi, zero, vr);
    // (0.5*wx) x z = 0.5*(x cross z) = -0.5 y ; vrel = -(-0.5y) = +0.5 y
    CHECK_ABS(vr[1], 0.5, 1e-15);
  }
  // rotation with the bond plane: magnitude kept, result perpendicular to the new normal,
  // spin about n turns the vector by the spin angle
  {
    State s; zero_state(s);
    s.Fs[0] = 3.0; s.Mb[1] = 2.0;
    const double th = 0.01;
    const double n2[3] = {std::sin(th), 0.0, std::cos(th)};
    rotate_with_bond_plane(s, n2, zero, zero, 1.0);
    CHECK_REL(norm3(s.Fs), 3.0, 1e-14);
    CHECK_ABS(dot3(s.Fs, n2), 0.0, 1e-14);
    CHECK_REL(norm3(s.Mb), 2.0, 1e-14);
    State q; zero_state(q); q.Fs[0] = 1.0;
    const double wz[3] = {0, 0, 0.3};
    rotate_with_bond_plane(q, n, wz, wz, 0.5);   // angle 0.15 about z
    CHECK_REL(q.Fs[0], std::cos(0.15), 1e-14);
    CHECK_REL(q.Fs[1], std::sin(0.15), 1e-14);
  }
  // loads: Newton's third law and zero total moment about the origin
  {
    State s; s.Fn = 5.0; s.Fs[0] = 1.0; s.Fs[1] = -2.0; s.Fs[2] = 0.0; s.Mt = 0.7;
    s.Mb[0] = 0.3; s.Mb[1] = 0.1; s.Mb[2] = 0.0;
    const double xi[3] = {0, 0, 3.0}, xj[3] = {0, 0, 0};
    double Fi[3], Ti[3], Tj[3];
    loads(s, n, 1.0, 2.0, Fi, Ti, Tj);
    double mi[3], mj[3], Fj[3] = {-Fi[0], -Fi[1], -Fi[2]};
    cross3(xi, Fi, mi); cross3(xj, Fj, mj);
    for (int c = 0; c < 3; ++c) CHECK_ABS(mi[c] + mj[c] + Ti[c] + Tj[c], 0.0, 1e-13);
    Stress st = max_stress(s, g);
    CHECK_REL(st.sigma, -5.0 / g.A + std::sqrt(0.1) * g.R / g.I, 1e-13);
    CHECK_REL(st.tau, std::sqrt(5.0) / g.A + 0.7 * g.R / g.J, 1e-13);
  }
  // strengths: symmetric in the tags, seed dependent, mean/sd of many bonds
  {
    CHECK(draw_strength(10e6, 3e6, 17, 42, 5, 0) == draw_strength(10e6, 3e6, 42, 17, 5, 0));
    CHECK(draw_strength(10e6, 3e6, 17, 42, 5, 0) != draw_strength(10e6, 3e6, 17, 42, 6, 0));
    CHECK(draw_strength(10e6, 3e6, 17, 42, 5, 0) != draw_strength(10e6, 3e6, 17, 42, 5, 1));
    CHECK(draw_strength(10e6, 0.0, 1, 2, 5, 0) == 10e6);
    const int N = 200000;
    double m = 0, m2 = 0;
    for (int a = 1; a <= N; ++a) {
      const double x = draw_strength(10.0, 1.0, a, a + 7, 12345, 0);
      m += x; m2 += x * x;
    }
    m /= N; m2 = m2 / N - m * m;
    CHECK_ABS(m, 10.0, 0.01);
    CHECK_ABS(std::sqrt(m2), 1.0, 0.01);
  }
  // Weibull strengths (pbStrengthDistribution 1): modulus from the cv against closed forms
  // (m = 1 exponential, cv = 1; m = 2 Rayleigh, cv² = 4/π − 1), mean/sd of many bonds, and the
  // empirical CDF against 1 − exp(−(s/λ)^m) (Kolmogorov–Smirnov, 1.63/√N = the 1 % critical value)
  {
    CHECK_REL(weibull_modulus(1.0), 1.0, 1e-10);
    CHECK_REL(weibull_modulus(std::sqrt(4.0 / kPi - 1.0)), 2.0, 1e-10);
    CHECK_REL(std::sqrt(weibull_cv2(weibull_modulus(0.3))), 0.3, 1e-10);
    CHECK(draw_strength_weibull(10e6, 0.0, 1, 2, 5, 0) == 10e6);
    CHECK(draw_strength(STRENGTH_NORMAL, 10e6, 3e6, 17, 42, 5, 0) == draw_strength(10e6, 3e6, 17, 42, 5, 0));
    CHECK(draw_strength(STRENGTH_WEIBULL, 10e6, 3e6, 17, 42, 5, 0) == draw_strength(STRENGTH_WEIBULL, 10e6, 3e6, 42, 17, 5, 0));
    const double mean = 10.0, sd = 3.0;
    const double mw = weibull_modulus(sd / mean), lam = mean / std::exp(std::lgamma(1.0 + 1.0 / mw));
    const int N = 200000;
    std::vector<double> x(N);
    double m = 0, m2 = 0;
    for (int a = 1; a <= N; ++a) {
      x[a - 1] = draw_strength_weibull(mean, sd, a, a + 7, 12345, 0);
      CHECK(x[a - 1] > 0.0);
      m += x[a - 1]; m2 += x[a - 1] * x[a - 1];
    }
    m /= N; m2 = m2 / N - m * m;
    CHECK_ABS(m, mean, 0.03);             // 4.5 standard errors (sd/√N = 0.0067)
    CHECK_ABS(std::sqrt(m2), sd, 0.03);
    std::sort(x.begin(), x.end());
    double dmax = 0.0;
    for (int i = 0; i < N; ++i) {
      const double F = -std::expm1(-std::pow(x[i] / lam, mw));
      dmax = std::max(dmax, std::max(std::fabs(F - (double) i / N), std::fabs(F - (double) (i + 1) / N)));
    }
    CHECK(dmax < 1.63 / std::sqrt((double) N));
    // the weak tail: P(s < mean/2) is larger than the normal draw's with the same mean and sd
    const double p_weibull = -std::expm1(-std::pow(0.5 * mean / lam, mw));
    const double p_normal = 0.5 * std::erfc((mean - 0.5 * mean) / (sd * std::sqrt(2.0)));
    CHECK(p_weibull > p_normal);
  }
  // the stress that drives corrosion (pbCorrosionStress): σ̄max with bending, or axial only
  {
    State s; zero_state(s);
    s.Fn = -5.0; s.Mb[0] = 0.3; s.Mb[1] = -0.1;
    const StressFactors f = stress_factors(g);
    const Stress st = max_stress(s, f);
    CHECK(corrosion_stress(CORROSION_MAX, s, f, st) == st.sigma);
    CHECK_REL(corrosion_stress(CORROSION_AXIAL, s, f, st), 5.0 / g.A, 1e-14);
    CHECK(corrosion_stress(CORROSION_AXIAL, s, f, st) < st.sigma);
  }
  // fast paths used per bond and step must agree with the direct formulas to round-off
  {
    // small-angle cos/sin (series below kSeriesAngle, libm above) vs libm
    const double angles[] = {1e-9, -3e-7, 2.5e-4, -9.99e-4, 1.5e-3, 0.3};
    for (double a : angles) {
      double c, sn;
      small_angle_sincos(a, c, sn);
      CHECK_REL(c, std::cos(a), 4e-16);
      CHECK_REL(sn, std::sin(a), 4e-16);
    }
    // projection: series (tiny tilt) and sqrt branch (large tilt) keep |v| and remove v·n
    const double tilts[] = {1e-7, 1e-4, 0.2};
    for (double t : tilts) {
      double v[3] = {2.0, -1.0, 0.0};   // ⊥ z
      const double nn[3] = {std::sin(t) * 0.6, std::sin(t) * 0.8, std::cos(t)};
      const double mz = norm3(v);
      project_keep_magnitude(v, nn);
      CHECK_REL(norm3(v), mz, 4e-16);
      CHECK_ABS(dot3(v, nn) / mz, 0.0, 1e-15);
    }
    // stresses with precomputed factors vs the direct divisions
    State s; s.Fn = -3.0; s.Fs[0] = 1.0; s.Fs[1] = -2.0; s.Fs[2] = 0.5; s.Mt = -0.7;
    s.Mb[0] = 0.03; s.Mb[1] = -0.01; s.Mb[2] = 0.02;
    const Stress a = max_stress(s, g), b = max_stress(s, stress_factors(g));
    CHECK_REL(b.sigma, a.sigma, 1e-15);
    CHECK_REL(b.tau, a.tau, 1e-15);
    // division-free pre-test: never says "safe" when the exact check breaks, and says "safe"
    // for strengths clearly above the stresses; scan strengths across the exact thresholds
    int wrong = 0, safe_far = 0;
    for (int k = -2000; k <= 2000; ++k) {
      const double f = 1.0 + k * 1e-4;
      const double sc = a.sigma * f, tc = a.tau * f;
      const int exact_t = break_mode(a, sc, 1e300), exact_s = break_mode(a, 1e300, tc);
      if (!may_break(s, g, sc, 1e300) && exact_t != BREAK_NONE) ++wrong;
      if (!may_break(s, g, 1e300, tc) && exact_s != BREAK_NONE) ++wrong;
      if (f > 1.0 + 1e-9 && !may_break(s, g, sc, 1e300) && !may_break(s, g, 1e300, tc)) ++safe_far;
    }
    CHECK(wrong == 0);
    CHECK(safe_far >= 1990);              // every strength > 1e-9 above the stress is excluded
    CHECK(may_break(s, g, 0.0, 1e300));   // zero strength: always evaluated exactly
    CHECK(may_break(s, g, 1e300, 0.0));
  }
  return check_summary("test_parallel_bond");
}
