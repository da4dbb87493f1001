/* ----------------------------------------------------------------------
   geomech src_ext for LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)

   fix servo/wall/stress: stress servo for one or more mesh walls
   (fix mesh/surface/stress + fix wall/gran ... mesh). The inward wall velocity
   follows seed 001 Eq. 6-9 with the automatic gain G = alpha*A/(kn_w*Nc*dt);
   see src_ext/doc/fix_servo_wall_stress.md and src_ext/kernels/servo_kernel.h.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(servo/wall/stress,FixServoWallStress)

#else

#ifndef LMP_FIX_SERVO_WALL_STRESS_H
#define LMP_FIX_SERVO_WALL_STRESS_H

#include "fix.h"
#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixServoWallStress : public Fix {
 public:
  FixServoWallStress(class LAMMPS *, int, char **);
  ~FixServoWallStress();

  int setmask();
  void post_create();
  void pre_delete(bool unfixflag);
  void init();
  void setup(int);
  void initial_integrate(int);
  void end_of_step();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);
  int modify_param(int, char **);

  // cylinder geometry ('cylinder R0 lo hi' + walls with 'area sector'): current mantle radius
  // R = R0 + mean outward displacement of the sector walls, from the meshes' reference points now
  // (false if this fix has no cylinder); used by 'area disc <this-ID>' of another servo fix
  bool cylinder_radius(double &R);

  // number of global-vector entries per wall (see doc: sigma, target, v, Nc, pos, kn, area, cn);
  // with 'feedforward contacts' nwalls further entries follow (v_ff of each wall)
  static const int N_OUT_PER_WALL = 8;

 private:
  enum ValueStyle { CONSTANT, EQUAL_VAR, MESH_AREA, SECTOR_AREA, DISC_AREA };
  enum DampingStyle { DAMP_HERTZ, DAMP_OFF, DAMP_CONSTANT };

  struct Wall {
    std::string mesh_id;
    class FixMeshSurface *fix_mesh;
    class MeshModuleStress *stress;
    double n[3];            // inward unit normal (direction of compression)
    double e_pos[3];        // unit axis for the reported position (largest component > 0)
    int target_style;       // CONSTANT or EQUAL_VAR
    double target_const;
    std::string target_var;
    int target_ivar;
    int area_style;         // CONSTANT, EQUAL_VAR, MESH_AREA, SECTOR_AREA or DISC_AREA
    std::string area_fix_id;  // DISC_AREA: servo fix whose cylinder radius gives pi R^2
    FixServoWallStress *area_fix;
    double area_const;
    std::string area_var;
    int area_ivar;
    std::vector<double> E_star;  // per particle type (index type-1), Hertz option
    std::vector<double> beta;    // per particle type, |beta| of the particle-wall restitution
    // state
    double v_in;            // inward velocity for the next step (restart)
    double v_applied;       // velocity of the last move, held by the mesh's "v" property until the
                            // next initial_integrate (restart: the contact law of the setup force
                            // evaluation after read_restart sees it, as a continued run does)
    double disp_in;         // accumulated inward displacement (restart)
    double pos;             // centroid position along e_pos
    double sigma_meas, sigma_target, area, kn_mean, cn_mean;
    double n_contacts;
    double v_ff;            // feed-forward velocity (stiffness-weighted mean inward particle velocity)
    double ierr;            // time integral of the stress error (integral term; restart)
    int warned_no_contact;  // warning about Nc = 0 already issued (restart)
    bool registered;        // this fix registered a translation on the mesh
  };

  std::vector<Wall> walls_;
  double alpha_;
  double vmax_;
  bool kn_hertz_;
  double kn_const_;
  int damping_style_;       // DAMP_HERTZ, DAMP_OFF or DAMP_CONSTANT
  bool damping_given_;
  double cn_const_;
  bool feedforward_;        // 'feedforward contacts': v_in = v_ff + G (sigma_target - sigma_meas)
  double tau_i_;            // 'integral T': v_in += G I / T, I = time integral of the error (0 = off)
  double *overlap_max_;     // per-atom scratch: largest overlap with the current wall
  int nmax_;
  bool restarted_;
  // 'cylinder R0 lo-mesh hi-mesh'
  bool cyl_;
  double cyl_R0_;
  std::string cyl_lo_id_, cyl_hi_id_;
  class MeshModuleStress *cyl_lo_, *cyl_hi_;
  int n_sector_walls_;

  class MeshModuleStress *stress_module_of(const std::string &mesh_id, const char *kw);
  void ref_point(class MeshModuleStress *ms, double *p);
  double cylinder_height();

  void parse_wall(int &iarg, int narg, char **arg);
  double parse_number(const char *kw, const char *str);
  double parse_positive(const char *kw, const char *str);
  void lookup_wall(Wall &w, bool in_constructor);
  double eval_value(int style, double cval, int ivar, const std::string &name, const char *kw);
  double mesh_area(Wall &w);
  double centroid_along(Wall &w, const double *e);
  void contact_sums(Wall &w, long &n_overlap, double &k_sum, double &c_sum, double &kv_sum);
  void set_mesh_velocity(Wall &w);
  void set_mesh_velocity(Wall &w, double v_inward);
  void die(const char *kw, const std::string &msg);
};

}  // namespace LAMMPS_NS

#endif
#endif
