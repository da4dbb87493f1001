/* ----------------------------------------------------------------------
   geomech src_ext for LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)

   fix membrane/flexible: flexible (rubber) membrane around a cylindrical triaxial specimen.
   A triangulated cylinder mantle of constant-strain membrane elements (St. Venant-Kirchhoff,
   plane stress) whose nodes the fix owns and integrates (replicated on every process); the
   specimen particles of the fix group touch the triangles (sphere-triangle contact, frictionless
   linear spring-dashpot); the end rings follow the z of two platen meshes; the confining
   pressure is a follower load on the deformed triangles; the enclosed volume (seed 001
   Eq. 10-16) is a global output. See src_ext/doc/fix_membrane_flexible.txt and
   src_ext/kernels/membrane_kernel.h.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(membrane/flexible,FixMembraneFlexible)

#else

#ifndef LMP_FIX_MEMBRANE_FLEXIBLE_H
#define LMP_FIX_MEMBRANE_FLEXIBLE_H

#include "fix.h"
#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixMembraneFlexible : public Fix {
 public:
  FixMembraneFlexible(class LAMMPS *, int, char **);
  ~FixMembraneFlexible();

  int setmask();
  void init();
  void setup(int);
  void initial_integrate(int);
  void post_force(int);
  void final_integrate();
  void end_of_step();
  void reset_dt();
  double compute_scalar();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);
  double memory_usage();

  // global vector entries (1-based in the input script, see the doc page)
  enum Out {
    OUT_VOLUME = 0, OUT_VOLSTRAIN, OUT_AREA, OUT_PRESSURE_FORCE, OUT_PRESSURE, OUT_HEIGHT,
    OUT_RADIUS_EQ, OUT_RADIUS_MAX, OUT_RADIUS_MIN, OUT_FZ_BOTTOM, OUT_FZ_TOP, OUT_NCONTACT,
    OUT_CONTACT_FORCE, OUT_OVERLAP_MAX, OUT_NOUTSIDE, OUT_NODE_PRESSURE_FORCE, OUT_ENERGY,
    OUT_HOOP_MID, N_OUT
  };

 private:
  enum Ends { ENDS_FIXED, ENDS_FREE };

  // parameters
  double E_, nu_, t_, rho_;
  double R0_, cx_, cy_;
  int nseg_, nz_;
  bool nseg_given_, nz_given_;
  double kn_, zeta_, alpha_;
  bool kn_from_radius_;
  int ends_;
  bool wrinkling_;
  std::string platen_id_[2];     // bottom, top fix mesh/surface IDs ("" = none)
  bool have_platens_;
  double zlo_cmd_, zhi_cmd_;     // explicit end heights when there are no platens
  bool have_zlo_, have_zhi_;
  double p_const_;
  std::string p_var_;
  int p_ivar_;
  bool have_pressure_;
  int vtk_every_;
  std::string vtk_prefix_;

  // mesh (replicated on every process)
  int nn_, ntri_;
  std::vector<int> tri_;
  std::vector<double> X0_, x_, v_, f_, m_, fc_;
  std::vector<double> ref_area0_, ref_dN_;       // per triangle: area0, 6 gradients
  std::vector<char> fixed_xy_, fixed_z_;         // per node constraints
  double ring_z0_[2], platen_z0_[2], platen_z_[2], platen_zprev_[2];
  double V0_;
  bool V0_set_;
  bool restarted_;
  bool checked_closed_;

  // search bins in (theta, z), rebuilt every step
  int nbt_, nbz_;
  double bz_lo_, bz_h_;
  std::vector<int> bin_start_, bin_list_, stamp_, range_, fill_;
  std::vector<double> node_th_, node_r_, fp_;
  // per triangle, rebuilt with the bins: bounding box (lo xyz, hi xyz), angular range
  // (start, span) about the axis, inner radius; per z row of bins: smallest inner radius
  std::vector<double> tri_box_, tri_th_, zrow_rin_;
  int stamp_now_;
  double r_inner_;

  // outputs
  double out_[N_OUT];

  void die(const char *kw, const std::string &msg);
  double parse_double(const char *kw, int iarg, int narg, char **arg);
  int parse_int(const char *kw, int iarg, int narg, char **arg);
  class FixMeshSurface *platen_fix(int which);
  void read_platens(double *z);
  void build_reference();
  void reference_data();
  void place_rings();
  void build_bins();
  void contacts(long &nout);
  void membrane_forces();
  void integrate_half(bool positions);
  void compute_outputs(long nout);
  void write_vtk();
  double pressure_now();
  void check_stability();
};

}  // namespace LAMMPS_NS

#endif
#endif
