// Flexible membrane element arithmetic (engine-independent kernel, used by fix membrane/flexible).
//
// The membrane is a triangulated cylinder mantle (nseg nodes per ring, nz+1 rings) whose ends
// are closed by the platens. Each triangle is a constant-strain membrane element (CST):
//   deformation gradient  F = sum_a x_a (x) grad0 N_a           (3x2, reference local frame)
//   Green-Lagrange strain  Eg = (F^T F - I)/2                    (2x2)
//   2nd Piola-Kirchhoff    S = D [(1-nu) Eg + nu tr(Eg) I],  D = E/(1-nu^2)   (plane stress,
//                          St. Venant-Kirchhoff: exact under large rotations, linear for small strain)
//   nodal elastic forces   f_a = -A0 t F S grad0 N_a             (= -dW/dx_a, W = A0 t Eg:S/2)
// Follower pressure p (positive = confining, acts against the outward normal):
//   per triangle  F_tri = -p * a,  a = (x2-x1)x(x3-x1)/2 (outward area vector), F_tri/3 per node;
//   sum over the triangles of |F_tri| = p * (current lateral area) exactly.
// Specimen volume (seed 001 Eq. 10-16): the closed surface = membrane triangles + the two platen
// discs bounded by the end rings (fans from the ring centroids = the "cones" of Part I/II);
//   V = sum_tri (x_a - O).((x_b - O) x (x_c - O)) / 6   for any point O (Part III tetrahedra;
//   independent of O for a closed surface; O = a point on the axis).
// Particle contact: closest point of a sphere centre to a triangle (face / edge / vertex region),
// linear spring-dashpot normal force, frictionless.
#pragma once
#include <cmath>
#include <vector>

namespace geomech {
namespace membrane {

// ---------------------------------------------------------------- small vector helpers
inline double dot3(const double *a, const double *b) { return a[0]*b[0] + a[1]*b[1] + a[2]*b[2]; }
inline void sub3(const double *a, const double *b, double *c) { c[0] = a[0]-b[0]; c[1] = a[1]-b[1]; c[2] = a[2]-b[2]; }
inline void cross3(const double *a, const double *b, double *c)
{
  c[0] = a[1]*b[2] - a[2]*b[1];
  c[1] = a[2]*b[0] - a[0]*b[2];
  c[2] = a[0]*b[1] - a[1]*b[0];
}
inline double norm3(const double *a) { return std::sqrt(dot3(a, a)); }

// ---------------------------------------------------------------- material
// Validity of the elastic constants (errors in the fix): t > 0, E > 0, -1 < nu < 0.5
inline bool thickness_valid(double t) { return t > 0.0; }
inline bool modulus_valid(double E) { return E > 0.0; }
inline bool poisson_valid(double nu) { return nu > -1.0 && nu < 0.5; }

// plane-stress modulus D = E/(1-nu^2)
inline double plane_stress_modulus(double E, double nu) { return E / (1.0 - nu * nu); }

// dilatational wave speed of a plane-stress sheet, c = sqrt(D/rho) (critical time step h/c)
inline double sheet_wave_speed(double E, double nu, double rho) { return std::sqrt(plane_stress_modulus(E, nu) / rho); }

// ---------------------------------------------------------------- CST reference data
struct CstRef {
  double area0;      // reference area
  double dN[3][2];   // gradients of the linear shape functions in the reference local frame
};

// Reference data from the reference node positions X[a][3]. Returns false for a degenerate
// (zero-area) triangle.
inline bool cst_reference(const double X[3][3], CstRef &ref)
{
  double e1[3], v2[3], n[3], e2[3];
  sub3(X[1], X[0], e1);
  sub3(X[2], X[0], v2);
  const double l1 = norm3(e1);
  cross3(e1, v2, n);
  const double ln = norm3(n);
  if (!(l1 > 0.0) || !(ln > 0.0)) return false;
  for (int k = 0; k < 3; ++k) { e1[k] /= l1; n[k] /= ln; }
  cross3(n, e1, e2);
  // local 2D coordinates (node 0 at the origin)
  const double x1 = 0.0, y1 = 0.0;
  const double x2 = l1, y2 = 0.0;
  const double x3 = dot3(v2, e1), y3 = dot3(v2, e2);
  const double twoA = (x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1);
  ref.area0 = 0.5 * twoA;
  ref.dN[0][0] = (y2 - y3) / twoA;  ref.dN[0][1] = (x3 - x2) / twoA;
  ref.dN[1][0] = (y3 - y1) / twoA;  ref.dN[1][1] = (x1 - x3) / twoA;
  ref.dN[2][0] = (y1 - y2) / twoA;  ref.dN[2][1] = (x2 - x1) / twoA;
  return true;
}

// Element state: Green strain and PK2 stress (components 11, 22, 12 in the reference frame)
struct CstState {
  double Eg[3];
  double S[3];
  double energy;     // stored elastic energy A0 t Eg:S / 2
};

// Wrinkling (tension field, mixed stress-strain criterion): a membrane without bending stiffness
// cannot carry compression (it wrinkles). With the principal stresses s1 >= s2 of S and the
// principal Green strains e1 >= e2 (direction m1) of Eg:
//   taut      s2 >= 0 : S unchanged
//   slack     e1 <= 0 : S = 0
//   wrinkled  otherwise: uniaxial tension S = E e1 m1 m1 (the wrinkles take the lateral
//             contraction freely; continuous with plane stress at s2 = 0, where e2 = -nu e1).
// Without it a compressed CST mesh has a negative geometric stiffness at the element scale and
// folds (zig-zag) without bound under large axial shortening.
inline void wrinkle_stress(double E, double E11, double E22, double E12,
                           double &S11, double &S22, double &S12)
{
  const double ms = 0.5 * (S11 + S22), ds = 0.5 * (S11 - S22);
  const double s2 = ms - std::sqrt(ds * ds + S12 * S12);
  if (s2 >= 0.0) return;                               // taut
  const double me = 0.5 * (E11 + E22), de = 0.5 * (E11 - E22);
  const double re = std::sqrt(de * de + E12 * E12);
  const double e1 = me + re;
  if (e1 <= 0.0) { S11 = S22 = S12 = 0.0; return; }    // slack
  double nx, ny;                                       // principal strain direction m1
  if (de >= 0.0) { nx = e1 - E22; ny = E12; } else { nx = E12; ny = e1 - E11; }
  const double ln = std::sqrt(nx * nx + ny * ny);
  if (!(ln > 0.0)) { nx = 1.0; ny = 0.0; } else { nx /= ln; ny /= ln; }
  const double s = E * e1;
  S11 = s * nx * nx; S22 = s * ny * ny; S12 = s * nx * ny;
}

// Elastic nodal forces f[a][3] (added to f) of one CST element at current positions x[a][3].
// wrinkling: tension-field stress (see wrinkle_stress).
inline void cst_forces(const double x[3][3], const CstRef &ref, double E, double nu, double t,
                       double f[3][3], CstState *state = 0, bool wrinkling = false)
{
  // F (3x2): column j = sum_a x_a dN_a[j]
  double F[3][2] = {{0., 0.}, {0., 0.}, {0., 0.}};
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < 3; ++i) {
      F[i][0] += x[a][i] * ref.dN[a][0];
      F[i][1] += x[a][i] * ref.dN[a][1];
    }
  const double C11 = F[0][0]*F[0][0] + F[1][0]*F[1][0] + F[2][0]*F[2][0];
  const double C22 = F[0][1]*F[0][1] + F[1][1]*F[1][1] + F[2][1]*F[2][1];
  const double C12 = F[0][0]*F[0][1] + F[1][0]*F[1][1] + F[2][0]*F[2][1];
  const double E11 = 0.5 * (C11 - 1.0), E22 = 0.5 * (C22 - 1.0), E12 = 0.5 * C12;
  const double D = plane_stress_modulus(E, nu);
  double S11 = D * (E11 + nu * E22);
  double S22 = D * (E22 + nu * E11);
  double S12 = D * (1.0 - nu) * E12;
  if (wrinkling) wrinkle_stress(E, E11, E22, E12, S11, S22, S12);
  // P = F S (3x2); f_a = -A0 t P dN_a
  const double vol = ref.area0 * t;
  for (int i = 0; i < 3; ++i) {
    const double P0 = F[i][0] * S11 + F[i][1] * S12;
    const double P1 = F[i][0] * S12 + F[i][1] * S22;
    for (int a = 0; a < 3; ++a) f[a][i] -= vol * (P0 * ref.dN[a][0] + P1 * ref.dN[a][1]);
  }
  if (state) {
    state->Eg[0] = E11; state->Eg[1] = E22; state->Eg[2] = E12;
    state->S[0] = S11; state->S[1] = S22; state->S[2] = S12;
    state->energy = 0.5 * vol * (E11 * S11 + E22 * S22 + 2.0 * E12 * S12);
  }
}

// ---------------------------------------------------------------- follower pressure
// Outward area vector a = (x1-x0)x(x2-x0)/2 of a triangle (node order gives the outward side).
inline void area_vector(const double x[3][3], double a[3])
{
  double u[3], v[3];
  sub3(x[1], x[0], u);
  sub3(x[2], x[0], v);
  cross3(u, v, a);
  a[0] *= 0.5; a[1] *= 0.5; a[2] *= 0.5;
}

// Pressure p (positive pushes against the outward normal) on one triangle: adds -p a/3 to each
// node, returns the current area |a|.
inline double pressure_forces(const double x[3][3], double p, double f[3][3])
{
  double a[3];
  area_vector(x, a);
  const double third = 1.0 / 3.0;
  for (int n = 0; n < 3; ++n)
    for (int i = 0; i < 3; ++i) f[n][i] -= p * a[i] * third;
  return norm3(a);
}

// ---------------------------------------------------------------- volume
// signed volume of the tetrahedron (O, a, b, c): positive when (a, b, c) is seen
// counter-clockwise from outside (outward normal)
inline double tet_volume(const double *O, const double *a, const double *b, const double *c)
{
  double u[3], v[3], w[3], uv[3];
  sub3(a, O, u); sub3(b, O, v); sub3(c, O, w);
  cross3(u, v, uv);
  return dot3(uv, w) / 6.0;
}

// ---------------------------------------------------------------- cylinder mesh topology
// Node index of segment i (0..nseg-1, wraps) on ring k (0 = bottom .. nz = top).
inline int node_index(int nseg, int i, int k) { return k * nseg + ((i % nseg) + nseg) % nseg; }

// Triangles of the mantle, outward-oriented (normal away from the axis for a right-handed
// angle), one diagonal direction everywhere: every node then has 3 triangles on each side
// (6 in all), so the lumped pressure loads of a uniformly inflated mantle are uniform (an
// alternating diagonal gives nodes of 4 and 8 triangles, and a polygonal, non-circular
// equilibrium under uniform pressure).
// tri: 3 node indices per triangle, 2*nseg*nz triangles.
inline void cylinder_triangles(int nseg, int nz, std::vector<int> &tri)
{
  tri.clear();
  tri.reserve(6 * nseg * nz);
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nseg; ++i) {
      const int p00 = node_index(nseg, i, k), p10 = node_index(nseg, i + 1, k);
      const int p01 = node_index(nseg, i, k + 1), p11 = node_index(nseg, i + 1, k + 1);
      tri.push_back(p00); tri.push_back(p10); tri.push_back(p11);
      tri.push_back(p00); tri.push_back(p11); tri.push_back(p01);
    }
}

// Reference node positions of a cylinder of radius R about (cx, cy), rings equally spaced
// between zlo and zhi. x: 3 doubles per node.
inline void cylinder_nodes(int nseg, int nz, double R, double cx, double cy, double zlo, double zhi,
                           std::vector<double> &x)
{
  const double two_pi = 2.0 * std::acos(-1.0);
  x.assign(3 * nseg * (nz + 1), 0.0);
  for (int k = 0; k <= nz; ++k)
    for (int i = 0; i < nseg; ++i) {
      const double th = two_pi * i / nseg;
      const int n = node_index(nseg, i, k);
      x[3*n] = cx + R * std::cos(th);
      x[3*n+1] = cy + R * std::sin(th);
      x[3*n+2] = zlo + (zhi - zlo) * k / nz;
    }
}

// Centroid of the ring k.
inline void ring_centroid(int nseg, int k, const double *x, double c[3])
{
  c[0] = c[1] = c[2] = 0.0;
  for (int i = 0; i < nseg; ++i) {
    const double *p = x + 3 * node_index(nseg, i, k);
    c[0] += p[0]; c[1] += p[1]; c[2] += p[2];
  }
  c[0] /= nseg; c[1] /= nseg; c[2] /= nseg;
}

// Volume enclosed by the mantle triangles and the two end discs (fans from the ring centroids),
// tetrahedra from the point O (seed 001 Eq. 10-16). Also returns the cap ("cone") parts.
struct VolumeParts { double mantle, bottom, top, total; };

inline VolumeParts enclosed_volume(int nseg, int nz, const double *x, const std::vector<int> &tri,
                                   const double *O)
{
  VolumeParts v = {0., 0., 0., 0.};
  const int ntri = static_cast<int>(tri.size()) / 3;
  for (int t = 0; t < ntri; ++t)
    v.mantle += tet_volume(O, x + 3 * tri[3*t], x + 3 * tri[3*t+1], x + 3 * tri[3*t+2]);
  double cb[3], ct[3];
  ring_centroid(nseg, 0, x, cb);
  ring_centroid(nseg, nz, x, ct);
  for (int i = 0; i < nseg; ++i) {
    // bottom disc: outward normal -z -> (c, n_{i+1}, n_i); top: +z -> (c, n_i, n_{i+1})
    v.bottom += tet_volume(O, cb, x + 3 * node_index(nseg, i + 1, 0), x + 3 * node_index(nseg, i, 0));
    v.top += tet_volume(O, ct, x + 3 * node_index(nseg, i, nz), x + 3 * node_index(nseg, i + 1, nz));
  }
  v.total = v.mantle + v.bottom + v.top;
  return v;
}

// ---------------------------------------------------------------- closest point / contact
enum Region { FACE = 0, EDGE = 1, VERTEX = 2 };

// Closest point cp on triangle (a, b, c) to p, with barycentric weights w (cp = w0 a + w1 b + w2 c)
// and the Voronoi region it lies in.
inline int closest_point_triangle(const double *p, const double *a, const double *b, const double *c,
                                  double cp[3], double w[3])
{
  double ab[3], ac[3], ap[3], bp[3], cpv[3];
  sub3(b, a, ab); sub3(c, a, ac); sub3(p, a, ap);
  const double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
  int region;
  if (d1 <= 0.0 && d2 <= 0.0) { w[0] = 1.0; w[1] = 0.0; w[2] = 0.0; region = VERTEX; }
  else {
    sub3(p, b, bp);
    const double d3 = dot3(ab, bp), d4 = dot3(ac, bp);
    sub3(p, c, cpv);
    const double d5 = dot3(ab, cpv), d6 = dot3(ac, cpv);
    const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (d3 >= 0.0 && d4 <= d3) { w[0] = 0.0; w[1] = 1.0; w[2] = 0.0; region = VERTEX; }
    else if (d6 >= 0.0 && d5 <= d6) { w[0] = 0.0; w[1] = 0.0; w[2] = 1.0; region = VERTEX; }
    else if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
      const double s = d1 / (d1 - d3);
      w[0] = 1.0 - s; w[1] = s; w[2] = 0.0; region = EDGE;
    } else if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
      const double s = d2 / (d2 - d6);
      w[0] = 1.0 - s; w[1] = 0.0; w[2] = s; region = EDGE;
    } else if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
      const double s = (d4 - d3) / ((d4 - d3) + (d5 - d6));
      w[0] = 0.0; w[1] = 1.0 - s; w[2] = s; region = EDGE;
    } else {
      const double den = 1.0 / (va + vb + vc);
      w[1] = vb * den; w[2] = vc * den; w[0] = 1.0 - w[1] - w[2]; region = FACE;
    }
  }
  for (int i = 0; i < 3; ++i) cp[i] = w[0] * a[i] + w[1] * b[i] + w[2] * c[i];
  return region;
}

// Sphere (centre p, radius r) against one outward-oriented membrane triangle.
// Returns the overlap (> 0: contact) and the unit normal n pointing from the membrane to the
// particle (the direction of the force on the particle, i.e. inwards).
// A centre inside (behind the outward normal): overlap = r - distance. A centre that crossed the
// face plane (outside) within the face region: overlap = r + distance, normal = -outward normal
// (pushed back in); outside in an edge/vertex region: no contact from this triangle (its
// neighbour holds the face).
struct Contact { double overlap; double n[3]; double cp[3]; double w[3]; int region; };

inline bool sphere_triangle(const double *p, double r, const double *a, const double *b, const double *c,
                            Contact &ct)
{
  ct.region = closest_point_triangle(p, a, b, c, ct.cp, ct.w);
  double d[3], u[3], v[3], nout[3];
  sub3(p, ct.cp, d);
  const double dist = norm3(d);
  sub3(b, a, u); sub3(c, a, v); cross3(u, v, nout);
  const double ln = norm3(nout);
  if (!(ln > 0.0)) return false;
  for (int i = 0; i < 3; ++i) nout[i] /= ln;
  const double s = dot3(d, nout);
  if (s <= 0.0) {                         // inside
    if (dist >= r) return false;
    ct.overlap = r - dist;
    if (dist > 0.0) for (int i = 0; i < 3; ++i) ct.n[i] = d[i] / dist;
    else for (int i = 0; i < 3; ++i) ct.n[i] = -nout[i];
    return true;
  }
  if (ct.region != FACE || s >= r) return false;  // outside the plane
  ct.overlap = r + s;
  for (int i = 0; i < 3; ++i) ct.n[i] = -nout[i];
  return true;
}

// Default particle-membrane contact stiffness: through-thickness compression of a membrane patch
// of the particle's size, kn = E (pi r^2 / pi) / t = E r^2 / t (a softer membrane or a thicker one
// gives more membrane penetration; kn scales with the particle so that the overlap relative to r
// under a given confining stress does not depend on the particle size).
inline double contact_stiffness_default(double E, double t, double r) { return E * r * r / t; }

// Linear spring-dashpot normal force magnitude (>= 0, no tension) for overlap delta and the
// normal approach speed vn_in (>0 approaching): F = kn delta + cn vn_in, cn = 2 zeta sqrt(kn m)
inline double normal_force(double kn, double zeta, double m_eff, double delta, double vn_in)
{
  const double cn = 2.0 * zeta * std::sqrt(kn * m_eff);
  const double fn = kn * delta + cn * vn_in;
  return fn > 0.0 ? fn : 0.0;
}

// Cundall local (non-viscous) damping of one force component: f - alpha |f| sign(v)
inline double local_damping(double f, double v, double alpha)
{
  if (v > 0.0) return f - alpha * std::fabs(f);
  if (v < 0.0) return f + alpha * std::fabs(f);
  return f;
}

// ---------------------------------------------------------------- analytic references
// Thin cylinder, St. Venant-Kirchhoff CST membrane, follower pressure p from inside (p_in > 0),
// axial stretch 1 (ends held at fixed height, free radially): equilibrium p r = t lam S_theta with
// r = lam R gives the exact hoop stretch lam = sqrt(1 + 2 p_in R / (t D)); the small-strain limit
// is the hoop strain p R (1 - nu^2) / (E t). For the regular n-gon of circumradius r (the mesh)
// the chord tension is p times the apothem, T = p r cos(pi/n): pass n (0 = smooth cylinder).
inline double hoop_stretch_plane_axial(double p_in, double R, double E, double nu, double t, int n = 0)
{
  const double c = n > 0 ? std::cos(std::acos(-1.0) / n) : 1.0;
  return std::sqrt(1.0 + 2.0 * p_in * R * c / (t * plane_stress_modulus(E, nu)));
}

// Axial force of an open cylinder (free radially, no pressure) stretched axially by lam:
// uniaxial plane stress S_z = E (lam^2-1)/2, nominal stress lam S_z on the reference section
// perimeter * t. perimeter: that of the mesh (regular n-gon 2 n R sin(pi/n)).
inline double uniaxial_axial_force(double lam, double perimeter, double E, double t)
{
  return perimeter * t * lam * E * 0.5 * (lam * lam - 1.0);
}

// Membrane correction of the triaxial test (Henkel & Gilbert compression shell, lab practice):
// delta sigma_1 = 4 Em tm eps1 / D
inline double membrane_correction(double Em, double tm, double eps1, double D) { return 4.0 * Em * tm * eps1 / D; }

}  // namespace membrane
}  // namespace geomech

namespace geomech {
namespace membrane {

// Intersection of the horizontal ray from (cx, cy, z) in the unit direction (dx, dy, 0) with
// the triangle (a, b, c); returns the ray parameter s >= 0 (distance from the axis) or -1 when
// the ray misses. Used to tell whether a particle centre lies inside the membrane.
inline double radial_ray_hit(double cx, double cy, double z, double dx, double dy,
                             const double *a, const double *b, const double *c)
{
  const double o[3] = {cx, cy, z}, d[3] = {dx, dy, 0.0};
  double e1[3], e2[3], pv[3], tv[3], qv[3];
  sub3(b, a, e1); sub3(c, a, e2);
  cross3(d, e2, pv);
  const double det = dot3(e1, pv);
  const double scale = dot3(e1, e1) + dot3(e2, e2);
  if (std::fabs(det) <= 1e-14 * scale) return -1.0;   // ray parallel to the plane
  const double inv = 1.0 / det;
  sub3(o, a, tv);
  const double u = dot3(tv, pv) * inv;
  if (u < 0.0 || u > 1.0) return -1.0;
  cross3(tv, e1, qv);
  const double v = dot3(d, qv) * inv;
  if (v < 0.0 || u + v > 1.0) return -1.0;
  const double s = dot3(e2, qv) * inv;
  return s >= 0.0 ? s : -1.0;
}

}  // namespace membrane
}  // namespace geomech
