/* ----------------------------------------------------------------------
   geomech src_ext for LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)

   fix servo/wall/stress -- stress servo for mesh walls.

   Per wall w (a fix mesh/surface/stress used by a fix wall/gran ... mesh):
     sigma_meas = -(F_w . n_w) / A_w           F_w: force of the particles on the mesh
                                               (stress module), n_w: inward unit normal
     Nc         = # particle-mesh contacts with overlap (contact history of the mesh,
                  coplanar triangles of one face counted once per particle)
     kn_w       = 'kn' value, or mean Hertz tangent stiffness 2 E* sqrt(R delta) over the
                  wall's contacts at their current overlaps (default 'kn hertz')
     cn_w       = mean normal dashpot of those contacts ('damping', default hertz:
                  2 sqrt(5/6) |beta| sqrt(S_n m), as LIGGGHTS' hertz model; 'off' = 0)
     G          = alpha A_w / (Nc (kn_w dt + 2 cn_w))   (seed 001 Eq. 9 for cn_w = 0;
                  the dashpot term keeps the sampled loop stable, see servo_kernel.h)
     v_in       = clamp(G (sigma_target - sigma_meas), -vmax, vmax)   (Eq. 6, inward > 0)
     Nc = 0     -> v_in = +vmax (free approach, one warning per wall)
   'feedforward contacts' (this fix's extension, off by default) adds the stiffness-weighted mean
   inward velocity of the particles touching the wall,
     v_ff       = sum_i k_i (v_i . n_w) / sum_i k_i           (contacts with overlap)
     v_in       = clamp(v_ff + G (sigma_target - sigma_meas), -vmax, vmax)
   The spring part of the wall force changes per step by sum_i k_i (v_in - v_i . n_w) dt, so with
   v_ff the stress increment is again G (sigma_target - sigma_meas) kn_w Nc dt / A, the assumption
   of Eq. 7-9, also while the specimen surface moves (dilation, bulging): the proportional law's
   steady-state lag sigma_target - sigma_meas = u kn_w Nc dt / (alpha A) behind a surface that
   recedes at speed u vanishes.
   'integral T' (this fix's extension, off by default) adds an integral term (PI law),
     I         += (sigma_target - sigma_meas) dt        (not while v_in is at the cap)
     v_in       = clamp([v_ff] + G ((sigma_target - sigma_meas) + I / T), -vmax, vmax)
   which removes any steady error of the proportional law (lag, a biased v_ff); T is the
   integral time, to be kept well above the proportional settling time ~ dt/alpha.
   The velocity computed at the end of step n moves the mesh in step n+1 (initial_integrate)
   and is written to the mesh per-node velocity property "v", which fix wall/gran uses as the
   wall velocity in the contact law.
------------------------------------------------------------------------- */

#include "fix_servo_wall_stress.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_contact_history_mesh.h"
#include "fix_mesh_surface.h"
#include "fix_neighlist_mesh.h"
#include "fix_property_global.h"
#include "force.h"
#include "input.h"
#include "memory.h"
#include "mesh_module_stress.h"
#include "modify.h"
#include "mpi_liggghts.h"
#include "neighbor.h"
#include "properties.h"
#include "tri_mesh.h"
#include "update.h"
#include "variable.h"
#include "vector_liggghts.h"

#include "ext_parse.h"
#include "servo_kernel.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
// documented default of the relaxation factor (Eq. 8): the wall removes half of the stress
// error per step in the quasi-static spring limit, and stays overshoot-free as long as the
// true wall stiffness is below twice the estimate (see the doc page)
const double ALPHA_DEFAULT = 0.5;
// a unit axis must have a non-zero length
const double AXIS_MIN_NORM = 1.0e-12;
// restart record layout 3: header -(RESTART_LAYOUT3 + nwalls), per wall (v_in, disp_in, warned,
// error integral, velocity of the last move). Earlier layouts are still read: header -nwalls with
// 4 values per wall (no last-move velocity: taken as v_in), header +nwalls with 3 (no integral: 0).
const int RESTART_PER_WALL = 5;
const double RESTART_LAYOUT3 = 1048576.0;
}

/* ---------------------------------------------------------------------- */

FixServoWallStress::FixServoWallStress(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg),
  alpha_(ALPHA_DEFAULT),
  vmax_(-1.0),
  kn_hertz_(true),
  kn_const_(0.0),
  damping_style_(DAMP_HERTZ),
  damping_given_(false),
  cn_const_(0.0),
  feedforward_(false),
  tau_i_(0.0),
  overlap_max_(NULL),
  nmax_(0),
  restarted_(false),
  cyl_(false),
  cyl_R0_(0.0),
  cyl_lo_(NULL),
  cyl_hi_(NULL),
  n_sector_walls_(0)
{
  int iarg = 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "wall") == 0) {
      parse_wall(iarg, narg, arg);
    } else if (strcmp(arg[iarg], "alpha") == 0) {
      if (iarg + 2 > narg) die("alpha", "expects a number, got nothing");
      alpha_ = parse_number("alpha", arg[iarg + 1]);
      if (!geomech::servo::alpha_valid(alpha_)) {
        std::ostringstream s;
        s << "relaxation factor must satisfy 0 < alpha <= 1, got " << arg[iarg + 1];
        die("alpha", s.str());
      }
      iarg += 2;
    } else if (strcmp(arg[iarg], "vmax") == 0) {
      if (iarg + 2 > narg) die("vmax", "expects a velocity > 0, got nothing");
      vmax_ = parse_positive("vmax", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "kn") == 0) {
      if (iarg + 2 > narg) die("kn", "expects 'hertz' or a stiffness > 0, got nothing");
      if (strcmp(arg[iarg + 1], "hertz") == 0) {
        kn_hertz_ = true;
      } else {
        kn_hertz_ = false;
        kn_const_ = parse_positive("kn", arg[iarg + 1]);
      }
      iarg += 2;
    } else if (strcmp(arg[iarg], "damping") == 0) {
      if (iarg + 2 > narg) die("damping", "expects 'hertz', 'off' or a dashpot coefficient > 0, got nothing");
      damping_given_ = true;
      if (strcmp(arg[iarg + 1], "hertz") == 0) damping_style_ = DAMP_HERTZ;
      else if (strcmp(arg[iarg + 1], "off") == 0) damping_style_ = DAMP_OFF;
      else {
        damping_style_ = DAMP_CONSTANT;
        cn_const_ = parse_positive("damping", arg[iarg + 1]);
      }
      iarg += 2;
    } else if (strcmp(arg[iarg], "feedforward") == 0) {
      if (iarg + 2 > narg) die("feedforward", "expects 'off' or 'contacts', got nothing");
      if (strcmp(arg[iarg + 1], "off") == 0) feedforward_ = false;
      else if (strcmp(arg[iarg + 1], "contacts") == 0) feedforward_ = true;
      else die("feedforward", std::string("expecting 'off' or 'contacts', got '") + arg[iarg + 1] + "'");
      iarg += 2;
    } else if (strcmp(arg[iarg], "integral") == 0) {
      if (iarg + 2 > narg) die("integral", "expects 'off' or an integral time > 0, got nothing");
      if (strcmp(arg[iarg + 1], "off") == 0) tau_i_ = 0.0;
      else tau_i_ = parse_positive("integral", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "cylinder") == 0) {
      if (iarg + 4 > narg) die("cylinder", "expects 'cylinder R0 lo-mesh-ID hi-mesh-ID', got fewer than 3 values");
      if (cyl_) die("cylinder", "given twice");
      cyl_R0_ = parse_positive("cylinder", arg[iarg + 1]);
      cyl_lo_id_ = arg[iarg + 2];
      cyl_hi_id_ = arg[iarg + 3];
      if (cyl_lo_id_ == cyl_hi_id_) die("cylinder", "the two platen meshes must differ, got '" + cyl_lo_id_ + "' twice");
      cyl_lo_ = stress_module_of(cyl_lo_id_, "cylinder");
      cyl_hi_ = stress_module_of(cyl_hi_id_, "cylinder");
      cyl_ = true;
      iarg += 4;
    } else {
      die(arg[iarg], std::string("unknown keyword '") + arg[iarg] +
          "' (expecting wall, alpha, vmax, kn, damping, feedforward, integral or cylinder)");
    }
  }

  if (walls_.empty()) die("wall", "at least one 'wall <mesh-ID> axis .. target .. area ..' is required");
  if (vmax_ <= 0.0) die("vmax", "the velocity cap 'vmax <v>' is required");
  // a constant kn comes without overlaps: default to no dashpot unless given explicitly
  if (!kn_hertz_ && !damping_given_) damping_style_ = DAMP_OFF;
  if (!kn_hertz_ && damping_style_ == DAMP_HERTZ)
    die("damping", "'damping hertz' needs 'kn hertz' (it uses the Hertz stiffness at the overlap)");

  for (size_t i = 0; i < walls_.size(); ++i)
    if (walls_[i].area_style == SECTOR_AREA) ++n_sector_walls_;
  if (n_sector_walls_ > 0 && !cyl_)
    die("area", "'area sector' needs the fix keyword 'cylinder R0 lo-mesh-ID hi-mesh-ID'");
  if (cyl_ && n_sector_walls_ < 2) {
    std::ostringstream s;
    s << "needs at least 2 walls with 'area sector' (the mantle sectors), got " << n_sector_walls_;
    die("cylinder", s.str());
  }
  for (size_t i = 0; i < walls_.size(); ++i)
    if (cyl_ && (walls_[i].mesh_id == cyl_lo_id_ || walls_[i].mesh_id == cyl_hi_id_) &&
        walls_[i].area_style == SECTOR_AREA)
      die("cylinder", "platen mesh '" + walls_[i].mesh_id + "' cannot also be a wall with 'area sector'");

  for (size_t i = 0; i < walls_.size(); ++i)
    for (size_t j = i + 1; j < walls_.size(); ++j)
      if (walls_[i].mesh_id == walls_[j].mesh_id)
        die("wall", "mesh '" + walls_[i].mesh_id + "' is listed twice");

  vector_flag = 1;
  size_vector = (N_OUT_PER_WALL + (feedforward_ ? 1 : 0)) * static_cast<int>(walls_.size());
  global_freq = 1;
  extvector = 0;
  nevery = 1;
  restart_global = 1;
  time_depend = 1;
}

/* ---------------------------------------------------------------------- */

FixServoWallStress::~FixServoWallStress()
{
  memory->destroy(overlap_max_);
}

/* ---------------------------------------------------------------------- */

void FixServoWallStress::die(const char *kw, const std::string &msg)
{
  std::string s = std::string("keyword '") + kw + "': " + msg;
  error->fix_error(FLERR, this, s.c_str());
}

// a finite number over the whole token (strtod with end-pointer, range and finiteness checks:
// geomech::parse::to_double); "abc", "12abc", "nan", "inf", "1e400", "0x10" are refused
double FixServoWallStress::parse_number(const char *kw, const char *str)
{
  double v = 0.0;
  if (!geomech::parse::to_double(str, v))
    die(kw, std::string("expects a finite number, got '") + str + "'");
  return v;
}

double FixServoWallStress::parse_positive(const char *kw, const char *str)
{
  const double v = parse_number(kw, str);
  if (!(v > 0.0))
    die(kw, std::string("value must be > 0, got ") + str);
  return v;
}

/* ----------------------------------------------------------------------
   wall <mesh-ID> axis ax ay az target <sigma|v_name> area <A|v_name|mesh>
------------------------------------------------------------------------- */

void FixServoWallStress::parse_wall(int &iarg, int narg, char **arg)
{
  if (iarg + 2 > narg) die("wall", "expects a fix mesh/surface/stress ID, got nothing");
  Wall w;
  w.mesh_id = arg[iarg + 1];
  w.fix_mesh = NULL;
  w.stress = NULL;
  vectorZeroize3D(w.n);
  vectorZeroize3D(w.e_pos);
  w.target_style = -1;
  w.target_const = 0.0;
  w.target_ivar = -1;
  w.area_style = -1;
  w.area_const = 0.0;
  w.area_ivar = -1;
  w.area_fix = NULL;
  w.v_in = 0.0;
  w.v_applied = 0.0;
  w.disp_in = 0.0;
  w.pos = 0.0;
  w.sigma_meas = 0.0;
  w.sigma_target = 0.0;
  w.area = 0.0;
  w.kn_mean = 0.0;
  w.cn_mean = 0.0;
  w.n_contacts = 0.0;
  w.v_ff = 0.0;
  w.ierr = 0.0;
  w.warned_no_contact = 0;
  w.registered = false;
  iarg += 2;

  bool have_axis = false;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "axis") == 0) {
      if (iarg + 4 > narg) die("axis", "expects three components ax ay az, got fewer");
      for (int k = 0; k < 3; ++k) w.n[k] = parse_number("axis", arg[iarg + 1 + k]);
      const double len = vectorMag3D(w.n);
      if (!(len > AXIS_MIN_NORM)) die("axis", "the inward axis of wall '" + w.mesh_id + "' has zero length");
      vectorScalarDiv3D(w.n, len);
      have_axis = true;
      iarg += 4;
    } else if (strcmp(arg[iarg], "target") == 0) {
      if (iarg + 2 > narg) die("target", "expects a stress > 0 or v_name, got nothing");
      if (strncmp(arg[iarg + 1], "v_", 2) == 0) {
        w.target_style = EQUAL_VAR;
        w.target_var = &arg[iarg + 1][2];
      } else {
        if (!geomech::parse::to_double(arg[iarg + 1], w.target_const))
          die("target", std::string("expects a finite number or v_name, got '") + arg[iarg + 1] + "'");
        if (!(w.target_const > 0.0))
          die("target", "target stress of wall '" + w.mesh_id + "' must be > 0 (compression positive), got " + arg[iarg + 1]);
        w.target_style = CONSTANT;
      }
      iarg += 2;
    } else if (strcmp(arg[iarg], "area") == 0) {
      if (iarg + 2 > narg) die("area", "expects an area > 0, v_name, 'mesh', 'sector' or 'disc <fix-ID>', got nothing");
      if (strcmp(arg[iarg + 1], "mesh") == 0) {
        w.area_style = MESH_AREA;
      } else if (strcmp(arg[iarg + 1], "sector") == 0) {
        w.area_style = SECTOR_AREA;
      } else if (strcmp(arg[iarg + 1], "disc") == 0) {
        if (iarg + 3 > narg) die("area", "'area disc' expects the ID of a fix servo/wall/stress with 'cylinder', got nothing");
        w.area_style = DISC_AREA;
        w.area_fix_id = arg[iarg + 2];
        iarg += 3;
        continue;
      } else if (strncmp(arg[iarg + 1], "v_", 2) == 0) {
        w.area_style = EQUAL_VAR;
        w.area_var = &arg[iarg + 1][2];
      } else {
        w.area_const = parse_positive("area", arg[iarg + 1]);
        w.area_style = CONSTANT;
      }
      iarg += 2;
    } else {
      break;  // next wall or a global keyword
    }
  }
  if (!have_axis) die("axis", "wall '" + w.mesh_id + "' needs 'axis ax ay az' (inward normal)");
  if (w.target_style < 0) die("target", "wall '" + w.mesh_id + "' needs 'target <stress|v_name>'");
  if (w.area_style < 0) die("area", "wall '" + w.mesh_id + "' needs 'area <value|v_name|mesh|sector|disc fix-ID>'");

  // reported-position axis: the inward axis with its largest component made positive
  int kmax = 0;
  for (int k = 1; k < 3; ++k)
    if (fabs(w.n[k]) > fabs(w.n[kmax])) kmax = k;
  const double sgn = w.n[kmax] > 0.0 ? 1.0 : -1.0;
  for (int k = 0; k < 3; ++k) w.e_pos[k] = sgn * w.n[k];

  walls_.push_back(w);
  lookup_wall(walls_.back(), true);
}

/* ---------------------------------------------------------------------- */

void FixServoWallStress::lookup_wall(Wall &w, bool in_constructor)
{
  Fix *f = modify->find_fix_id(w.mesh_id.c_str());
  if (!f) die("wall", "no fix with ID '" + w.mesh_id + "' (define the fix mesh/surface/stress first)");
  FixMeshSurface *fm = dynamic_cast<FixMeshSurface *>(f);
  if (!fm) die("wall", "fix '" + w.mesh_id + "' is not a fix mesh/surface");
  MeshModuleStress *ms = static_cast<MeshModuleStress *>(fm->get_module("stress"));
  if (!ms || !ms->trackStress())
    die("wall", "mesh '" + w.mesh_id + "' needs the stress module (use fix mesh/surface/stress)");
  if (fm->surfaceVel())
    die("wall", "mesh '" + w.mesh_id + "' uses 'velocity'/'angular_velocity'; a servo wall cannot");
  if (in_constructor && fm->get_module("servo"))
    die("wall", "mesh '" + w.mesh_id + "' already carries the servo mesh module");
  w.fix_mesh = fm;
  w.stress = ms;
}

/* ---------------------------------------------------------------------- */

int FixServoWallStress::setmask()
{
  int mask = 0;
  mask |= INITIAL_INTEGRATE;
  mask |= END_OF_STEP;
  return mask;
}

/* ----------------------------------------------------------------------
   register a translation on every mesh (neighbor lists of the mesh then use the
   full skin) and make sure the per-node velocity property exists
------------------------------------------------------------------------- */

void FixServoWallStress::post_create()
{
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    Wall &w = walls_[iw];
    TriMesh *mesh = w.fix_mesh->triMesh();
    mesh->registerMove(false, true, false);
    w.registered = true;
    if (!mesh->prop().getElementProperty<MultiVectorContainer<double,3,3> >("v"))
      mesh->prop().addElementProperty<MultiVectorContainer<double,3,3> >(
          "v", "comm_exchange_borders", "frame_invariant", "restart_no");
    // the velocity of the last move (0 for a new fix; after read_restart the one the wall had, so
    // that the setup force evaluation of the next run sees the same wall velocity as a continued
    // run; restart() runs before post_create())
    set_mesh_velocity(w, w.v_applied);
  }
}

/* ---------------------------------------------------------------------- */

void FixServoWallStress::pre_delete(bool unfixflag)
{
  if (!unfixflag) return;
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    Wall &w = walls_[iw];
    // the mesh may already be gone (unfix of the mesh first)
    FixMeshSurface *fm = dynamic_cast<FixMeshSurface *>(modify->find_fix_id(w.mesh_id.c_str()));
    if (!fm || fm != w.fix_mesh || !w.registered) continue;
    TriMesh *mesh = fm->triMesh();
    MultiVectorContainer<double,3,3> *v = mesh->prop().getElementProperty<MultiVectorContainer<double,3,3> >("v");
    if (v) v->setAll(0.);
    mesh->unregisterMove(false, true, false);
    w.registered = false;
  }
}

/* ---------------------------------------------------------------------- */

void FixServoWallStress::init()
{
  const double dt = update->dt;
  if (strcmp(update->integrate_style, "respa") == 0)
    die("wall", "not compatible with run_style respa");

  // a wall moves at most vmax*dt per step: keep it well inside the neighbor skin
  if (vmax_ * dt >= 0.5 * neighbor->skin) {
    std::ostringstream s;
    s << "vmax*dt = " << vmax_ * dt << " must be below skin/2 = " << 0.5 * neighbor->skin
      << " (lower vmax or the timestep)";
    die("vmax", s.str());
  }

  const int max_type = atom->get_properties()->max_type();
  FixPropertyGlobal *Y = NULL, *nu = NULL, *cr = NULL;
  if (kn_hertz_) {
    Y = static_cast<FixPropertyGlobal *>(modify->find_fix_property(
        "youngsModulus", "property/global", "peratomtype", max_type, 0, style, false));
    nu = static_cast<FixPropertyGlobal *>(modify->find_fix_property(
        "poissonsRatio", "property/global", "peratomtype", max_type, 0, style, false));
    if (!Y || !nu)
      die("kn", "'kn hertz' needs fix property/global youngsModulus and poissonsRatio "
                "(peratomtype); give 'kn <stiffness>' otherwise");
  }
  if (damping_style_ == DAMP_HERTZ) {
    cr = static_cast<FixPropertyGlobal *>(modify->find_fix_property(
        "coefficientRestitution", "property/global", "peratomtypepair", max_type, max_type, style, false));
    if (!cr)
      die("damping", "'damping hertz' needs fix property/global coefficientRestitution (peratomtypepair); "
                     "give 'damping off' or 'damping <c>' otherwise");
    if (!atom->rmass_flag) die("damping", "'damping hertz' needs per-atom masses (atom_style granular)");
  }

  if (cyl_) {
    if (stress_module_of(cyl_lo_id_, "cylinder") != cyl_lo_ || stress_module_of(cyl_hi_id_, "cylinder") != cyl_hi_)
      die("cylinder", "platen mesh '" + cyl_lo_id_ + "' or '" + cyl_hi_id_ + "' was replaced after this fix was defined");
  }
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    Wall &w = walls_[iw];
    FixMeshSurface *old = w.fix_mesh;
    lookup_wall(w, false);
    if (old != w.fix_mesh) die("wall", "mesh '" + w.mesh_id + "' was replaced after this fix was defined");
    if (!w.fix_mesh->contactHistory() || !w.fix_mesh->meshNeighlist())
      die("wall", "mesh '" + w.mesh_id + "' is not used by any fix wall/gran ... mesh");
    if (w.fix_mesh->triMesh()->nMove() > 1)
      die("wall", "mesh '" + w.mesh_id + "' is also moved by another fix (move/mesh?)");

    if (w.target_style == EQUAL_VAR) {
      w.target_ivar = input->variable->find(const_cast<char *>(w.target_var.c_str()));
      if (w.target_ivar < 0) die("target", "variable '" + w.target_var + "' does not exist");
      if (!input->variable->equalstyle(w.target_ivar))
        die("target", "variable '" + w.target_var + "' is not equal-style");
    }
    if (w.area_style == DISC_AREA) {
      Fix *af = modify->find_fix_id(w.area_fix_id.c_str());
      if (!af) die("area", "'area disc': no fix with ID '" + w.area_fix_id + "'");
      FixServoWallStress *sf = dynamic_cast<FixServoWallStress *>(af);
      if (!sf) die("area", "'area disc': fix '" + w.area_fix_id + "' is not a fix servo/wall/stress");
      if (!sf->cyl_) die("area", "'area disc': fix '" + w.area_fix_id + "' has no 'cylinder' (and no 'area sector' walls)");
      w.area_fix = sf;
    }
    if (w.area_style == EQUAL_VAR) {
      w.area_ivar = input->variable->find(const_cast<char *>(w.area_var.c_str()));
      if (w.area_ivar < 0) die("area", "variable '" + w.area_var + "' does not exist");
      if (!input->variable->equalstyle(w.area_ivar))
        die("area", "variable '" + w.area_var + "' is not equal-style");
    }

    if (kn_hertz_) {
      const int wt = w.fix_mesh->atomTypeWall();
      if (wt < 1 || wt > max_type) die("wall", "mesh '" + w.mesh_id + "' has an atom type outside the material table");
      const double Ew = Y->compute_vector(wt - 1), nuw = nu->compute_vector(wt - 1);
      w.E_star.assign(max_type, 0.0);
      for (int t = 1; t <= max_type; ++t)
        w.E_star[t - 1] = geomech::servo::effective_modulus(Y->compute_vector(t - 1), nu->compute_vector(t - 1), Ew, nuw);
      w.beta.assign(max_type, 0.0);
      if (cr)
        for (int t = 1; t <= max_type; ++t)
          w.beta[t - 1] = geomech::servo::beta_from_restitution(cr->compute_array(t - 1, wt - 1));
    }
  }
}

/* ---------------------------------------------------------------------- */

void FixServoWallStress::setup(int)
{
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    Wall &w = walls_[iw];
    w.pos = centroid_along(w, w.e_pos);
    w.sigma_target = eval_value(w.target_style, w.target_const, w.target_ivar, w.target_var, "target");
    if (!(w.sigma_target > 0.0) || !std::isfinite(w.sigma_target)) {
      std::ostringstream s;
      s << "target stress of wall '" << w.mesh_id << "' must be finite and > 0 (compression positive), got " << w.sigma_target;
      die("target", s.str());
    }
    set_mesh_velocity(w);
  }
}

/* ---------------------------------------------------------------------- */

double FixServoWallStress::eval_value(int style, double cval, int ivar, const std::string &, const char *)
{
  if (style == CONSTANT) return cval;
  modify->clearstep_compute();
  const double v = input->variable->compute_equal(ivar);
  modify->addstep_compute(update->ntimestep + 1);
  return v;
}

double FixServoWallStress::mesh_area(Wall &w)
{
  return w.fix_mesh->triMesh()->areaMeshGlobal();
}

/* ----------------------------------------------------------------------
   cylinder geometry: the reference points of the platen meshes lie on the cylinder axis; each
   sector's reference point starts on the axis, where the sector's arc has radius R0, and moves
   with the sector along its inward axis n_k (geomech::servo::cylinder_radius)
------------------------------------------------------------------------- */

MeshModuleStress *FixServoWallStress::stress_module_of(const std::string &mesh_id, const char *kw)
{
  Fix *f = modify->find_fix_id(mesh_id.c_str());
  if (!f) die(kw, "no fix with ID '" + mesh_id + "' (define the fix mesh/surface/stress first)");
  FixMeshSurface *fm = dynamic_cast<FixMeshSurface *>(f);
  if (!fm) die(kw, "fix '" + mesh_id + "' is not a fix mesh/surface");
  MeshModuleStress *ms = static_cast<MeshModuleStress *>(fm->get_module("stress"));
  if (!ms) die(kw, "mesh '" + mesh_id + "' needs the stress module (use fix mesh/surface/stress)");
  return ms;
}

void FixServoWallStress::ref_point(MeshModuleStress *ms, double *p)
{
  for (int k = 0; k < 3; ++k) p[k] = ms->compute_vector(6 + k);   // the mesh's reference point
}

bool FixServoWallStress::cylinder_radius(double &R)
{
  if (!cyl_) return false;
  double p_axis[3], p[3];
  ref_point(cyl_lo_, p_axis);
  double u_sum = 0.0;
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    if (walls_[iw].area_style != SECTOR_AREA) continue;
    ref_point(walls_[iw].stress, p);
    u_sum += geomech::servo::sector_outward_displacement(walls_[iw].n, p, p_axis);
  }
  R = geomech::servo::cylinder_radius(cyl_R0_, u_sum, n_sector_walls_);
  return true;
}

double FixServoWallStress::cylinder_height()
{
  double plo[3], phi[3], d[3];
  ref_point(cyl_lo_, plo);
  ref_point(cyl_hi_, phi);
  vectorSubtract3D(phi, plo, d);
  return vectorMag3D(d);
}

/* ----------------------------------------------------------------------
   centroid of all mesh nodes (owned elements), projected on e
------------------------------------------------------------------------- */

double FixServoWallStress::centroid_along(Wall &w, const double *e)
{
  TriMesh *mesh = w.fix_mesh->triMesh();
  const int nlocal = mesh->sizeLocal();
  const int nnodes = mesh->numNodes();
  double sum[4] = {0., 0., 0., 0.}, node[3];
  for (int i = 0; i < nlocal; ++i)
    for (int j = 0; j < nnodes; ++j) {
      mesh->node(i, j, node);
      sum[0] += node[0]; sum[1] += node[1]; sum[2] += node[2];
      sum[3] += 1.0;
    }
  double all[4];
  MPI_Allreduce(sum, all, 4, MPI_DOUBLE, MPI_SUM, world);
  if (all[3] <= 0.0) return 0.0;
  return (all[0] * e[0] + all[1] * e[1] + all[2] * e[2]) / all[3];
}

/* ----------------------------------------------------------------------
   local (this process's atoms) sums over the wall's contacts of the contact stiffness k_i
   (Hertz tangent stiffness 2 E* sqrt(R delta) at the current overlap, or the constant kn), of
   the normal dashpot and of k_i (v_i . n) (feed-forward); a particle touching several triangles
   of the mesh counts once, with its largest overlap
------------------------------------------------------------------------- */

void FixServoWallStress::contact_sums(Wall &w, long &n_overlap, double &k_sum, double &c_sum, double &kv_sum)
{
  const int nlocal = atom->nlocal;
  if (atom->nmax > nmax_) {
    memory->destroy(overlap_max_);
    nmax_ = atom->nmax;
    memory->create(overlap_max_, nmax_, "servo/wall/stress:overlap_max");
  }
  for (int i = 0; i < nlocal; ++i) overlap_max_[i] = 0.0;

  TriMesh *mesh = w.fix_mesh->triMesh();
  FixNeighlistMesh *nl = w.fix_mesh->meshNeighlist();
  double **x = atom->x;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int ntri = mesh->sizeLocal() + mesh->sizeGhost();
  double delta[3];
  for (int iTri = 0; iTri < ntri; ++iTri) {
    const std::vector<int> &cand = nl->get_contact_list(iTri);
    for (size_t c = 0; c < cand.size(); ++c) {
      const int ip = cand[c];
      if (ip >= nlocal || !(mask[ip] & groupbit)) continue;
      int barysign = -1;
      const double dn = mesh->resolveTriSphereContact(ip, iTri, radius[ip], x[ip], delta, barysign);
      if (dn < 0.0 && -dn > overlap_max_[ip]) overlap_max_[ip] = -dn;
    }
  }
  double ks = 0.0, cs = 0.0, kvs = 0.0;
  long n = 0;
  int *type = atom->type;
  double *rmass = atom->rmass;
  double **v = atom->v;
  const bool damp = damping_style_ == DAMP_HERTZ;
  for (int i = 0; i < nlocal; ++i) {
    if (overlap_max_[i] <= 0.0) continue;
    const double k = kn_hertz_ ?
        geomech::servo::hertz_tangent_stiffness(w.E_star[type[i] - 1], radius[i], overlap_max_[i]) : kn_const_;
    ks += k;
    if (damp) cs += geomech::servo::hertz_damping(w.beta[type[i] - 1], k, rmass[i]);
    if (feedforward_) kvs += k * vectorDot3D(v[i], w.n);
    ++n;
  }
  k_sum = ks;
  c_sum = cs;
  kv_sum = kvs;
  n_overlap = n;
}

/* ---------------------------------------------------------------------- */

void FixServoWallStress::set_mesh_velocity(Wall &w)
{
  set_mesh_velocity(w, w.v_in);
}

void FixServoWallStress::set_mesh_velocity(Wall &w, double v_inward)
{
  TriMesh *mesh = w.fix_mesh->triMesh();
  MultiVectorContainer<double,3,3> *v = mesh->prop().getElementProperty<MultiVectorContainer<double,3,3> >("v");
  if (!v) return;
  double vel[3];
  vectorScalarMult3D(w.n, v_inward, vel);
  const int nall = mesh->size();
  const int nnodes = mesh->numNodes();
  for (int i = 0; i < nall; ++i)
    for (int j = 0; j < nnodes; ++j) v->set(i, j, vel);
}

/* ----------------------------------------------------------------------
   move every wall by the velocity decided at the end of the previous step
------------------------------------------------------------------------- */

void FixServoWallStress::initial_integrate(int)
{
  const double dt = update->dt;
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    Wall &w = walls_[iw];
    double dx[3];
    vectorScalarMult3D(w.n, w.v_in * dt, dx);
    w.fix_mesh->triMesh()->move(dx);
    w.disp_in += w.v_in * dt;
    w.pos += vectorDot3D(dx, w.e_pos);
    w.v_applied = w.v_in;
    set_mesh_velocity(w);
  }
}

/* ----------------------------------------------------------------------
   measure and decide the next velocity (the stress module has summed the mesh force
   over all processes in its final_integrate)
------------------------------------------------------------------------- */

void FixServoWallStress::end_of_step()
{
  const double dt = update->dt;
  const int nw = static_cast<int>(walls_.size());
  // per wall: contacts with overlap (history), overlaps found, stiffness sum, dashpot sum,
  // stiffness-weighted inward particle velocity sum (feed-forward)
  const int NRED = 5;
  std::vector<double> loc(NRED * nw, 0.0), all(NRED * nw, 0.0);

  double a_sector = 0.0;
  if (cyl_) {
    double R = 0.0;
    cylinder_radius(R);
    a_sector = geomech::servo::sector_area(R, n_sector_walls_, cylinder_height());
  }

  for (int iw = 0; iw < nw; ++iw) {
    Wall &w = walls_[iw];

    w.sigma_target = eval_value(w.target_style, w.target_const, w.target_ivar, w.target_var, "target");
    if (!(w.sigma_target > 0.0) || !std::isfinite(w.sigma_target)) {
      std::ostringstream s;
      s << "target stress of wall '" << w.mesh_id << "' must be finite and > 0 (compression positive), got "
        << w.sigma_target << " at step " << update->ntimestep;
      die("target", s.str());
    }
    if (w.area_style == MESH_AREA) w.area = mesh_area(w);
    else if (w.area_style == SECTOR_AREA) w.area = a_sector;
    else if (w.area_style == DISC_AREA) {
      double R = 0.0;
      w.area_fix->cylinder_radius(R);
      w.area = geomech::servo::disc_area(R);
    } else w.area = eval_value(w.area_style, w.area_const, w.area_ivar, w.area_var, "area");
    if (!(w.area > 0.0) || !std::isfinite(w.area)) {
      std::ostringstream s;
      s << "area of wall '" << w.mesh_id << "' must be > 0, got " << w.area << " at step " << update->ntimestep;
      die("area", s.str());
    }

    int n_intersect = 0;
    w.fix_mesh->contactHistory()->n_contacts(groupbit, n_intersect);
    loc[NRED * iw] = n_intersect;
    if (kn_hertz_ || feedforward_) {
      long n_ov = 0;
      double ks = 0.0, cs = 0.0, kvs = 0.0;
      contact_sums(w, n_ov, ks, cs, kvs);
      loc[NRED * iw + 1] = static_cast<double>(n_ov);
      loc[NRED * iw + 2] = ks;
      loc[NRED * iw + 3] = cs;
      loc[NRED * iw + 4] = kvs;
    }
  }
  MPI_Allreduce(&loc[0], &all[0], NRED * nw, MPI_DOUBLE, MPI_SUM, world);

  for (int iw = 0; iw < nw; ++iw) {
    Wall &w = walls_[iw];
    const double *f = w.stress->f_total_ptr();
    w.sigma_meas = -vectorDot3D(f, w.n) / w.area + 0.0;  // + 0.0: no "-0" in the output
    const long nc_all = static_cast<long>(all[NRED * iw] + 0.5);
    const double n_ov = all[NRED * iw + 1];
    w.n_contacts = static_cast<double>(nc_all);

    double ksum = 0.0, csum = 0.0;
    w.kn_mean = w.cn_mean = 0.0;
    if (nc_all > 0) {
      if (kn_hertz_) {
        if (n_ov > 0.0) {
          w.kn_mean = all[NRED * iw + 2] / n_ov;
          w.cn_mean = all[NRED * iw + 3] / n_ov;
        }
      } else {
        w.kn_mean = kn_const_;
      }
      if (damping_style_ == DAMP_CONSTANT) w.cn_mean = cn_const_;
      ksum = w.kn_mean * nc_all;
      csum = w.cn_mean * nc_all;
    }

    w.v_ff = (feedforward_ && n_ov > 0.0 && all[NRED * iw + 2] > 0.0) ?
        all[NRED * iw + 4] / all[NRED * iw + 2] : 0.0;
    // the control law (Eq. 6-9 with the feed-forward and PI extensions): servo_kernel.h
    const geomech::servo::Law law = {alpha_, vmax_, feedforward_, tau_i_};
    const geomech::servo::Measurement m = {w.area, ksum, csum, dt, w.sigma_meas, w.sigma_target, w.v_ff, nc_all};
    w.v_in = geomech::servo::command_velocity(law, m, w.ierr);

    if (nc_all == 0 && !w.warned_no_contact) {
      if (comm->me == 0) {
        std::ostringstream s;
        s << "Fix servo/wall/stress (id " << id << "): wall '" << w.mesh_id
          << "' has no contacts (Nc = 0) at step " << update->ntimestep
          << ": moving at vmax towards the specimen";
        error->warning(FLERR, s.str().c_str());
      }
      w.warned_no_contact = 1;
    }
  }
}

/* ----------------------------------------------------------------------
   fix_modify ID target <mesh-ID|all> <stress|v_name>: a new target between runs (the fix's
   state -- velocity, displacement, integral -- is kept, unlike a redefinition of the fix)
------------------------------------------------------------------------- */

int FixServoWallStress::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "target") != 0) return 0;
  if (narg < 3) die("target", "fix_modify expects 'target <mesh-ID|all> <stress|v_name>', got fewer than 2 values");
  const std::string which = arg[1];
  const char *val = arg[2];
  int style = CONSTANT;
  double c = 0.0;
  std::string var;
  if (strncmp(val, "v_", 2) == 0) {
    style = EQUAL_VAR;
    var = &val[2];
    if (var.empty()) die("target", "fix_modify: empty variable name in 'v_'");
  } else {
    if (!geomech::parse::to_double(val, c))
      die("target", std::string("fix_modify: expects a finite number or v_name, got '") + val + "'");
    if (!(c > 0.0))
      die("target", std::string("fix_modify: target stress must be > 0 (compression positive), got ") + val);
  }
  bool found = false;
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    Wall &w = walls_[iw];
    if (which != "all" && w.mesh_id != which) continue;
    found = true;
    w.target_style = style;
    w.target_const = c;
    w.target_var = var;
    w.target_ivar = -1;        // looked up again in init()
  }
  if (!found) die("target", "fix_modify: '" + which + "' is not a wall of this fix (nor 'all')");
  return 3;
}

/* ----------------------------------------------------------------------
   per wall w (0-based), entries 8w+1 .. 8w+8 of f_ID[]:
   sigma_measured, sigma_target, inward velocity, Nc, position, kn_w, area, cn_w;
   with 'feedforward contacts' entry 8 nwalls + w + 1 is v_ff of wall w
------------------------------------------------------------------------- */

double FixServoWallStress::compute_vector(int n)
{
  const int nw = static_cast<int>(walls_.size());
  if (n >= N_OUT_PER_WALL * nw) {
    const int jw = n - N_OUT_PER_WALL * nw;
    return (jw >= 0 && jw < nw) ? walls_[jw].v_ff : 0.0;
  }
  const int iw = n / N_OUT_PER_WALL;
  if (iw < 0 || iw >= static_cast<int>(walls_.size())) return 0.0;
  const Wall &w = walls_[iw];
  switch (n % N_OUT_PER_WALL) {
    case 0: return w.sigma_meas;
    case 1: return w.sigma_target;
    case 2: return w.v_in;
    case 3: return w.n_contacts;
    case 4: return w.pos;
    case 5: return w.kn_mean;
    case 6: return w.area;
    case 7: return w.cn_mean;
  }
  return 0.0;
}

/* ----------------------------------------------------------------------
   restart: the mesh geometry is restored by fix mesh/surface itself; this fix stores
   per wall the inward velocity, the accumulated displacement, the warning flag, the error
   integral and the velocity of the last move (set on the mesh in post_create, before the
   setup force evaluation: a resumed run continues bit for bit)
------------------------------------------------------------------------- */

void FixServoWallStress::write_restart(FILE *fp)
{
  const int n = 1 + RESTART_PER_WALL * static_cast<int>(walls_.size());
  std::vector<double> list(n);
  int m = 0;
  list[m++] = -(RESTART_LAYOUT3 + static_cast<double>(walls_.size()));
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    list[m++] = walls_[iw].v_in;
    list[m++] = walls_[iw].disp_in;
    list[m++] = walls_[iw].warned_no_contact;
    list[m++] = walls_[iw].ierr;
    list[m++] = walls_[iw].v_applied;
  }
  if (comm->me == 0) {
    const int size = n * static_cast<int>(sizeof(double));
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&list[0], sizeof(double), n, fp);
  }
}

void FixServoWallStress::restart(char *buf)
{
  const double *list = reinterpret_cast<const double *>(buf);
  int m = 0;
  const double head = list[m++];
  const bool v1 = head > 0.0;                        // written before the integral term existed
  const bool v3 = head <= -RESTART_LAYOUT3;          // with the velocity of the last move
  const int nw = static_cast<int>(fabs(head) - (v3 ? RESTART_LAYOUT3 : 0.0) + 0.5);
  if (nw != static_cast<int>(walls_.size())) {
    std::ostringstream s;
    s << "restart file holds " << nw << " walls, the command lists " << walls_.size();
    die("wall", s.str());
  }
  for (int iw = 0; iw < nw; ++iw) {
    walls_[iw].v_in = list[m++];
    walls_[iw].disp_in = list[m++];
    walls_[iw].warned_no_contact = static_cast<int>(list[m++]);
    walls_[iw].ierr = v1 ? 0.0 : list[m++];
    walls_[iw].v_applied = v3 ? list[m++] : walls_[iw].v_in;
  }
  restarted_ = true;
}
