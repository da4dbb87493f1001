// Unit tests of src_ext/kernels/rolling_kernel.h (seed 003 Eq 9-12).
#include "rolling_kernel.h"
#include "check.h"

#include <cmath>

using namespace geomech::rolling;

// Table 1 of seed 003: Jn = 0.8, eta = 0.15.
static const double TABLE1_JN = 0.8;
static const double TABLE1_ETA = 0.15;
static const double NO_CAP_ETA = 1e300;

static Params table1(double eta = TABLE1_ETA) { Params p; p.Jn = TABLE1_JN; p.eta = eta; return p; }

static void test_small_rotation_stiffness() {
  // equal radii, relative rotation theta about y, contact normal along x: M = -2 Jn N R theta (Eq 9)
  const double R = 2e-4, N = 3.0, theta = 1e-6, dt = 1e-6;
  const int nstep = 100;
  const Params p = table1(NO_CAP_ETA);
  State s; zero_state(s);
  const double n[3] = {1, 0, 0};
  const double v0[3] = {0, 0, 0};
  const double w1[3] = {0, theta / (nstep * dt), 0};
  const double w2[3] = {0, 0, 0};
  StepResult r;
  for (int i = 0; i < nstep; ++i) {
    double W[3];
    pair_rolling_velocity(R, R, w1, w2, v0, v0, n, 1.0 / (2 * R), W);
    r = step(s, p, n, W, N, R, R, dt);
  }
  CHECK_REL(r.M[1], -2 * TABLE1_JN * N * R * theta, 1e-12);
  CHECK(std::fabs(r.M[0]) < 1e-30 && std::fabs(r.M[2]) < 1e-30);
  CHECK(!r.sliding);
  std::printf("rolling stiffness: M = %.9g N m for theta = %g (2 Jn N R theta = %.9g)\n", r.M[1], theta,
              -2 * TABLE1_JN * N * R * theta);
  // different radii, particle 2 fixed and centres at rest: W = R1 w1 (Eq 10 with w2' = 0, w_c = 0)
  const double R1 = 1e-4, R2 = 3e-4;
  zero_state(s);
  for (int i = 0; i < nstep; ++i) {
    double W[3];
    pair_rolling_velocity(R1, R2, w1, w2, v0, v0, n, 1.0 / (R1 + R2), W);
    r = step(s, p, n, W, N, R1, R2, dt);
  }
  CHECK_REL(r.M[1], -2 * TABLE1_JN * N * R1 * theta, 1e-12);
}

static void test_kinematics() {
  const double R1 = 1e-4, R2 = 3e-4, d = R1 + R2;
  const double n[3] = {0, 0, 1};  // from 1 to 2; 1 at origin, 2 at (0,0,d)
  // rigid rotation of the pair: w1 = w2 = Omega, v2 - v1 = Omega x (x2 - x1): no rolling
  const double Om[3] = {3.0, -1.0, 2.0};
  const double x21[3] = {0, 0, d};
  double v2[3];
  cross3(Om, x21, v2);
  const double v1[3] = {0, 0, 0};
  double W[3];
  pair_rolling_velocity(R1, R2, Om, Om, v1, v2, n, 1.0 / d, W);
  CHECK(norm3(W) < 1e-15 * R2 * norm3(Om));
  // relative spin about the normal: W.n = 2 R1 R2/(R1+R2) (w1 - w2).n
  const double spin[3] = {0, 0, 4.0};
  pair_rolling_velocity(R1, R2, spin, Om, v1, v2, n, 1.0 / d, W);
  CHECK_REL(W[2], 2 * R1 * R2 / (R1 + R2) * (4.0 - 2.0), 1e-12);
  // pure rolling of sphere 1 over fixed equal sphere 2: W = R w1 (contact line turns at w1/2)
  const double R = 2e-4;
  const double w1[3] = {5.0, 0, 0};
  const double zero[3] = {0, 0, 0};
  // no slip at the contact: v1 + w1 x (R n) = 0
  double wxn[3];
  const double Rn[3] = {0, 0, R};
  cross3(w1, Rn, wxn);
  const double v1r[3] = {-wxn[0], -wxn[1], -wxn[2]};
  pair_rolling_velocity(R, R, w1, zero, v1r, zero, n, 1.0 / (2 * R), W);
  CHECK_REL(W[0], R * w1[0], 1e-12);
  // same on a wall (n from particle to wall): W = 2 R w1
  double Ww[3];
  wall_rolling_velocity(R, w1, v1r, zero, n, Ww);
  CHECK_REL(Ww[0], 2 * R * w1[0], 1e-12);
  // wall limit of the pair formula: R2 -> large
  const double Rbig = 1e6 * R;
  pair_rolling_velocity(R, Rbig, w1, zero, v1r, zero, n, 1.0 / (R + Rbig), W);
  CHECK_REL(W[0], Ww[0], 1e-5);
}

static void test_cap() {
  const double R1 = 1e-4, R2 = 3e-4, N = 2.0, dt = 1e-6;
  const Params p = table1();
  const double Mmax = TABLE1_ETA * R1 * N;  // eta * min(R1,R2) * N (Eq 12)
  CHECK_REL(moment_cap(p, R1, R2, N), Mmax, 1e-15);
  CHECK_REL(moment_cap(p, R2, R1, N), Mmax, 1e-15);
  State s; zero_state(s);
  const double n[3] = {0, 0, 1};
  // rolling about x and twisting about z at once: the cap acts on |M| of the 3D moment
  const double W[3] = {1e-3, 0, 2e-3};
  StepResult r;
  int nslide = 0;
  for (int i = 0; i < 20000; ++i) {
    r = step(s, p, n, W, N, R1, R2, dt);
    CHECK(norm3(r.M) <= Mmax * (1 + 1e-14));
    if (r.sliding) ++nslide;
  }
  CHECK(nslide > 0);
  CHECK_REL(norm3(r.M), Mmax, 1e-13);
  CHECK_REL(r.M[2] / r.M[0], 2.0, 1e-9);   // direction of the 3D moment kept
  CHECK(r.M[0] < 0 && r.M[2] < 0);         // opposes the rolling / twisting
  std::printf("rolling cap: |M| = %.9g N m vs eta*min(R1,R2)*N = %.9g\n", norm3(r.M), Mmax);
  // N -> 0: moment vanishes
  StepResult r0 = step(s, p, n, W, 0.0, R1, R2, dt);
  CHECK(norm3(r0.M) == 0.0);
}

static void test_plastic_dissipation() {
  // cyclic relative rotation of equal spheres, amplitude theta_a > theta_y = Mmax/(2 Jn N R):
  // dissipated energy per steady cycle = 4 Mmax (theta_a - theta_y) (elastic-perfectly-plastic loop)
  const double R = 2e-4, N = 1.5;
  const Params p = table1();
  const double Mmax = moment_cap(p, R, R, N);
  const double ky = stiffness(p, N) * R;  // moment per radian
  const double theta_y = Mmax / ky;
  const double theta_a = 4 * theta_y;
  const int nper = 40000;                 // steps per cycle
  const double dt = 1e-6;
  const double n[3] = {1, 0, 0};
  const double v0[3] = {0, 0, 0};
  const double zero[3] = {0, 0, 0};
  State s; zero_state(s);
  double theta = 0.0, E_work = 0.0, E_slip = 0.0;
  // triangle wave: 0 -> +a -> -a -> +a ... (first quarter brings it to +a, then full cycles)
  const int quarter = nper / 4;
  const double rate = theta_a / (quarter * dt);
  int dir = +1;
  for (int i = 0; i < quarter + 2 * nper; ++i) {
    if (i >= quarter && (i - quarter) % (nper / 2) == 0) dir = -dir;
    const double w1[3] = {0, dir * rate, 0};
    double W[3];
    pair_rolling_velocity(R, R, w1, zero, v0, v0, n, 1.0 / (2 * R), W);
    StepResult r = step(s, p, n, W, N, R, R, dt);
    theta += dir * rate * dt;
    if (i >= quarter + nper) {  // second full cycle: steady loop
      E_work += -r.M[1] * dir * rate * dt;               // -M1 . (w1 - w2) dt, moment at step end
      E_slip += norm3(r.M) * norm3(r.slip) / R;          // slider work, moment x slip rotation
    }
  }
  const double exact = 4 * Mmax * (theta_a - theta_y);
  std::printf("rolling plastic loop: work %.6g, slider work %.6g, 4 Mmax (theta_a - theta_y) = %.6g\n",
              E_work, E_slip, exact);
  CHECK_REL(E_slip, exact, 1e-3);
  CHECK_REL(E_work, exact, 1e-3);   // elastic part integrates to zero over the cycle
  CHECK(std::fabs(theta - theta_a) < 1e-9 * theta_a);
}

static void test_plane_rotation() {
  // a stored tangential moment follows the contact plane; the twisting part stays along n
  const Params p = table1(NO_CAP_ETA);
  State s; zero_state(s);
  s.Mt[1] = 1e-5;
  s.Mtw = 2e-6;
  const double ang = 1e-3;
  const double n[3] = {std::cos(ang), 0, std::sin(ang)};  // normal tilted from x towards z
  const double W[3] = {0, 0, 0};
  StepResult r = step(s, p, n, W, 1.0, 1e-4, 1e-4, 1e-6);
  CHECK(std::fabs(dot3(s.Mt, n)) < 1e-20);
  CHECK_REL(dot3(r.M, n), 2e-6, 1e-12);
  CHECK_REL(r.M[1], 1e-5, 1e-12);
  double M2[3];
  moment(s, p, n, 1.0, 1e-4, 1e-4, M2);
  for (int k = 0; k < 3; ++k) CHECK_REL(M2[k], r.M[k], 1e-12);
}

static void test_pair_step_is_step() {
  // the fused DEM path (pair_step) against pair_rolling_velocity + step over a random walk of the
  // kinematics (unequal radii, tilting normal, sliding and sticking), twist on and off
  const double R1 = 1.1e-4, R2 = 2.9e-4, dt = 1e-6;
  const Params p = table1();
  for (int twist_on = 0; twist_on < 2; ++twist_on) {
    State a; zero_state(a);
    State b = a, c = a;  // c: the mirrored call (-n, -dv, twist along -n), as the LIGGGHTS adaptor makes it
    int nslide = 0;
    double worst = 0.0;
    unsigned seed = 12345u;
    auto rnd = [&seed]() { seed = seed * 1103515245u + 12345u; return ((seed >> 8) & 0xffff) / 32768.0 - 1.0; };
    for (int i = 0; i < 4000; ++i) {
      const double ang = 0.3 * std::sin(1e-3 * i);
      const double n[3] = {std::cos(ang), std::sin(ang) * 0.6, std::sin(ang) * 0.8};
      const double bias = std::sin(i / 1500.0 * 6.283185307179586) > 0 ? 300.0 : -300.0;  // load, then reverse
      const double w1[3] = {50 * rnd(), bias + 50 * rnd(), 0.5 * bias + 50 * rnd()};
      const double w2[3] = {50 * rnd(), 50 * rnd(), 50 * rnd()};
      const double v1[3] = {1e-2 * rnd(), 1e-2 * rnd(), 1e-2 * rnd()};
      const double v2[3] = {1e-2 * rnd(), 1e-2 * rnd(), 1e-2 * rnd()};
      const double dv[3] = {v2[0] - v1[0], v2[1] - v1[1], v2[2] - v1[2]};
      const double N = 1.0 + 0.5 * std::sin(2e-3 * i), inv_d = 1.0 / (R1 + R2 - 1e-7);
      double W[3];
      pair_rolling_velocity(R1, R2, w1, w2, v1, v2, n, inv_d, W);
      if (!twist_on) { const double Wn = dot3(W, n); for (int k = 0; k < 3; ++k) W[k] -= Wn * n[k]; }
      const StepResult r = step(a, p, n, W, N, R1, R2, dt);
      double M[3];
      const bool sl = pair_step(b, p, n, w1, w2, dv, R1, R2, inv_d, N, dt, twist_on != 0, M);
      CHECK(sl == r.sliding);
      const double nm[3] = {-n[0], -n[1], -n[2]}, dvm[3] = {-dv[0], -dv[1], -dv[2]};
      double Mm[3];
      const bool slm = pair_step(c, p, nm, w1, w2, dvm, R1, R2, inv_d, N, dt, twist_on != 0, Mm);
      CHECK(slm == sl && c.Mtw == -b.Mtw);
      for (int k = 0; k < 3; ++k) CHECK(Mm[k] == M[k] && c.Mt[k] == b.Mt[k]);
      if (sl) ++nslide;
      const double Mmag = norm3(r.M) + 1e-300;
      for (int k = 0; k < 3; ++k) {
        const double e = std::fabs(M[k] - r.M[k]) / Mmag;
        if (e > worst) worst = e;
      }
    }
    std::printf("pair_step vs step (twist %s): worst |dM|/|M| %.3g, %d sliding steps\n",
                twist_on ? "on" : "off", worst, nslide);
    CHECK(worst < 1e-12);
    CHECK(nslide > 100 && nslide < 3900);
  }
}

int main() {
  test_pair_step_is_step();
  test_small_rotation_stiffness();
  test_kinematics();
  test_cap();
  test_plastic_dissipation();
  test_plane_rotation();
  return check_summary("test_rolling");
}
