// Unit tests of src_ext/kernels/burgers_kernel.h against the closed forms of seed 003 (Eq 7, 8) and
// the Burgers relaxation function in shared/design/verification-anchors.md.
#include "burgers_kernel.h"
#include "check.h"

#include <cmath>

using namespace geomech::burgers;

// Fig 3 of seed 003: Km = Kk = 1.52e9 N/m, Cm = 3.8e8 N s/m, Ck = 3.8e7 N s/m.
static const double FIG3_K = 1.52e9;
static const double FIG3_CM = 3.8e8;
static const double FIG3_CK = 3.8e7;
static const double NO_CAP = 1e300;        // slider limit that never acts
static const double PROBE_DU = 1e-9;       // displacement probe for the force-control solve [m]

static Params fig3() { Params p; p.Km = FIG3_K; p.Kk = FIG3_K; p.Cm = FIG3_CM; p.Ck = FIG3_CK; return p; }

// Force control with a displacement-driven kernel: the step is affine in du (below the slider), so two
// probes give the du that makes F = T. Returns that du (x component; loading along x).
static double du_for_force(const State& s, const Params& p, double dt, double T) {
  State s0 = s, s1 = s;
  const double z[3] = {0.0, 0.0, 0.0};
  const double d1[3] = {PROBE_DU, 0.0, 0.0};
  const double F0 = step(s0, p, z, dt, NO_CAP).F[0];
  const double F1 = step(s1, p, d1, dt, NO_CAP).F[0];
  return (T - F0) * PROBE_DU / (F1 - F0);
}

// Creep under constant T vs Eq 7 for a given dt; returns the worst relative error.
static double creep_error(double dt, double t_end, double T) {
  const Params p = fig3();
  State s; zero_state(s);
  double u = 0.0;
  // instantaneous loading at t = 0 (dt = 0: only the Maxwell spring responds)
  double du = du_for_force(s, p, 0.0, T);
  double dv[3] = {du, 0.0, 0.0};
  double c = step(s, p, dv, 0.0, NO_CAP).irreversible[0];  // irreversible displacement
  u += du;
  double worst = std::fabs(u - creep_displacement(p, T, 0.0)) / creep_displacement(p, T, 0.0);
  const int n = static_cast<int>(std::floor(t_end / dt + 0.5));
  for (int i = 1; i <= n; ++i) {
    du = du_for_force(s, p, dt, T);
    dv[0] = du;
    StepResult r = step(s, p, dv, dt, NO_CAP);
    CHECK_REL(r.F[0], T, 1e-12);
    c += r.irreversible[0];
    u += du;
    const double exact = creep_displacement(p, T, i * dt);
    const double err = std::fabs(u - exact) / exact;
    if (err > worst) worst = err;
  }
  // u is also the sum of the element displacements
  CHECK_REL(s.a[0] + c + s.k[0], u, 1e-10);  // round-off over up to 2e5 steps
  return worst;
}

static void test_creep_constant_force() {
  const double T = 1.0;  // N
  // dt from 1/2500 of the Kelvin time Ck/Kk = 0.025 s up to 4 Kelvin times
  const double dts[] = {1e-5, 1e-3, 1e-2, 0.1};
  for (double dt : dts) {
    const double err = creep_error(dt, 2.0, T);
    std::printf("creep vs Eq 7, dt = %g s: max rel err %.3g\n", dt, err);
    CHECK(err < 1e-6);
  }
}

static void test_creep_rate() {
  // Eq 8: the creep rate; measured from the displacement increments of a force-controlled run.
  const Params p = fig3();
  const double T = 1.0, dt = 1e-6;
  State s; zero_state(s);
  double dv[3] = {du_for_force(s, p, 0.0, T), 0.0, 0.0};
  step(s, p, dv, 0.0, NO_CAP);
  const double probe_times[] = {0.0, 0.01, 0.025, 0.1};
  int next = 0;
  double t = 0.0;
  for (int i = 1; i <= 100001 && next < 4; ++i) {
    dv[0] = du_for_force(s, p, dt, T);
    step(s, p, dv, dt, NO_CAP);
    const double tmid = t + 0.5 * dt;
    t += dt;
    if (tmid >= probe_times[next]) {
      const double rate = dv[0] / dt;
      const double exact = creep_rate(p, T, tmid);
      std::printf("creep rate at t = %.4g s: %.9g vs Eq 8 %.9g\n", tmid, rate, exact);
      CHECK_REL(rate, exact, 1e-6);
      ++next;
    }
  }
  CHECK(next == 4);
  // Eq 8 is the derivative of Eq 7
  const double h = 1e-7, tt = 0.03;
  CHECK_REL((creep_displacement(p, T, tt + h) - creep_displacement(p, T, tt - h)) / (2 * h),
            creep_rate(p, T, tt), 1e-6);
}

// Relaxation: step displacement u0 at t = 0, then held. Returns worst relative error vs closed form.
static double relaxation_error(const Params& p, double dt, double u0, bool maxwell_only) {
  State s; zero_state(s);
  double dv[3] = {u0, 0.0, 0.0};
  StepResult r = step(s, p, dv, 0.0, NO_CAP);
  CHECK_REL(r.F[0], p.Km * u0, 1e-12);
  dv[0] = 0.0;
  const double probes[] = {0.005, 0.02, 0.1, 0.5, 1.0};
  double worst = 0.0;
  int next = 0;
  const int n = static_cast<int>(1.0 / dt + 0.5);
  for (int i = 1; i <= n; ++i) {
    r = step(s, p, dv, dt, NO_CAP);
    const double t = i * dt;
    if (next < 5 && t >= probes[next] - 0.5 * dt) {
      const double exact = maxwell_only ? p.Km * u0 * std::exp(-p.Km * t / p.Cm)
                                        : relaxation_force(p, u0, t);
      const double err = std::fabs(r.F[0] - exact) / exact;
      if (err > worst) worst = err;
      ++next;
    }
  }
  return worst;
}

static void test_relaxation() {
  const double u0 = 1e-9;
  const Params p = fig3();
  // closed form at t = 0 is the Maxwell spring alone
  CHECK_REL(relaxation_force(p, u0, 0.0), p.Km * u0, 1e-12);
  const double e1 = relaxation_error(p, 1e-5, u0, false);
  const double e2 = relaxation_error(p, 5e-6, u0, false);
  const double e3 = relaxation_error(p, 1e-6, u0, false);
  std::printf("Burgers relaxation: rel err %.3g (dt 1e-5), %.3g (5e-6), %.3g (1e-6); order %.3f\n",
              e1, e2, e3, std::log(e1 / e2) / std::log(2.0));
  CHECK(e3 < 1e-4);
  CHECK(std::fabs(std::log(e1 / e2) / std::log(2.0) - 1.0) < 0.1);  // first order in dt
  // Maxwell element alone: a rigid Kelvin element (Kk huge) leaves F = Km u0 exp(-Km t/Cm)
  Params pm = p;
  pm.Kk = 1e30;
  pm.Ck = 1.0;
  const double em = relaxation_error(pm, 1e-6, u0, true);
  std::printf("Maxwell relaxation: rel err %.3g (dt 1e-6)\n", em);
  CHECK(em < 1e-5);
}

static void test_large_dt_stable() {
  // dt = 10 s (40x the Maxwell time Cm/Km, 400x the Kelvin time): monotone decay, no overshoot
  const Params p = fig3();
  State s; zero_state(s);
  double dv[3] = {1e-9, 0.0, 0.0};
  double F = step(s, p, dv, 0.0, NO_CAP).F[0];
  dv[0] = 0.0;
  for (int i = 0; i < 50; ++i) {
    const double Fn = step(s, p, dv, 10.0, NO_CAP).F[0];
    CHECK(Fn >= 0.0 && Fn <= F);
    F = Fn;
  }
  CHECK(F < 1e-12 * p.Km * 1e-9);
}

static void test_slider() {
  const Params p = fig3();
  const double mu_N = 0.5 * 2.0;  // mu = 0.5, N = 2 N
  const double dt = 1e-4;
  State s; zero_state(s);
  // push in a 3D direction in the plane z = 0 until well past the slider limit
  const double dir[3] = {0.6, 0.8, 0.0};
  const double inc = 2e-11;  // m per step
  double u[3] = {0, 0, 0};
  double slider_work = 0.0, slip_len = 0.0;
  double c[3] = {0, 0, 0};  // irreversible displacement (Maxwell dashpot + slider)
  int nslide = 0;
  for (int i = 0; i < 2000; ++i) {
    double dv[3] = {inc * dir[0], inc * dir[1], inc * dir[2]};
    StepResult r = step(s, p, dv, dt, mu_N);
    for (int d = 0; d < 3; ++d) { u[d] += dv[d]; c[d] += r.irreversible[d]; }
    CHECK(norm3(r.F) <= mu_N * (1 + 1e-14));
    if (r.sliding) {
      ++nslide;
      CHECK_REL(norm3(r.F), mu_N, 1e-13);
      CHECK_REL(r.F[0] / norm3(r.F), dir[0], 1e-9);  // force stays along the push
      CHECK(r.slider_work >= 0.0);
      slider_work += r.slider_work;
      slip_len += norm3(r.slip);
    }
  }
  CHECK(nslide > 1000);
  CHECK_REL(slider_work, mu_N * slip_len, 1e-12);
  // kinematic identity u = a + c + k holds through sliding
  for (int d = 0; d < 2; ++d) CHECK_REL(s.a[d] + c[d] + s.k[d], u[d], 1e-10);
  // elastic (Hertz-Mindlin phase) slider
  double sh[3] = {0, 0, 0};
  const double kt = 1e9;
  double dv[3] = {3e-9, 4e-9, 0.0};
  const double nz[3] = {0.0, 0.0, 1.0};
  ElasticStepResult er = elastic_step(sh, dv, nz, kt, mu_N);
  CHECK(er.sliding);
  CHECK_REL(norm3(er.F), mu_N, 1e-14);
  CHECK_REL(kt * norm3(sh), mu_N, 1e-14);
  // zero normal force: no tangential force at all
  State s2; zero_state(s2);
  StepResult r0 = step(s2, p, dv, dt, 0.0);
  CHECK(norm3(r0.F) == 0.0);
}

static void test_conversion() {
  // Hertz-Mindlin spring kt carrying F; converted with Km = Kk = 2 kt: force unchanged, and with the
  // dashpots "inactivated" (Cm -> infinity, Ck -> 0) the series stiffness equals kt (seed 003 §2.2.3).
  const double kt = 7.3e8;
  double sh[3] = {1e-9, -2e-9, 0.5e-9};
  State s;
  Params p;
  const double TWICE = 2.0;
  from_elastic(sh, kt, TWICE, TWICE, s, p);
  CHECK_REL(p.Km, 2 * kt, 1e-15);
  CHECK_REL(p.Kk, 2 * kt, 1e-15);
  double F[3];
  force(s, p, F);
  for (int d = 0; d < 3; ++d) CHECK_REL(F[d], kt * sh[d], 1e-14);
  Params inactive = p;
  inactive.Cm = 1e300;
  inactive.Ck = 1e-300;
  State s1 = s;
  const double z[3] = {0, 0, 0};
  StepResult r = step(s1, inactive, z, 1e-6, NO_CAP);
  for (int d = 0; d < 3; ++d) CHECK_REL(r.F[d], kt * sh[d], 1e-12);  // equilibrium undisturbed
  CHECK_REL(r.stiffness, kt, 1e-12);
  // with the paper's dashpots the force is unchanged at the switch, then relaxes slowly
  Params act = p;
  act.Cm = FIG3_CM;
  act.Ck = FIG3_CK;
  State s2 = s;
  r = step(s2, act, z, 1e-6, NO_CAP);
  CHECK(std::fabs(r.F[0] - kt * sh[0]) < 1e-5 * std::fabs(kt * sh[0]));
  // back-conversion keeps the force
  double back[3];
  to_elastic(s, p, kt, back);
  for (int d = 0; d < 3; ++d) CHECK_REL(back[d], sh[d], 1e-14);
}

static void test_plane_rotation() {
  State s; zero_state(s);
  s.a[0] = 1.0; s.a[2] = 0.2;
  s.k[1] = 2.0; s.k[2] = -0.1;
  const double n[3] = {0, 0, 1};
  rotate_state(s, n);
  CHECK(s.a[2] == 0.0 && s.k[2] == 0.0);
  CHECK(s.a[0] == 1.0 && s.k[1] == 2.0);
}

// Reference: the Hertz-Mindlin update of LIGGGHTS-PUBLIC 3.8.0 `tangential history`
// (tangential_model_history.h, surfacesIntersect), written out as there; the force on particle i
// is Ft. The kernel's elastic_step must give the same bits (it is what the DEM adaptor runs).
static bool liggghts_history_step(double shear[3], const double vtr[3], double dt, const double en[3],
                                  double kt, double xmu, double Fn, double Ft[3]) {
  shear[0] += vtr[0] * dt;
  shear[1] += vtr[1] * dt;
  shear[2] += vtr[2] * dt;
  const double rsht = shear[0]*en[0] + shear[1]*en[1] + shear[2]*en[2];
  shear[0] -= rsht * en[0];
  shear[1] -= rsht * en[1];
  shear[2] -= rsht * en[2];
  const double shrmag = std::sqrt(shear[0]*shear[0] + shear[1]*shear[1] + shear[2]*shear[2]);
  Ft[0] = -(kt * shear[0]);
  Ft[1] = -(kt * shear[1]);
  Ft[2] = -(kt * shear[2]);
  const double Ft_shear = kt * shrmag;
  const double Ft_friction = xmu * std::fabs(Fn);
  const bool sliding = Ft_shear > Ft_friction;
  if (sliding) {
    if (shrmag != 0.0) {
      const double ratio = Ft_friction / Ft_shear;
      for (int d = 0; d < 3; ++d) { Ft[d] *= ratio; shear[d] = -Ft[d]/kt; }
    } else Ft[0] = Ft[1] = Ft[2] = 0.0;
  }
  return sliding;
}

// unit normal of a contact plane tilted by angle phi about the x axis, then spun by psi about z
static void tilted_normal(double phi, double psi, double n[3]) {
  n[0] = std::sin(phi) * std::sin(psi);
  n[1] = -std::sin(phi) * std::cos(psi);
  n[2] = std::cos(phi);
}

static void test_elastic_step_is_tangential_history() {
  // a contact whose plane wobbles and rotates, loaded back and forth through the slider
  const double kt = 3.7e8, xmu = 0.45, dt = 2.3e-7;
  double s_k[3] = {0, 0, 0}, s_ref[3] = {0, 0, 0};
  int nslide = 0;
  for (int i = 0; i < 4000; ++i) {
    double n[3];
    tilted_normal(0.3 * std::sin(1e-3 * i), 2e-3 * i, n);
    // a velocity with a normal component too (the step removes it with the projection)
    const double vtr[3] = {6e-5 * std::cos(3e-3 * i), 4.5e-5 * std::sin(2e-3 * i), 1e-5};
    const double Fn = 2.0 + std::sin(5e-3 * i);
    double Ft[3];
    const bool sl_ref = liggghts_history_step(s_ref, vtr, dt, n, kt, xmu, Fn, Ft);
    const double du[3] = {vtr[0] * dt, vtr[1] * dt, vtr[2] * dt};
    const ElasticStepResult r = elastic_step(s_k, du, n, kt, xmu * std::fabs(Fn));
    CHECK(r.sliding == sl_ref);
    for (int d = 0; d < 3; ++d) {
      CHECK(-r.F[d] == Ft[d]);          // bit for bit
      CHECK(s_k[d] == s_ref[d]);
    }
    CHECK(std::fabs(dot3(s_k, n)) < 1e-15 * (norm3(s_k) + 1e-300) + 1e-30);  // stays in the plane
    if (r.sliding) ++nslide;
  }
  std::printf("elastic_step vs tangential history: 4000 steps bit-identical (%d sliding)\n", nslide);
  CHECK(nslide > 100 && nslide < 3900);   // both regimes exercised
  // the pass without history update: force of the stored spring, capped, spring untouched
  double s2[3] = {4e-9, -3e-9, 0.0};
  double F[3];
  CHECK(elastic_force(s2, 1e9, 1.0, false, F));
  CHECK_REL(norm3(F), 1.0, 1e-15);
  CHECK(s2[0] == 4e-9 && s2[1] == -3e-9);
  CHECK(!elastic_force(s2, 1e9, 10.0, false, F));
  CHECK(F[0] == 1e9 * 4e-9 && F[1] == 1e9 * -3e-9);
  double G[3] = {3.0, 4.0, 0.0};
  CHECK(cap_force(G, 2.5));
  CHECK_REL(G[0], 1.5, 1e-15);
  CHECK_REL(G[1], 2.0, 1e-15);
  CHECK(!cap_force(G, 2.5 * (1 + 1e-12)));
}

static void test_contact_plane_projection() {
  // Rigid rotation of the contact plane by Theta in N equal steps theta = Theta/N about the axis
  // e = n0 x t0 (t0: direction of the shear spring), no displacement increment. Closed form of the
  // step-wise projection: s_N = |s_0| cos^N(theta) t_N, t_N = t0 rotated by Theta, so |F| is kept
  // up to the factor cos^N(theta) = 1 - Theta*theta/2 + ... (-> 1 as theta -> 0) and F turns with
  // the plane.
  const double kt = 1e9, Fmax = 1e300;
  const double Theta = 0.5;  // rad
  const int Ns[] = {10, 100, 1000};
  const double z[3] = {0, 0, 0};
  for (int N : Ns) {
    const double theta = Theta / N;
    double s[3] = {2e-9, 0.0, 0.0};     // t0 = x, n0 = z, e = n0 x t0 = y
    const double F0 = kt * norm3(s);
    ElasticStepResult r;
    r.F[0] = r.F[1] = r.F[2] = 0.0;
    for (int i = 1; i <= N; ++i) {
      // rotation by i*theta about y: n_i = (sin, 0, cos), t_i = (cos, 0, -sin)
      const double n[3] = {std::sin(i * theta), 0.0, std::cos(i * theta)};
      r = elastic_step(s, z, n, kt, Fmax);
    }
    const double tN[3] = {std::cos(Theta), 0.0, -std::sin(Theta)};
    const double expect = F0 * std::pow(std::cos(theta), N);
    CHECK_REL(norm3(r.F), expect, 1e-13);
    CHECK_REL(dot3(r.F, tN) / norm3(r.F), 1.0, 1e-14);     // turned with the plane
    CHECK(std::fabs(norm3(r.F) / F0 - 1.0) < Theta * theta);  // |F| kept to O(Theta*theta)
    std::printf("plane rotated %.2f rad in %d steps: |F|/|F0| = %.12f (cos^N = %.12f)\n",
                Theta, N, norm3(r.F) / F0, std::pow(std::cos(theta), N));
  }
  {
    // rotation about t0 itself: s stays normal to n, nothing changes (exactly)
    double s[3] = {2e-9, 0.0, 0.0};
    for (int i = 1; i <= 100; ++i) {
      const double n[3] = {0.0, -std::sin(0.01 * i), std::cos(0.01 * i)};
      const ElasticStepResult r = elastic_step(s, z, n, kt, Fmax);
      CHECK(r.F[0] == kt * 2e-9 && r.F[1] == 0.0 && r.F[2] == 0.0);
    }
    // twist about n: the projection does not turn s (LIGGGHTS's history has no twist update)
    const double n[3] = {0, 0, 1};
    const ElasticStepResult r = elastic_step(s, z, n, kt, Fmax);
    CHECK(r.F[0] == kt * 2e-9 && r.F[1] == 0.0);
  }
  {
    // the creep step in a rotating plane: the stored a and k follow the same closed form, and the
    // overload with n is rotate_state + step_force, bit for bit
    const Params p = fig3();
    const double dt = 1e-7;
    const StepCoeffs c = step_coeffs(p.Km, p.Kk, dt / p.Cm, dt / p.Ck);
    State s1; zero_state(s1);
    s1.a[0] = 1e-9; s1.k[0] = 5e-10;
    State s2 = s1;
    const int N = 200;
    const double theta = 0.3 / N;
    double F[3], F2[3];
    for (int i = 1; i <= N; ++i) {
      const double n[3] = {std::sin(i * theta), 0.0, std::cos(i * theta)};
      step_force(s1, c, n, z, Fmax, F);
      rotate_state(s2, n);
      step_force(s2, c, z, Fmax, F2);
      for (int d = 0; d < 3; ++d) CHECK(F[d] == F2[d] && s1.a[d] == s2.a[d] && s1.k[d] == s2.k[d]);
    }
    // a and k stay in the final plane, along t_N
    const double nN[3] = {std::sin(0.3), 0.0, std::cos(0.3)};
    CHECK(std::fabs(dot3(s1.a, nN)) < 1e-14 * norm3(s1.a));
    CHECK(std::fabs(dot3(s1.k, nN)) < 1e-14 * norm3(s1.k));
    CHECK(std::fabs(dot3(F, nN)) < 1e-14 * norm3(F));
  }
}

static void test_energy_balance() {
  // constant force T: the work T*du of each step equals the change of the spring energies
  // (Km a^2 + Kk k^2)/2 plus the dashpot dissipation reported by the kernel (exact for constant F)
  const Params p = fig3();
  const double T = 1.0, dt = 2e-3;
  State s; zero_state(s);
  double dv[3] = {du_for_force(s, p, 0.0, T), 0.0, 0.0};
  step(s, p, dv, 0.0, NO_CAP);
  double work = 0.0, diss = 0.0;
  const double E0 = 0.5 * (p.Km * s.a[0] * s.a[0] + p.Kk * s.k[0] * s.k[0]);
  for (int i = 0; i < 200; ++i) {
    dv[0] = du_for_force(s, p, dt, T);
    StepResult r = step(s, p, dv, dt, NO_CAP);
    work += r.F[0] * dv[0];
    diss += r.maxwell_work + r.kelvin_work + r.slider_work;
  }
  const double E1 = 0.5 * (p.Km * s.a[0] * s.a[0] + p.Kk * s.k[0] * s.k[0]);
  std::printf("energy balance: work %.9g = stored %.9g + dissipated %.9g\n", work, E1 - E0, diss);
  CHECK_REL(work, (E1 - E0) + diss, 1e-9);
}

static void test_one_minus_exp_neg() {
  // q = 1 - exp(-x) of the Kelvin update against expm1 (accurate to round-off) on both sides of the
  // switch from the Taylor polynomial to expm1, and against the naive 1 - exp(-x) where that is exact
  double worst = 0.0;
  for (double x = 1e-12; x < 60.0; x *= 1.37) {
    const double q = one_minus_exp_neg(x), ref = -std::expm1(-x);
    const double err = std::fabs(q - ref) / ref;
    if (err > worst) worst = err;
  }
  const double xs = KELVIN_SERIES_MAX * (1.0 - 1e-12), xe = KELVIN_SERIES_MAX;
  CHECK_REL(one_minus_exp_neg(xs), -std::expm1(-xs), 4e-16);
  CHECK_REL(one_minus_exp_neg(xe), -std::expm1(-xe), 4e-16);
  CHECK(one_minus_exp_neg(0.0) == 0.0);
  CHECK_REL(one_minus_exp_neg(2.0), 1.0 - std::exp(-2.0), 1e-15);
  std::printf("1 - exp(-x): worst rel err vs -expm1(-x) %.3g over 1e-12 <= x < 60\n", worst);
  CHECK(worst < 4e-16);
}

static void test_step_force_is_step() {
  // the DEM path (step_force with coefficients from per-pair tables dt/Cm, dt/Ck) is step()'s update
  const Params p = fig3();
  const double dt = 1e-4, Fmax = 0.3;
  const StepCoeffs c = step_coeffs(p.Km, p.Kk, dt / p.Cm, dt / p.Ck);
  State s1; zero_state(s1);
  State s2 = s1;
  for (int i = 0; i < 500; ++i) {
    const double du[3] = {1e-11 * std::cos(0.01 * i), 2e-11 * std::sin(0.013 * i), 0.0};
    double F[3];
    const bool sl = step_force(s1, c, du, Fmax, F);
    const StepResult r = step(s2, p, du, dt, Fmax);
    CHECK(sl == r.sliding);
    for (int d = 0; d < 3; ++d) {
      CHECK(F[d] == r.F[d]);
      CHECK(s1.a[d] == s2.a[d] && s1.k[d] == s2.k[d]);
    }
  }
  CHECK_REL(step_compliance(p, dt), 1.0 / p.Km + dt / p.Cm - std::expm1(-p.Kk * dt / p.Ck) / p.Kk, 1e-15);
}

int main() {
  test_one_minus_exp_neg();
  test_step_force_is_step();
  test_creep_constant_force();
  test_creep_rate();
  test_relaxation();
  test_large_dt_stable();
  test_slider();
  test_conversion();
  test_plane_rotation();
  test_elastic_step_is_tangential_history();
  test_contact_plane_projection();
  test_energy_balance();
  return check_summary("test_burgers");
}
