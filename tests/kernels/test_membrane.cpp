// Kernel test of the flexible membrane arithmetic (src_ext/kernels/membrane_kernel.h):
// CST forces (energy gradient, rigid motion, uniaxial closed form), follower pressure balance
// on a deformed membrane, closed-surface force balance, volume (seed 001 Eq. 10-16), contact.
#include "check.h"
#include "membrane_kernel.h"
#include <cstdlib>
#include <vector>

using namespace geomech::membrane;

static const double PI = 3.14159265358979323846;
// seed 001 Table 1 membrane
static const double EM = 7.86e6, NUM = 0.47, TM = 5.0e-3;

static void copy_tri(const std::vector<double> &x, const std::vector<int> &tri, int t, double X[3][3])
{
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < 3; ++i) X[a][i] = x[3 * tri[3 * t + a] + i];
}

static double frand(unsigned &s) { s = 1664525u * s + 1013904223u; return (s >> 8) / double(1u << 24); }

// bulged radius r(z) = R (1 + b sin(pi (z - zlo)/H)) with a small angular wobble
static void bulge(std::vector<double> &x, int nseg, int nz, double R, double zlo, double H, double b)
{
  for (int k = 0; k <= nz; ++k)
    for (int i = 0; i < nseg; ++i) {
      const int n = node_index(nseg, i, k);
      const double z = x[3*n+2];
      const double th = 2.0 * PI * i / nseg;
      const double r = R * (1.0 + b * std::sin(PI * (z - zlo) / H) * (1.0 + 0.2 * std::cos(3.0 * th)));
      x[3*n] = r * std::cos(th);
      x[3*n+1] = r * std::sin(th);
      x[3*n+2] = zlo + (z - zlo) * 0.8;     // 20 % axial shortening
    }
}

int main()
{
  // ---------------------------------------------------------------- material checks
  CHECK(thickness_valid(TM));
  CHECK(!thickness_valid(0.0));
  CHECK(!thickness_valid(-1e-3));
  CHECK(modulus_valid(EM));
  CHECK(!modulus_valid(0.0));
  CHECK(poisson_valid(0.47));
  CHECK(poisson_valid(-0.99));
  CHECK(!poisson_valid(0.5));
  CHECK(!poisson_valid(-1.0));

  // ---------------------------------------------------------------- CST reference
  const double X[3][3] = {{0.1, 0.2, 0.3}, {0.4, 0.25, 0.35}, {0.2, 0.6, 0.1}};
  CstRef ref;
  CHECK(cst_reference(X, ref));
  double u[3], v[3], a[3];
  sub3(X[1], X[0], u); sub3(X[2], X[0], v); cross3(u, v, a);
  CHECK_REL(ref.area0, 0.5 * norm3(a), 1e-13);
  // partition of unity: sum of gradients is zero
  CHECK_ABS(ref.dN[0][0] + ref.dN[1][0] + ref.dN[2][0], 0.0, 1e-10);
  CHECK_ABS(ref.dN[0][1] + ref.dN[1][1] + ref.dN[2][1], 0.0, 1e-10);
  const double Xdeg[3][3] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  CstRef rdeg;
  CHECK(!cst_reference(Xdeg, rdeg));

  // rigid rotation + translation: zero force, zero energy
  {
    const double c = std::cos(0.7), s = std::sin(0.7);
    double x[3][3], f[3][3] = {{0}};
    for (int n = 0; n < 3; ++n) {
      x[n][0] = c * X[n][0] - s * X[n][1] + 1.0;
      x[n][1] = s * X[n][0] + c * X[n][1] - 2.0;
      x[n][2] = X[n][2] + 0.5;
    }
    CstState st;
    cst_forces(x, ref, EM, NUM, TM, f, &st);
    double fmax = 0.0;
    for (int n = 0; n < 3; ++n) for (int i = 0; i < 3; ++i) fmax = std::max(fmax, std::fabs(f[n][i]));
    CHECK_ABS(fmax, 0.0, 1e-6);
    CHECK_ABS(st.energy, 0.0, 1e-12);
  }

  // forces are minus the energy gradient (central finite differences), sum to zero
  {
    unsigned seed = 12345u;
    double x[3][3];
    for (int n = 0; n < 3; ++n) for (int i = 0; i < 3; ++i) x[n][i] = X[n][i] * (1.0 + 0.1 * (frand(seed) - 0.5)) + 0.02 * frand(seed);
    double f[3][3] = {{0}};
    cst_forces(x, ref, EM, NUM, TM, f);
    const double h = 1e-7;
    for (int n = 0; n < 3; ++n)
      for (int i = 0; i < 3; ++i) {
        double xp[3][3], xm[3][3], g[3][3] = {{0}};
        for (int m = 0; m < 3; ++m) for (int j = 0; j < 3; ++j) { xp[m][j] = x[m][j]; xm[m][j] = x[m][j]; }
        xp[n][i] += h; xm[n][i] -= h;
        CstState sp, sm;
        cst_forces(xp, ref, EM, NUM, TM, g, &sp);
        cst_forces(xm, ref, EM, NUM, TM, g, &sm);
        const double dW = (sp.energy - sm.energy) / (2.0 * h);
        CHECK_REL(f[n][i], -dW, 1e-5);
      }
    for (int i = 0; i < 3; ++i) CHECK_ABS(f[0][i] + f[1][i] + f[2][i], 0.0, 1e-6 * std::fabs(f[0][i]) + 1e-9);
  }

  // uniaxial stretch of a right triangle along x with the lateral Poisson contraction of plane
  // stress: S11 = E (lam^2-1)/2, S22 = 0
  {
    const double Xr[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    CstRef r;
    cst_reference(Xr, r);
    const double lam = 1.01;
    const double E11 = 0.5 * (lam * lam - 1.0), E22 = -NUM * E11;
    const double mu = std::sqrt(1.0 + 2.0 * E22);
    double x[3][3] = {{0, 0, 0}, {lam, 0, 0}, {0, mu, 0}};
    double f[3][3] = {{0}};
    CstState st;
    cst_forces(x, r, EM, NUM, TM, f, &st);
    CHECK_REL(st.S[0], EM * E11, 1e-10);
    CHECK_ABS(st.S[1], 0.0, 1e-6 * EM * E11);
    // nodal x force at node 1 = -A0 t lam S11 dN1/dX = -0.5 t lam S11
    CHECK_REL(f[1][0], -0.5 * TM * lam * EM * E11, 1e-10);
  }

  // wrinkling (tension field): taut unchanged, slack zero, wrinkled uniaxial E e1
  {
    double S11 = 2.0, S22 = 1.0, S12 = 0.3;
    wrinkle_stress(EM, 1e-3, 5e-4, 1e-4, S11, S22, S12);
    CHECK(S11 == 2.0 && S22 == 1.0 && S12 == 0.3);
    S11 = -1.0; S22 = -2.0; S12 = 0.0;
    wrinkle_stress(EM, -1e-3, -2e-3, 0.0, S11, S22, S12);
    CHECK(S11 == 0.0 && S22 == 0.0 && S12 == 0.0);
    // uniaxial strain e1 = 1e-3 along x, lateral e2 = -2e-3 (more than -nu e1): S = E e1 along x
    const double D = plane_stress_modulus(EM, NUM);
    S11 = D * (1e-3 + NUM * -2e-3); S22 = D * (-2e-3 + NUM * 1e-3); S12 = 0.0;
    wrinkle_stress(EM, 1e-3, -2e-3, 0.0, S11, S22, S12);
    CHECK_REL(S11, EM * 1e-3, 1e-12);
    CHECK_ABS(S22, 0.0, 1e-9);
    CHECK_ABS(S12, 0.0, 1e-9);
    // continuity at the uniaxial-stress state e2 = -nu e1: plane stress gives the same S11
    const double e1 = 1e-3, e2 = -NUM * 1e-3;
    double A11 = D * (e1 + NUM * e2), A22 = D * (e2 + NUM * e1) - 1e-9, A12 = 0.0;
    wrinkle_stress(EM, e1, e2 - 1e-12, 0.0, A11, A22, A12);
    CHECK_REL(A11, EM * e1, 1e-6);
  }

  // ---------------------------------------------------------------- follower pressure balance
  const int nseg = 48, nz = 32;
  const double R = 0.15, zlo = -0.3, zhi = 0.3, H = zhi - zlo;     // seed 001: 300 x 600 mm
  std::vector<int> tri;
  std::vector<double> x;
  cylinder_triangles(nseg, nz, tri);
  cylinder_nodes(nseg, nz, R, 0.0, 0.0, zlo, zhi, x);
  const int ntri = static_cast<int>(tri.size()) / 3, nn = nseg * (nz + 1);
  CHECK(ntri == 2 * nseg * nz);
  // outward orientation on the undeformed mesh: area vector . radial > 0
  {
    int bad = 0;
    for (int t = 0; t < ntri; ++t) {
      double T[3][3], av[3];
      copy_tri(x, tri, t, T);
      area_vector(T, av);
      const double cxy[2] = {(T[0][0] + T[1][0] + T[2][0]) / 3, (T[0][1] + T[1][1] + T[2][1]) / 3};
      if (av[0] * cxy[0] + av[1] * cxy[1] <= 0.0) ++bad;
    }
    CHECK(bad == 0);
  }
  bulge(x, nseg, nz, R, zlo, H, 0.12);
  const double sigma3 = 6.0e5;   // seed 001: 600 kPa
  std::vector<double> fn(3 * nn, 0.0);
  double area_sum = 0.0, tri_force_sum = 0.0;
  for (int t = 0; t < ntri; ++t) {
    double T[3][3], f[3][3] = {{0}};
    copy_tri(x, tri, t, T);
    const double A = pressure_forces(T, sigma3, f);
    area_sum += A;
    tri_force_sum += sigma3 * A;
    for (int a2 = 0; a2 < 3; ++a2) for (int i = 0; i < 3; ++i) fn[3 * tri[3 * t + a2] + i] += f[a2][i];
  }
  double node_force_sum = 0.0, net[3] = {0, 0, 0};
  for (int n = 0; n < nn; ++n) {
    node_force_sum += norm3(&fn[3 * n]);
    for (int i = 0; i < 3; ++i) net[i] += fn[3 * n + i];
  }
  // sum of triangle loads = sigma3 x lateral area (exact); nodal sum within 0.5 %
  CHECK_REL(tri_force_sum, sigma3 * area_sum, 1e-12);
  CHECK_REL(node_force_sum, sigma3 * area_sum, 5e-3);
  std::printf("pressure: sum|f_node| / (sigma3 A_lat) = %.6f (deformed membrane, %d triangles)\n",
              node_force_sum / (sigma3 * area_sum), ntri);
  // net force on the open mantle = sigma3 x (vector areas of the two end discs)
  // (closed surface: mantle + discs sum to zero)
  {
    double capnet[3] = {0, 0, 0};
    double cb[3], ct[3];
    ring_centroid(nseg, 0, &x[0], cb);
    ring_centroid(nseg, nz, &x[0], ct);
    for (int i = 0; i < nseg; ++i) {
      double T[3][3], f[3][3] = {{0}};
      for (int j = 0; j < 3; ++j) { T[0][j] = cb[j]; T[1][j] = x[3 * node_index(nseg, i + 1, 0) + j]; T[2][j] = x[3 * node_index(nseg, i, 0) + j]; }
      pressure_forces(T, sigma3, f);
      for (int a2 = 0; a2 < 3; ++a2) for (int j = 0; j < 3; ++j) capnet[j] += f[a2][j];
      double U[3][3], g[3][3] = {{0}};
      for (int j = 0; j < 3; ++j) { U[0][j] = ct[j]; U[1][j] = x[3 * node_index(nseg, i, nz) + j]; U[2][j] = x[3 * node_index(nseg, i + 1, nz) + j]; }
      pressure_forces(U, sigma3, g);
      for (int a2 = 0; a2 < 3; ++a2) for (int j = 0; j < 3; ++j) capnet[j] += g[a2][j];
    }
    const double scale = sigma3 * area_sum;
    for (int j = 0; j < 3; ++j) CHECK_ABS(net[j] + capnet[j], 0.0, 1e-12 * scale);
    // the caps are flat discs at constant z here: the mantle's net force is purely axial-free
    CHECK_ABS(net[2], 0.0, 1e-12 * scale);
  }
  // virtual work of the pressure on the closed surface: sum f.x = -3 p V
  {
    const double O[3] = {0.0, 0.0, 0.0};
    VolumeParts vp = enclosed_volume(nseg, nz, &x[0], tri, O);
    double cb[3], ct[3], work = 0.0;
    for (int n = 0; n < nn; ++n) work += dot3(&fn[3 * n], &x[3 * n]);
    ring_centroid(nseg, 0, &x[0], cb);
    ring_centroid(nseg, nz, &x[0], ct);
    // cap loads: -p a_cap at the centroid of each fan triangle; x . (-p a) = -p z_cap A_cap (flat)
    const double zb = cb[2], zt = ct[2];
    double Ab = 0.0, At = 0.0;
    for (int i = 0; i < nseg; ++i) {
      double T[3][3], av[3];
      for (int j = 0; j < 3; ++j) { T[0][j] = cb[j]; T[1][j] = x[3 * node_index(nseg, i + 1, 0) + j]; T[2][j] = x[3 * node_index(nseg, i, 0) + j]; }
      area_vector(T, av); Ab += -av[2];
      for (int j = 0; j < 3; ++j) { T[0][j] = ct[j]; T[1][j] = x[3 * node_index(nseg, i, nz) + j]; T[2][j] = x[3 * node_index(nseg, i + 1, nz) + j]; }
      area_vector(T, av); At += av[2];
    }
    work += -sigma3 * (zt * At) + sigma3 * (zb * Ab);
    CHECK_REL(work, -3.0 * sigma3 * vp.total, 1e-10);
    // the volume does not depend on the apex O (closed surface)
    const double O2[3] = {0.03, -0.02, 0.11};
    VolumeParts vp2 = enclosed_volume(nseg, nz, &x[0], tri, O2);
    CHECK_REL(vp2.total, vp.total, 1e-12);
  }

  // ---------------------------------------------------------------- volume, Eq. 10-16
  {
    std::vector<double> y;
    cylinder_nodes(nseg, nz, R, 0.0, 0.0, zlo, zhi, y);
    const double O[3] = {0.0, 0.0, 0.0};
    VolumeParts vp = enclosed_volume(nseg, nz, &y[0], tri, O);
    const double prism = 0.5 * nseg * R * R * std::sin(2.0 * PI / nseg) * H;
    CHECK_REL(vp.total, prism, 1e-12);
    CHECK_REL(vp.total, PI * R * R * H, 3e-3);     // polygon vs circle: 1 - sin(2pi/n)n/(2pi)
    // O at mid-height on the axis: the two cones are equal, each A_polygon * H/2 / 3
    CHECK_REL(vp.bottom, prism / 6.0, 1e-12);
    CHECK_REL(vp.top, prism / 6.0, 1e-12);
    // a uniformly scaled cylinder: V scales with r^2
    std::vector<double> z2 = y;
    for (int n = 0; n < nn; ++n) { z2[3*n] *= 1.1; z2[3*n+1] *= 1.1; }
    CHECK_REL(enclosed_volume(nseg, nz, &z2[0], tri, O).total, 1.21 * prism, 1e-12);
  }

  // ---------------------------------------------------------------- closest point and contact
  {
    const double A[3] = {0, 0, 0}, B[3] = {1, 0, 0}, C[3] = {0, 1, 0};   // outward normal +z
    double cp[3], w[3];
    const double p1[3] = {0.2, 0.3, -0.5};
    CHECK(closest_point_triangle(p1, A, B, C, cp, w) == FACE);
    CHECK_ABS(cp[0], 0.2, 1e-14); CHECK_ABS(cp[1], 0.3, 1e-14); CHECK_ABS(cp[2], 0.0, 1e-14);
    CHECK_ABS(w[0] * 0 + w[1] * 1 + w[2] * 0, 0.2, 1e-14);
    const double p2[3] = {-0.5, -0.5, 0.1};
    CHECK(closest_point_triangle(p2, A, B, C, cp, w) == VERTEX);
    CHECK_ABS(w[0], 1.0, 1e-14);
    const double p3[3] = {0.5, -0.3, 0.0};
    CHECK(closest_point_triangle(p3, A, B, C, cp, w) == EDGE);
    CHECK_ABS(cp[0], 0.5, 1e-14); CHECK_ABS(cp[1], 0.0, 1e-14);
    const double p4[3] = {1.0, 1.0, 0.0};
    CHECK(closest_point_triangle(p4, A, B, C, cp, w) == EDGE);
    CHECK_ABS(cp[0], 0.5, 1e-14); CHECK_ABS(cp[1], 0.5, 1e-14);
    // random points: the closest point is no farther than any sampled point of the triangle
    unsigned s = 7u;
    for (int it = 0; it < 200; ++it) {
      const double p[3] = {3 * frand(s) - 1, 3 * frand(s) - 1, 2 * frand(s) - 1};
      closest_point_triangle(p, A, B, C, cp, w);
      double d[3]; sub3(p, cp, d);
      const double dc = norm3(d);
      for (int k = 0; k < 50; ++k) {
        double a1 = frand(s), b1 = frand(s);
        if (a1 + b1 > 1) { a1 = 1 - a1; b1 = 1 - b1; }
        const double q[3] = {a1, b1, 0.0};
        double e[3]; sub3(p, q, e);
        CHECK(dc <= norm3(e) + 1e-12);
      }
    }
    // sphere inside (z < 0) touching: force on the particle towards -z (inwards)
    Contact ct;
    const double pin[3] = {0.2, 0.2, -0.09};
    CHECK(sphere_triangle(pin, 0.1, A, B, C, ct));
    CHECK_REL(ct.overlap, 0.01, 1e-12);
    CHECK_ABS(ct.n[2], -1.0, 1e-14);
    // centre crossed the face plane: pushed back, overlap r + s
    const double pout[3] = {0.2, 0.2, 0.03};
    CHECK(sphere_triangle(pout, 0.1, A, B, C, ct));
    CHECK_REL(ct.overlap, 0.13, 1e-12);
    CHECK_ABS(ct.n[2], -1.0, 1e-14);
    // far inside: no contact
    const double pfar[3] = {0.2, 0.2, -0.2};
    CHECK(!sphere_triangle(pfar, 0.1, A, B, C, ct));
    // outside across an edge: left to the neighbour
    const double pedge[3] = {-0.05, 0.5, 0.02};
    CHECK(!sphere_triangle(pedge, 0.1, A, B, C, ct));
    // normal force: spring + dashpot, never tensile
    CHECK_REL(normal_force(1e4, 0.0, 1.0, 1e-3, 0.0), 10.0, 1e-14);
    CHECK_REL(normal_force(1e4, 0.5, 1.0, 1e-3, 0.01), 10.0 + 2 * 0.5 * 100.0 * 0.01, 1e-14);
    CHECK(normal_force(1e4, 0.5, 1.0, 1e-4, -10.0) == 0.0);
    // local damping opposes the velocity
    CHECK_REL(local_damping(2.0, 1.0, 0.7), 0.6, 1e-14);
    CHECK_REL(local_damping(2.0, -1.0, 0.7), 3.4, 1e-14);
  }

  // ---------------------------------------------------------------- analytic references
  {
    // small-strain limits
    const double p = 1e3;
    const double lam = hoop_stretch_plane_axial(p, R, EM, NUM, TM);
    CHECK_REL(lam - 1.0, p * R * (1 - NUM * NUM) / (EM * TM), 2e-3);
    CHECK_REL(uniaxial_axial_force(1.0001, 2 * PI * R, EM, TM) / (PI * R * R),
              membrane_correction(EM, TM, 1e-4, 2 * R), 2e-4);
  }
  return check_summary("membrane_kernel");
}
