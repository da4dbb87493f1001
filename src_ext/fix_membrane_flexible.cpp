/* ----------------------------------------------------------------------
   geomech src_ext for LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)

   fix membrane/flexible -- flexible membrane boundary of a cylindrical triaxial specimen.

   Representation (why): the membrane is a triangle mesh whose nodes this fix owns, replicated
   on every MPI process (a membrane has O(10^3) nodes, the specimen O(10^4..10^5) particles).
   Particles touch the triangles themselves (closest point sphere-triangle), not node spheres,
   so no particle can slip through the mesh whatever the element size relative to the
   particles: the resolution is chosen for the membrane's deformation (seed 001 uses coarse
   FLAC3D shell elements), not for leak-tightness. Each process computes the contacts of its own
   particles; the nodal contact forces are summed (reduce + broadcast, so that every copy of the
   membrane stays bit-identical), then every process integrates the same nodes. Restart holds
   the node state; migration of particles between processes does not concern the membrane.

   Per step:
     initial_integrate  velocity Verlet half kick + drift of the free node DOFs
     post_force         end rings follow the platens; (theta, z) bins of the triangles;
                        particle-triangle contacts (forces on the particles and the nodes);
                        CST elastic forces, follower pressure, local damping; outputs
     final_integrate    second half kick
------------------------------------------------------------------------- */

#include "fix_membrane_flexible.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_mesh_surface.h"
#include "group.h"
#include "force.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "tri_mesh.h"
#include "update.h"
#include "variable.h"

#include "membrane_kernel.h"
#include "ext_parse.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <cstring>
#include <sstream>

using namespace LAMMPS_NS;
using namespace FixConst;
namespace mk = geomech::membrane;

namespace {
// seed 001 Table 1 (rubber membrane of the large triaxial cell)
const double DEFAULT_YOUNG = 7.86e6;          // Pa
const double DEFAULT_POISSON = 0.47;
const double DEFAULT_THICKNESS = 5.0e-3;      // m
// latex / natural-rubber membrane, about the density of water (kg/m^3)
const double DEFAULT_DENSITY = 1000.0;
// Cundall's local damping fraction; 0.7 is PFC's default for balls (FLAC3D uses 0.8)
const double DEFAULT_LOCAL_DAMPING = 0.7;
// particle-membrane contact: viscous damping ratio of the normal dashpot
const double DEFAULT_CONTACT_DAMPING_RATIO = 0.3;
// default segments per ring: chord sag R(1 - cos(pi/48)) = 0.2 % of R (as tools/meshgen.py)
const int DEFAULT_NSEG = 48;
// explicit stability: warn when dt exceeds this fraction of the critical steps
const double STABILITY_SAFETY = 0.5;
// relative tolerance for "the platen meshes are flat and horizontal"
const double PLATEN_FLAT_TOL = 1.0e-9;
// restart layout version
const double RESTART_VERSION = 1.0;
const double TWO_PI = 6.283185307179586476925286766559;
const int MAX_CONTACTS_PER_PARTICLE = 64;
// candidate pruning in contacts(): a triangle is skipped only when it cannot touch the sphere
// (its bounding box, widened by the radius, misses the centre) or cannot meet the radial ray
// (the centre's height or angle lies outside the triangle's ranges); the margins keep the
// pruning conservative against rounding (relative to the radius / one radian)
const double PRUNE_BOX_MARGIN = 1.0e-9;
const double PRUNE_ANGLE_MARGIN = 1.0e-9;
// inside test: the radial ray meets two (or more) triangles at the same point when it passes
// through a shared edge or node; hits closer than this (relative to the radius) are one crossing
const double RAY_HIT_MERGE_TOL = 1.0e-9;
const int MAX_RAY_HITS = 64;
}

/* ---------------------------------------------------------------------- */

FixMembraneFlexible::FixMembraneFlexible(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg),
  E_(DEFAULT_YOUNG), nu_(DEFAULT_POISSON), t_(DEFAULT_THICKNESS), rho_(DEFAULT_DENSITY),
  R0_(-1.0), cx_(0.0), cy_(0.0), nseg_(DEFAULT_NSEG), nz_(0), nseg_given_(false), nz_given_(false),
  kn_(-1.0), kn_from_radius_(false), zeta_(DEFAULT_CONTACT_DAMPING_RATIO), alpha_(DEFAULT_LOCAL_DAMPING),
  ends_(ENDS_FIXED), wrinkling_(true), have_platens_(false), zlo_cmd_(0.0), zhi_cmd_(0.0),
  have_zlo_(false), have_zhi_(false), p_const_(0.0), p_ivar_(-1), have_pressure_(false),
  vtk_every_(0), nn_(0), ntri_(0), V0_(0.0), V0_set_(false), restarted_(false),
  checked_closed_(false), nbt_(1), nbz_(1), bz_lo_(0.0), bz_h_(1.0), stamp_now_(0), r_inner_(0.0)
{
  for (int i = 0; i < N_OUT; ++i) out_[i] = 0.0;
  for (int k = 0; k < 2; ++k) { ring_z0_[k] = platen_z0_[k] = platen_z_[k] = platen_zprev_[k] = 0.0; }

  bool have_radius = false;
  int iarg = 3;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "radius") == 0) { R0_ = parse_double(kw, iarg, narg, arg); have_radius = true; iarg += 2; }
    else if (strcmp(kw, "center") == 0) {
      if (iarg + 3 > narg) die(kw, "expecting 'center cx cy'");
      cx_ = parse_double(kw, iarg, narg, arg);
      cy_ = parse_double(kw, iarg + 1, narg, arg);
      iarg += 3;
    }
    else if (strcmp(kw, "nseg") == 0) { nseg_ = parse_int(kw, iarg, narg, arg); nseg_given_ = true; iarg += 2; }
    else if (strcmp(kw, "nz") == 0) { nz_ = parse_int(kw, iarg, narg, arg); nz_given_ = true; if (nz_ < 1) die(kw, "needs at least 1 element row"); iarg += 2; }
    else if (strcmp(kw, "young") == 0) { E_ = parse_double(kw, iarg, narg, arg); iarg += 2; }
    else if (strcmp(kw, "poisson") == 0) { nu_ = parse_double(kw, iarg, narg, arg); iarg += 2; }
    else if (strcmp(kw, "thickness") == 0) { t_ = parse_double(kw, iarg, narg, arg); iarg += 2; }
    else if (strcmp(kw, "density") == 0) { rho_ = parse_double(kw, iarg, narg, arg); iarg += 2; }
    else if (strcmp(kw, "kn") == 0) {
      kn_ = parse_double(kw, iarg, narg, arg);
      // a negative kn would otherwise mean "not given" (the default kn = E r^2 / t)
      if (!(kn_ > 0.0)) die(kw, std::string("must be > 0, got '") + arg[iarg + 1] + "'");
      iarg += 2;
    }
    else if (strcmp(kw, "contact_damping") == 0) { zeta_ = parse_double(kw, iarg, narg, arg); iarg += 2; }
    else if (strcmp(kw, "damping") == 0) { alpha_ = parse_double(kw, iarg, narg, arg); iarg += 2; }
    else if (strcmp(kw, "zlo") == 0) { zlo_cmd_ = parse_double(kw, iarg, narg, arg); have_zlo_ = true; iarg += 2; }
    else if (strcmp(kw, "zhi") == 0) { zhi_cmd_ = parse_double(kw, iarg, narg, arg); have_zhi_ = true; iarg += 2; }
    else if (strcmp(kw, "platens") == 0) {
      if (iarg + 3 > narg) die(kw, "expecting 'platens <bottom mesh fix-ID> <top mesh fix-ID>'");
      platen_id_[0] = arg[iarg + 1];
      platen_id_[1] = arg[iarg + 2];
      have_platens_ = true;
      iarg += 3;
    }
    else if (strcmp(kw, "ends") == 0) {
      if (iarg + 2 > narg) die(kw, "expecting 'fixed' or 'free'");
      if (strcmp(arg[iarg + 1], "fixed") == 0) ends_ = ENDS_FIXED;
      else if (strcmp(arg[iarg + 1], "free") == 0) ends_ = ENDS_FREE;
      else die(kw, std::string("expecting 'fixed' or 'free', got '") + arg[iarg + 1] + "'");
      iarg += 2;
    }
    else if (strcmp(kw, "pressure") == 0) {
      if (iarg + 2 > narg) die(kw, "expecting a value or v_name");
      if (strncmp(arg[iarg + 1], "v_", 2) == 0) {
        p_var_ = arg[iarg + 1] + 2;
        if (p_var_.empty()) die(kw, "expecting a variable name after v_");
      } else {
        // any sign: a negative pressure pushes outward (an internal pressure, tests/test_membrane.py)
        p_const_ = parse_double(kw, iarg, narg, arg);
      }
      have_pressure_ = true;
      iarg += 2;
    }
    else if (strcmp(kw, "wrinkling") == 0) {
      if (iarg + 2 > narg) die(kw, "expecting 'yes' or 'no'");
      if (strcmp(arg[iarg + 1], "yes") == 0) wrinkling_ = true;
      else if (strcmp(arg[iarg + 1], "no") == 0) wrinkling_ = false;
      else die(kw, std::string("expecting 'yes' or 'no', got '") + arg[iarg + 1] + "'");
      iarg += 2;
    }
    else if (strcmp(kw, "vtk") == 0) {
      if (iarg + 3 > narg) die(kw, "expecting 'vtk N prefix'");
      vtk_every_ = parse_int(kw, iarg, narg, arg);
      if (vtk_every_ <= 0) die(kw, "N must be > 0");
      vtk_prefix_ = arg[iarg + 2];
      iarg += 3;
    }
    else die(kw, "unknown keyword");
  }

  // ---- validation
  if (!have_radius) die("radius", "the membrane radius is required ('radius R')");
  if (!(R0_ > 0.0)) die("radius", "must be > 0");
  if (!mk::modulus_valid(E_)) die("young", "Young's modulus must be > 0");
  if (!mk::poisson_valid(nu_)) die("poisson", "Poisson's ratio must lie in (-1, 0.5)");
  if (!mk::thickness_valid(t_)) die("thickness", "the thickness must be > 0");
  if (!(rho_ > 0.0)) die("density", "must be > 0");
  if (kn_ >= 0.0 && !(kn_ > 0.0)) die("kn", "must be > 0");
  if (zeta_ < 0.0) die("contact_damping", "must be >= 0");
  if (alpha_ < 0.0 || alpha_ >= 1.0) die("damping", "the local damping fraction must lie in [0, 1)");
  if (nseg_ < 3) die("nseg", "a membrane closed around the specimen needs at least 3 segments per ring");
  if (have_pressure_ && !have_platens_)
    die("pressure", "a confining pressure needs the membrane ends attached to platens ('platens <bottom> <top>'); "
        "an unattached membrane under pressure has no axial support");
  if (have_platens_ && (have_zlo_ || have_zhi_))
    die("platens", "give either 'platens' or 'zlo'/'zhi', not both (the ends follow the platens)");
  if (!have_platens_ && !(have_zlo_ && have_zhi_))
    die("platens", "the membrane ends need 'platens <bottom> <top>' or both 'zlo' and 'zhi'");
  kn_from_radius_ = kn_ < 0.0;   // default: kn = E r^2 / t per contact (see contacts())

  // ---- end heights
  double zlo = zlo_cmd_, zhi = zhi_cmd_;
  if (have_platens_) {
    read_platens(platen_z0_);
    zlo = platen_z0_[0];
    zhi = platen_z0_[1];
    if (platen_id_[0] == platen_id_[1]) die("platens", "bottom and top platens must be two different meshes");
  }
  if (!(zhi > zlo)) die(have_platens_ ? "platens" : "zhi", "the top end must lie above the bottom end");
  ring_z0_[0] = zlo;
  ring_z0_[1] = zhi;
  for (int k = 0; k < 2; ++k) platen_z_[k] = platen_zprev_[k] = platen_z0_[k];
  if (nz_ == 0) {   // square-ish elements by default
    const double h = TWO_PI * R0_ / nseg_;
    nz_ = static_cast<int>((zhi - zlo) / h + 0.5);
    if (nz_ < 1) nz_ = 1;
  }
  if (nz_ < 1) die("nz", "needs at least 1 element row");

  build_reference();

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = N_OUT;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  restart_global = 1;
  if (vtk_every_ > 0) nevery = vtk_every_;
}

FixMembraneFlexible::~FixMembraneFlexible() {}

int FixMembraneFlexible::setmask()
{
  int mask = 0;
  mask |= INITIAL_INTEGRATE;
  mask |= POST_FORCE;
  mask |= FINAL_INTEGRATE;
  if (vtk_every_ > 0) mask |= END_OF_STEP;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixMembraneFlexible::die(const char *kw, const std::string &msg)
{
  std::string s = std::string("fix membrane/flexible (") + kw + "): " + msg;
  error->all(FLERR, s.c_str());
}

double FixMembraneFlexible::parse_double(const char *kw, int iarg, int narg, char **arg)
{
  if (iarg + 2 > narg) die(kw, "expecting a value");
  double v = 0.0;
  if (!geomech::parse::to_double(arg[iarg + 1], v))
    die(kw, std::string("expects a finite number, got '") + arg[iarg + 1] + "'");
  return v;
}

int FixMembraneFlexible::parse_int(const char *kw, int iarg, int narg, char **arg)
{
  if (iarg + 2 > narg) die(kw, "expecting an integer");
  int v = 0;
  if (!geomech::parse::to_int(arg[iarg + 1], v))
    die(kw, std::string("expects an integer, got '") + arg[iarg + 1] + "'");
  return v;
}

FixMeshSurface *FixMembraneFlexible::platen_fix(int which)
{
  Fix *f = modify->find_fix_id(platen_id_[which].c_str());
  if (!f) die("platens", "no fix with ID '" + platen_id_[which] + "' (define the fix mesh/surface first)");
  FixMeshSurface *fm = dynamic_cast<FixMeshSurface *>(f);
  if (!fm) die("platens", "fix '" + platen_id_[which] + "' is not a fix mesh/surface");
  return fm;
}

/* ----------------------------------------------------------------------
   current z of both platens: mean z of their (owned) mesh nodes, over all processes.
   The platens must be horizontal: the spread of the node z is checked.
------------------------------------------------------------------------- */

void FixMembraneFlexible::read_platens(double *z)
{
  double sum[6] = {0., 0., 0., 0., 0., 0.};   // per platen: sum z, count, spread
  double zmin[2] = {1e300, 1e300}, zmax[2] = {-1e300, -1e300};
  for (int k = 0; k < 2; ++k) {
    TriMesh *mesh = platen_fix(k)->triMesh();
    const int nlocal = mesh->sizeLocal();
    const int nnodes = mesh->numNodes();
    double node[3];
    for (int i = 0; i < nlocal; ++i)
      for (int j = 0; j < nnodes; ++j) {
        mesh->node(i, j, node);
        sum[2*k] += node[2];
        sum[2*k+1] += 1.0;
        if (node[2] < zmin[k]) zmin[k] = node[2];
        if (node[2] > zmax[k]) zmax[k] = node[2];
      }
  }
  double all[4];
  MPI_Allreduce(sum, all, 4, MPI_DOUBLE, MPI_SUM, world);
  double mm[4] = {-zmin[0], -zmin[1], zmax[0], zmax[1]}, mmall[4];
  MPI_Allreduce(mm, mmall, 4, MPI_DOUBLE, MPI_MAX, world);
  for (int k = 0; k < 2; ++k) {
    if (!(all[2*k+1] > 0.0)) die("platens", "mesh '" + platen_id_[k] + "' has no elements");
    z[k] = all[2*k] / all[2*k+1];
    const double spread = mmall[2+k] + mmall[k];
    if (spread > PLATEN_FLAT_TOL * (R0_ + std::fabs(z[k])))
      die("platens", "mesh '" + platen_id_[k] + "' is not a horizontal plane (the membrane ends follow its z)");
  }
}

/* ----------------------------------------------------------------------
   reference mesh: nodes, triangles, CST data, lumped masses, constraints
------------------------------------------------------------------------- */

void FixMembraneFlexible::build_reference()
{
  mk::cylinder_nodes(nseg_, nz_, R0_, cx_, cy_, ring_z0_[0], ring_z0_[1], X0_);
  mk::cylinder_triangles(nseg_, nz_, tri_);
  nn_ = nseg_ * (nz_ + 1);
  ntri_ = static_cast<int>(tri_.size()) / 3;
  x_ = X0_;
  v_.assign(3 * nn_, 0.0);
  f_.assign(3 * nn_, 0.0);
  fc_.assign(3 * nn_ + 3, 0.0);
  reference_data();
  fixed_xy_.assign(nn_, 0);
  fixed_z_.assign(nn_, 0);
  for (int i = 0; i < nseg_; ++i) {
    const int nb = mk::node_index(nseg_, i, 0), nt = mk::node_index(nseg_, i, nz_);
    fixed_z_[nb] = fixed_z_[nt] = 1;
    if (ends_ == ENDS_FIXED) fixed_xy_[nb] = fixed_xy_[nt] = 1;
  }
  stamp_.assign(ntri_, 0);
}

// CST gradients, reference areas and lumped masses from X0_
void FixMembraneFlexible::reference_data()
{
  m_.assign(nn_, 0.0);
  ref_area0_.assign(ntri_, 0.0);
  ref_dN_.assign(6 * ntri_, 0.0);
  for (int t = 0; t < ntri_; ++t) {
    double X[3][3];
    for (int a = 0; a < 3; ++a)
      for (int i = 0; i < 3; ++i) X[a][i] = X0_[3 * tri_[3*t+a] + i];
    mk::CstRef ref;
    if (!mk::cst_reference(X, ref)) die("nseg", "degenerate membrane triangle");
    ref_area0_[t] = ref.area0;
    for (int a = 0; a < 3; ++a) { ref_dN_[6*t+2*a] = ref.dN[a][0]; ref_dN_[6*t+2*a+1] = ref.dN[a][1]; }
    const double mt = rho_ * t_ * ref.area0 / 3.0;
    for (int a = 0; a < 3; ++a) m_[tri_[3*t+a]] += mt;
  }
}

/* ---------------------------------------------------------------------- */

void FixMembraneFlexible::init()
{
  if (!p_var_.empty()) {
    p_ivar_ = input->variable->find(const_cast<char *>(p_var_.c_str()));
    if (p_ivar_ < 0) die("pressure", "variable '" + p_var_ + "' does not exist");
    if (!input->variable->equalstyle(p_ivar_)) die("pressure", "variable '" + p_var_ + "' is not equal-style");
  }
  if (have_platens_) { platen_fix(0); platen_fix(1); }
  if (!atom->radius_flag || !atom->rmass_flag) die("group", "needs atom_style granular (radius and rmass)");
  check_stability();
}

void FixMembraneFlexible::check_stability()
{
  double hmin = 1e300, mmin = 1e300;
  for (int t = 0; t < ntri_; ++t) {
    // smallest altitude of the reference triangle: 2 A / longest edge
    double lmax = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double *p = &X0_[3 * tri_[3*t+a]], *q = &X0_[3 * tri_[3*t+(a+1)%3]];
      double d[3];
      mk::sub3(p, q, d);
      lmax = std::max(lmax, mk::norm3(d));
    }
    hmin = std::min(hmin, 2.0 * ref_area0_[t] / lmax);
  }
  for (int n = 0; n < nn_; ++n) mmin = std::min(mmin, m_[n]);
  const double dt_elem = hmin / mk::sheet_wave_speed(E_, nu_, rho_);
  double kn = kn_;
  if (kn_from_radius_) {
    double rmax = 0.0, rall = 0.0;
    for (int i = 0; i < atom->nlocal; ++i)
      if (atom->mask[i] & groupbit) rmax = std::max(rmax, atom->radius[i]);
    MPI_Allreduce(&rmax, &rall, 1, MPI_DOUBLE, MPI_MAX, world);
    kn = mk::contact_stiffness_default(E_, t_, rall);
  }
  const double dt_cont = kn > 0.0 ? 2.0 * std::sqrt(mmin / kn) : 1e300;
  const double dt_crit = std::min(dt_elem, dt_cont);
  if (update->dt > STABILITY_SAFETY * dt_crit && comm->me == 0) {
    std::ostringstream s;
    s << "fix membrane/flexible: time step " << update->dt << " exceeds " << STABILITY_SAFETY
      << " x the membrane's critical step " << dt_crit << " (element " << dt_elem << ", contact "
      << dt_cont << "); raise 'density' (mass scaling) or lower 'kn'";
    error->warning(FLERR, s.str().c_str());
  }
}

double FixMembraneFlexible::pressure_now()
{
  if (!have_pressure_) return 0.0;
  if (p_ivar_ < 0) return p_const_;
  modify->clearstep_compute();
  const double p = input->variable->compute_equal(p_ivar_);
  modify->addstep_compute(update->ntimestep + 1);
  return p;
}

/* ---------------------------------------------------------------------- */

void FixMembraneFlexible::setup(int /*vflag*/)
{
  if (have_platens_) {
    read_platens(platen_z_);
    platen_zprev_[0] = platen_z_[0];
    platen_zprev_[1] = platen_z_[1];
  }
  place_rings();
  // the rings have no velocity from the placement at setup
  for (int n = 0; n < nn_; ++n) if (fixed_z_[n]) v_[3*n+2] = 0.0;
  build_bins();
  long nout = 0;
  contacts(nout);
  membrane_forces();
  compute_outputs(nout);
  if (!V0_set_) { V0_ = out_[OUT_VOLUME]; V0_set_ = true; out_[OUT_VOLSTRAIN] = 0.0; }
  if (!checked_closed_) {
    checked_closed_ = true;
    if (nout > 0) {
      std::ostringstream s;
      s << nout << " particle(s) of group '" << group->names[igroup]
        << "' lie outside the membrane (radius " << R0_ << ", z " << ring_z0_[0] << " .. " << ring_z0_[1]
        << "): it is not closed around the specimen";
      die("radius", s.str());
    }
  }
  if (vtk_every_ > 0 && update->ntimestep % vtk_every_ == 0) write_vtk();
}

/* ----------------------------------------------------------------------
   end rings: z = reference z + platen displacement; fixed ends also keep x, y
------------------------------------------------------------------------- */

void FixMembraneFlexible::place_rings()
{
  const double dt = update->dt;
  for (int k = 0; k < 2; ++k) {
    const int ring = k == 0 ? 0 : nz_;
    const double z = ring_z0_[k] + (have_platens_ ? platen_z_[k] - platen_z0_[k] : 0.0);
    for (int i = 0; i < nseg_; ++i) {
      const int n = mk::node_index(nseg_, i, ring);
      v_[3*n+2] = dt > 0.0 ? (z - x_[3*n+2]) / dt : 0.0;
      x_[3*n+2] = z;
      if (fixed_xy_[n]) {
        x_[3*n] = X0_[3*n];
        x_[3*n+1] = X0_[3*n+1];
        v_[3*n] = v_[3*n+1] = 0.0;
      }
    }
  }
}

/* ----------------------------------------------------------------------
   (theta, z) bins of the triangles: every triangle goes into each bin its angular and axial
   extent (from its vertices, exact for a planar triangle not crossing the axis) overlaps
------------------------------------------------------------------------- */

void FixMembraneFlexible::build_bins()
{
  nbt_ = nseg_;
  nbz_ = nz_;
  double zmin = 1e300, zmax = -1e300;
  for (int n = 0; n < nn_; ++n) {
    zmin = std::min(zmin, x_[3*n+2]);
    zmax = std::max(zmax, x_[3*n+2]);
  }
  bz_lo_ = zmin;
  bz_h_ = (zmax - zmin) / nbz_;
  if (!(bz_h_ > 0.0)) bz_h_ = 1.0;
  // node angle and radial distance once per node
  node_th_.resize(nn_);
  node_r_.resize(nn_);
  for (int n = 0; n < nn_; ++n) {
    const double dx = x_[3*n] - cx_, dy = x_[3*n+1] - cy_;
    node_th_[n] = std::atan2(dy, dx);
    node_r_[n] = std::sqrt(dx*dx + dy*dy);
  }
  range_.resize(4 * ntri_);
  tri_box_.resize(6 * ntri_);
  tri_th_.resize(2 * ntri_);
  zrow_rin_.assign(nbz_, 1e300);
  std::vector<int> &range = range_;
  bin_start_.assign(nbt_ * nbz_ + 1, 0);
  r_inner_ = 1e300;
  for (int t = 0; t < ntri_; ++t) {
    double th[3], z0 = 1e300, z1 = -1e300, rmin = 1e300;
    double *box = &tri_box_[6*t];
    box[0] = box[1] = box[2] = 1e300;
    box[3] = box[4] = box[5] = -1e300;
    for (int a = 0; a < 3; ++a) {
      const int n = tri_[3*t+a];
      th[a] = node_th_[n];
      rmin = std::min(rmin, node_r_[n]);
      z0 = std::min(z0, x_[3*n+2]);
      z1 = std::max(z1, x_[3*n+2]);
      for (int j = 0; j < 3; ++j) {
        box[j] = std::min(box[j], x_[3*n+j]);
        box[3+j] = std::max(box[3+j], x_[3*n+j]);
      }
    }
    double t0 = th[0], tmin = t0, tmax = t0;
    for (int a = 1; a < 3; ++a) {
      double d = th[a] - th[0];
      while (d > M_PI) d -= TWO_PI;
      while (d < -M_PI) d += TWO_PI;
      tmin = std::min(tmin, t0 + d);
      tmax = std::max(tmax, t0 + d);
    }
    const double span = tmax - tmin;
    const double rin = span < M_PI ? rmin * std::cos(0.5 * span) : 0.0;
    r_inner_ = std::min(r_inner_, rin);
    tri_th_[2*t] = tmin;
    tri_th_[2*t+1] = span < M_PI ? span : TWO_PI;     // TWO_PI: no angular pruning
    int ib0 = static_cast<int>(std::floor(tmin / TWO_PI * nbt_));
    int ib1 = static_cast<int>(std::floor(tmax / TWO_PI * nbt_));
    if (ib1 - ib0 >= nbt_) { ib0 = 0; ib1 = nbt_ - 1; }
    int jz0 = static_cast<int>(std::floor((z0 - bz_lo_) / bz_h_));
    int jz1 = static_cast<int>(std::floor((z1 - bz_lo_) / bz_h_));
    jz0 = std::max(0, std::min(nbz_ - 1, jz0));
    jz1 = std::max(0, std::min(nbz_ - 1, jz1));
    range[4*t] = ib0; range[4*t+1] = ib1; range[4*t+2] = jz0; range[4*t+3] = jz1;
    for (int jz = jz0; jz <= jz1; ++jz) zrow_rin_[jz] = std::min(zrow_rin_[jz], rin);
    for (int ib = ib0; ib <= ib1; ++ib)
      for (int jz = jz0; jz <= jz1; ++jz) bin_start_[((ib % nbt_ + nbt_) % nbt_) * nbz_ + jz + 1]++;
  }
  for (int b = 0; b < nbt_ * nbz_; ++b) bin_start_[b + 1] += bin_start_[b];
  bin_list_.assign(bin_start_[nbt_ * nbz_], 0);
  fill_.assign(bin_start_.begin(), bin_start_.end() - 1);
  std::vector<int> &fill = fill_;
  for (int t = 0; t < ntri_; ++t)
    for (int ib = range[4*t]; ib <= range[4*t+1]; ++ib)
      for (int jz = range[4*t+2]; jz <= range[4*t+3]; ++jz)
        bin_list_[fill[((ib % nbt_ + nbt_) % nbt_) * nbz_ + jz]++] = t;
}

/* ----------------------------------------------------------------------
   particle-membrane contacts of this process's particles; nodal reactions summed over all
   processes into fc_ (same values on every process). nout: group particles outside.
------------------------------------------------------------------------- */

void FixMembraneFlexible::contacts(long &nout_all)
{
  double **x = atom->x, **v = atom->v, **f = atom->f;
  double *radius = atom->radius, *rmass = atom->rmass;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < 3 * nn_ + 3; ++i) fc_[i] = 0.0;
  double ncont = 0.0, fsum = 0.0, nout = 0.0, ovmax = 0.0;

  double zb = 1e300, zt = -1e300;
  for (int n = 0; n < nn_; ++n) {
    zb = std::min(zb, x_[3*n+2]);
    zt = std::max(zt, x_[3*n+2]);
  }

  mk::Contact cts[MAX_CONTACTS_PER_PARTICLE];
  int tri_of[MAX_CONTACTS_PER_PARTICLE];
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    const double r = radius[i];
    const double dx = x[i][0] - cx_, dy = x[i][1] - cy_, z = x[i][2];
    const double rxy = std::sqrt(dx*dx + dy*dy);
    if (z < zb || z > zt) { nout += 1.0; continue; }
    if (rxy + r < r_inner_) continue;
    int jz0 = static_cast<int>(std::floor((z - r - bz_lo_) / bz_h_));
    int jz1 = static_cast<int>(std::floor((z + r - bz_lo_) / bz_h_));
    jz0 = std::max(0, std::min(nbz_ - 1, jz0));
    jz1 = std::max(0, std::min(nbz_ - 1, jz1));
    // inner radius of the rows of bins the sphere spans: every triangle there lies farther out
    // than the sphere reaches (no contact), and the radial ray meets the mantle once (inside)
    double rin_rows = 1e300;
    for (int jz = jz0; jz <= jz1; ++jz) rin_rows = std::min(rin_rows, zrow_rin_[jz]);
    if (rxy + r < rin_rows) continue;
    const double thp = std::atan2(dy, dx);
    const double half = rxy > r ? std::asin(r / rxy) : M_PI;
    int ib0 = static_cast<int>(std::floor((thp - half) / TWO_PI * nbt_));
    int ib1 = static_cast<int>(std::floor((thp + half) / TWO_PI * nbt_));
    if (ib1 - ib0 >= nbt_) { ib0 = 0; ib1 = nbt_ - 1; }
    const double rb = r * (1.0 + PRUNE_BOX_MARGIN);
    const double zmarg = PRUNE_BOX_MARGIN * (std::fabs(z) + R0_);
    const double *xi = x[i];
    if (++stamp_now_ == 0x7fffffff) { stamp_now_ = 1; std::fill(stamp_.begin(), stamp_.end(), 0); }
    int nc = 0;
    bool any_face = false;
    double hits[MAX_RAY_HITS];   // ray parameters of the mantle hits beyond the centre
    int nhit = 0, hits_lost = 0;
    const double ux = rxy > 0.0 ? dx / rxy : 1.0, uy = rxy > 0.0 ? dy / rxy : 0.0;
    for (int ib = ib0; ib <= ib1; ++ib)
      for (int jz = jz0; jz <= jz1; ++jz) {
        const int b = ((ib % nbt_ + nbt_) % nbt_) * nbz_ + jz;
        for (int m = bin_start_[b]; m < bin_start_[b + 1]; ++m) {
          const int t = bin_list_[m];
          if (stamp_[t] == stamp_now_) continue;
          stamp_[t] = stamp_now_;
          const double *a = &x_[3 * tri_[3*t]], *bb = &x_[3 * tri_[3*t+1]], *c = &x_[3 * tri_[3*t+2]];
          const double *box = &tri_box_[6*t];
          // the horizontal radial ray at height z and angle thp can meet the triangle only
          // within its z range and its angular range
          if (z >= box[2] - zmarg && z <= box[5] + zmarg) {
            double dth = thp - tri_th_[2*t];
            while (dth < 0.0) dth += TWO_PI;
            while (dth >= TWO_PI) dth -= TWO_PI;
            if (dth <= tri_th_[2*t+1] + PRUNE_ANGLE_MARGIN || dth >= TWO_PI - PRUNE_ANGLE_MARGIN) {
              const double s = mk::radial_ray_hit(cx_, cy_, z, ux, uy, a, bb, c);
              if (s > rxy) {
                if (nhit < MAX_RAY_HITS) hits[nhit++] = s;
                else ++hits_lost;
              }
            }
          }
          // a contact needs a triangle point closer than r: the box widened by r holds the centre
          if (xi[0] + rb <= box[0] || xi[0] - rb >= box[3] || xi[1] + rb <= box[1] ||
              xi[1] - rb >= box[4] || xi[2] + rb <= box[2] || xi[2] - rb >= box[5]) continue;
          if (nc < MAX_CONTACTS_PER_PARTICLE && mk::sphere_triangle(x[i], r, a, bb, c, cts[nc])) {
            if (cts[nc].region == mk::FACE) any_face = true;
            tri_of[nc++] = t;
          }
        }
      }
    // inside a closed surface <=> a ray from the point crosses it an odd number of times (the
    // horizontal radial ray never meets the flat platen discs); robust to folds of the mantle.
    // Hits at the same point (the ray through an edge or node shared by several triangles) are
    // one crossing.
    std::sort(hits, hits + nhit);
    int crossings = hits_lost;
    for (int h = 0; h < nhit; ++h)
      if (h == 0 || hits[h] - hits[h - 1] > RAY_HIT_MERGE_TOL * R0_) ++crossings;
    const bool outside = (crossings % 2) == 0;
    if (outside) nout += 1.0;
    if (nc == 0) continue;
    // a face contact of any triangle makes edge/vertex contacts redundant (the same point seen
    // from the neighbours); without face contacts only the deepest edge/vertex contact counts
    int deepest = -1;
    if (!any_face)
      for (int k = 0; k < nc; ++k) if (deepest < 0 || cts[k].overlap > cts[deepest].overlap) deepest = k;
    for (int k = 0; k < nc; ++k) {
      if (any_face ? cts[k].region != mk::FACE : k != deepest) continue;
      const int t = tri_of[k];
      const int na[3] = {tri_[3*t], tri_[3*t+1], tri_[3*t+2]};
      double vcp[3] = {0., 0., 0.}, mcp = 0.0;
      for (int a = 0; a < 3; ++a) {
        for (int j = 0; j < 3; ++j) vcp[j] += cts[k].w[a] * v_[3*na[a]+j];
        mcp += cts[k].w[a] * m_[na[a]];
      }
      const double mp = rmass[i];
      const double meff = mp * mcp / (mp + mcp);
      const double vn_in = -((v[i][0] - vcp[0]) * cts[k].n[0] + (v[i][1] - vcp[1]) * cts[k].n[1] +
                             (v[i][2] - vcp[2]) * cts[k].n[2]);
      const double kn = kn_from_radius_ ? mk::contact_stiffness_default(E_, t_, r) : kn_;
      const double fn = mk::normal_force(kn, zeta_, meff, cts[k].overlap, vn_in);
      if (fn <= 0.0) continue;
      for (int j = 0; j < 3; ++j) {
        f[i][j] += fn * cts[k].n[j];
        for (int a = 0; a < 3; ++a) fc_[3*na[a]+j] -= fn * cts[k].n[j] * cts[k].w[a];
      }
      ncont += 1.0;
      fsum += fn;
      ovmax = std::max(ovmax, cts[k].overlap);
    }
  }
  fc_[3*nn_] = ncont;
  fc_[3*nn_+1] = fsum;
  fc_[3*nn_+2] = nout;
  // reduce to rank 0 and broadcast: every process gets bit-identical sums
  if (comm->nprocs > 1) {
    std::vector<double> tot(3 * nn_ + 3, 0.0);
    MPI_Reduce(&fc_[0], &tot[0], 3 * nn_ + 3, MPI_DOUBLE, MPI_SUM, 0, world);
    if (comm->me == 0) fc_.swap(tot);
    MPI_Bcast(&fc_[0], 3 * nn_ + 3, MPI_DOUBLE, 0, world);
    double om;
    MPI_Allreduce(&ovmax, &om, 1, MPI_DOUBLE, MPI_MAX, world);
    ovmax = om;
  }
  out_[OUT_NCONTACT] = fc_[3*nn_];
  out_[OUT_CONTACT_FORCE] = fc_[3*nn_+1];
  out_[OUT_OVERLAP_MAX] = ovmax;
  nout_all = static_cast<long>(fc_[3*nn_+2] + 0.5);
}

/* ----------------------------------------------------------------------
   total nodal forces: contact (fc_) + CST elastic + follower pressure; end-ring reactions;
   local damping of the free DOFs
------------------------------------------------------------------------- */

void FixMembraneFlexible::membrane_forces()
{
  const double p = pressure_now();
  fp_.assign(3 * nn_, 0.0);
  std::vector<double> &fp = fp_;
  for (int i = 0; i < 3 * nn_; ++i) f_[i] = fc_[i];
  double energy = 0.0, area = 0.0;
  for (int t = 0; t < ntri_; ++t) {
    double xt[3][3], fe[3][3] = {{0., 0., 0.}, {0., 0., 0.}, {0., 0., 0.}};
    double fpt[3][3] = {{0., 0., 0.}, {0., 0., 0.}, {0., 0., 0.}};
    for (int a = 0; a < 3; ++a)
      for (int i = 0; i < 3; ++i) xt[a][i] = x_[3 * tri_[3*t+a] + i];
    mk::CstRef ref;
    ref.area0 = ref_area0_[t];
    for (int a = 0; a < 3; ++a) { ref.dN[a][0] = ref_dN_[6*t+2*a]; ref.dN[a][1] = ref_dN_[6*t+2*a+1]; }
    mk::CstState st;
    mk::cst_forces(xt, ref, E_, nu_, t_, fe, &st, wrinkling_);
    energy += st.energy;
    area += mk::pressure_forces(xt, p, fpt);
    for (int a = 0; a < 3; ++a)
      for (int i = 0; i < 3; ++i) {
        f_[3 * tri_[3*t+a] + i] += fe[a][i] + fpt[a][i];
        fp[3 * tri_[3*t+a] + i] += fpt[a][i];
      }
  }
  double fpn = 0.0;
  for (int n = 0; n < nn_; ++n) fpn += mk::norm3(&fp[3*n]);
  double fzb = 0.0, fzt = 0.0;
  for (int i = 0; i < nseg_; ++i) {
    fzb += f_[3 * mk::node_index(nseg_, i, 0) + 2];
    fzt += f_[3 * mk::node_index(nseg_, i, nz_) + 2];
  }
  out_[OUT_AREA] = area;
  out_[OUT_PRESSURE] = p;
  out_[OUT_PRESSURE_FORCE] = std::fabs(p) * area;
  out_[OUT_NODE_PRESSURE_FORCE] = fpn;
  out_[OUT_ENERGY] = energy;
  out_[OUT_FZ_BOTTOM] = fzb;
  out_[OUT_FZ_TOP] = fzt;
  for (int n = 0; n < nn_; ++n)
    for (int i = 0; i < 3; ++i) {
      const bool fixed = i == 2 ? fixed_z_[n] : fixed_xy_[n];
      if (fixed) f_[3*n+i] = 0.0;
      else if (alpha_ > 0.0) f_[3*n+i] = mk::local_damping(f_[3*n+i], v_[3*n+i], alpha_);
    }
}

void FixMembraneFlexible::compute_outputs(long nout)
{
  const double O[3] = {cx_, cy_, 0.5 * (x_[2] + x_[3 * mk::node_index(nseg_, 0, nz_) + 2])};
  mk::VolumeParts vp = mk::enclosed_volume(nseg_, nz_, &x_[0], tri_, O);
  out_[OUT_VOLUME] = vp.total;
  out_[OUT_VOLSTRAIN] = V0_set_ && V0_ > 0.0 ? (V0_ - vp.total) / V0_ : 0.0;
  double cb[3], ct[3];
  mk::ring_centroid(nseg_, 0, &x_[0], cb);
  mk::ring_centroid(nseg_, nz_, &x_[0], ct);
  const double H = ct[2] - cb[2];
  out_[OUT_HEIGHT] = H;
  out_[OUT_RADIUS_EQ] = H > 0.0 ? std::sqrt(vp.total / (M_PI * H)) : 0.0;
  double rmax = 0.0, rmin = 1e300, rmid = 0.0;
  for (int n = 0; n < nn_; ++n) {
    const double dx = x_[3*n] - cx_, dy = x_[3*n+1] - cy_;
    const double r = std::sqrt(dx*dx + dy*dy);
    rmax = std::max(rmax, r);
    rmin = std::min(rmin, r);
  }
  const int kmid = nz_ / 2;
  for (int i = 0; i < nseg_; ++i) {
    const int n = mk::node_index(nseg_, i, kmid);
    const double dx = x_[3*n] - cx_, dy = x_[3*n+1] - cy_;
    rmid += std::sqrt(dx*dx + dy*dy);
  }
  out_[OUT_RADIUS_MAX] = rmax;
  out_[OUT_RADIUS_MIN] = rmin;
  out_[OUT_HOOP_MID] = rmid / nseg_ / R0_ - 1.0;
  out_[OUT_NOUTSIDE] = static_cast<double>(nout);
}

/* ---------------------------------------------------------------------- */

void FixMembraneFlexible::integrate_half(bool positions)
{
  const double dt = update->dt, dtf = 0.5 * dt;
  for (int n = 0; n < nn_; ++n) {
    const double im = dtf / m_[n];
    for (int i = 0; i < 3; ++i) {
      const bool fixed = i == 2 ? fixed_z_[n] : fixed_xy_[n];
      if (fixed) continue;
      v_[3*n+i] += im * f_[3*n+i];
      if (positions) x_[3*n+i] += dt * v_[3*n+i];
    }
  }
}

void FixMembraneFlexible::initial_integrate(int /*vflag*/)
{
  integrate_half(true);
}

void FixMembraneFlexible::post_force(int /*vflag*/)
{
  if (have_platens_) {
    platen_zprev_[0] = platen_z_[0];
    platen_zprev_[1] = platen_z_[1];
    read_platens(platen_z_);
  }
  place_rings();
  build_bins();
  long nout = 0;
  contacts(nout);
  membrane_forces();
  compute_outputs(nout);
}

void FixMembraneFlexible::final_integrate()
{
  integrate_half(false);
}

void FixMembraneFlexible::end_of_step()
{
  if (vtk_every_ > 0 && update->ntimestep % vtk_every_ == 0) write_vtk();
}

void FixMembraneFlexible::reset_dt() {}

double FixMembraneFlexible::compute_scalar() { return out_[OUT_VOLSTRAIN]; }

double FixMembraneFlexible::compute_vector(int i)
{
  if (i < 0 || i >= N_OUT) return 0.0;
  return out_[i];
}

/* ----------------------------------------------------------------------
   legacy VTK polydata of the membrane (rank 0): nodes, triangles, displacement, velocity
------------------------------------------------------------------------- */

void FixMembraneFlexible::write_vtk()
{
  if (comm->me != 0) return;
  std::ostringstream name;
  name << vtk_prefix_ << "_" << update->ntimestep << ".vtk";
  FILE *fp = fopen(name.str().c_str(), "w");
  if (!fp) { error->warning(FLERR, ("fix membrane/flexible (vtk): cannot open " + name.str()).c_str()); return; }
  fprintf(fp, "# vtk DataFile Version 3.0\nfix membrane/flexible %s step " BIGINT_FORMAT "\nASCII\nDATASET POLYDATA\n",
          id, update->ntimestep);
  fprintf(fp, "POINTS %d double\n", nn_);
  for (int n = 0; n < nn_; ++n) fprintf(fp, "%.10g %.10g %.10g\n", x_[3*n], x_[3*n+1], x_[3*n+2]);
  fprintf(fp, "POLYGONS %d %d\n", ntri_, 4 * ntri_);
  for (int t = 0; t < ntri_; ++t) fprintf(fp, "3 %d %d %d\n", tri_[3*t], tri_[3*t+1], tri_[3*t+2]);
  fprintf(fp, "POINT_DATA %d\nVECTORS displacement double\n", nn_);
  for (int n = 0; n < nn_; ++n)
    fprintf(fp, "%.10g %.10g %.10g\n", x_[3*n] - X0_[3*n], x_[3*n+1] - X0_[3*n+1], x_[3*n+2] - X0_[3*n+2]);
  fprintf(fp, "VECTORS velocity double\n");
  for (int n = 0; n < nn_; ++n) fprintf(fp, "%.10g %.10g %.10g\n", v_[3*n], v_[3*n+1], v_[3*n+2]);
  fclose(fp);
}

/* ----------------------------------------------------------------------
   restart: layout version, nseg, nz, V0, ring/platen references, node x and v
------------------------------------------------------------------------- */

void FixMembraneFlexible::write_restart(FILE *fp)
{
  std::vector<double> list;
  list.push_back(RESTART_VERSION);
  list.push_back(nseg_);
  list.push_back(nz_);
  list.push_back(V0_);
  list.push_back(V0_set_ ? 1.0 : 0.0);
  for (int k = 0; k < 2; ++k) { list.push_back(ring_z0_[k]); list.push_back(platen_z0_[k]); list.push_back(platen_z_[k]); }
  list.insert(list.end(), X0_.begin(), X0_.end());
  list.insert(list.end(), x_.begin(), x_.end());
  list.insert(list.end(), v_.begin(), v_.end());
  if (comm->me == 0) {
    const int size = static_cast<int>(list.size() * sizeof(double));
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&list[0], sizeof(double), list.size(), fp);
  }
}

void FixMembraneFlexible::restart(char *buf)
{
  const double *list = reinterpret_cast<const double *>(buf);
  int m = 0;
  if (list[m++] != RESTART_VERSION) die("restart", "unknown restart layout of fix membrane/flexible");
  const int ns = static_cast<int>(list[m++]), nz = static_cast<int>(list[m++]);
  if ((nseg_given_ && ns != nseg_) || (nz_given_ && nz != nz_)) {
    std::ostringstream s;
    s << "the restart file holds a membrane of nseg " << ns << " nz " << nz << ", the command gives nseg "
      << nseg_ << " nz " << nz_;
    die("nseg", s.str());
  }
  if (ns != nseg_ || nz != nz_) {   // sizes not given in the command: adopt the restart's
    nseg_ = ns;
    nz_ = nz;
    build_reference();
  }
  V0_ = list[m++];
  V0_set_ = list[m++] > 0.5;
  for (int k = 0; k < 2; ++k) { ring_z0_[k] = list[m++]; platen_z0_[k] = list[m++]; platen_z_[k] = list[m++]; }
  // the reference state is that of the first run (not the positions the command computes now)
  for (int i = 0; i < 3 * nn_; ++i) X0_[i] = list[m++];
  for (int i = 0; i < 3 * nn_; ++i) x_[i] = list[m++];
  for (int i = 0; i < 3 * nn_; ++i) v_[i] = list[m++];
  // platens of the restarted deck sit where the meshes are now; the rings keep their state:
  // shift the platen reference so that z_ring = ring_z0 + platen_now - platen_z0 holds
  if (have_platens_) {
    double zn[2];
    read_platens(zn);
    for (int k = 0; k < 2; ++k) platen_z0_[k] += zn[k] - platen_z_[k];
    platen_z_[0] = zn[0]; platen_z_[1] = zn[1];
  }
  reference_data();   // CST data and masses of the restored reference
  restarted_ = true;
  checked_closed_ = true;
}

double FixMembraneFlexible::memory_usage()
{
  return (X0_.size() + x_.size() + v_.size() + f_.size() + fc_.size() + m_.size() + ref_dN_.size() +
          ref_area0_.size() + tri_box_.size() + tri_th_.size() + zrow_rin_.size() + node_th_.size() +
          node_r_.size() + fp_.size()) * sizeof(double) + (tri_.size() + bin_list_.size() + bin_start_.size() +
          stamp_.size()) * sizeof(int);
}
