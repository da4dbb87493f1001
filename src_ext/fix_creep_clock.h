/* ----------------------------------------------------------------------
   geomech-dem extension of LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)

   fix creep/clock -- physical creep time decoupled from the mechanical DEM step
   (two-loop scheme): cycle mechanically until the assembly is quasi-static (unbalanced-
   force ratio below a tolerance, or a step cap), then advance the creep time of the bonds
   of a fix parallel/bond by one increment Δt_creep (adaptive: no bond loses more than a
   fraction f of its diameter / strength; or a fixed degradation step), re-equilibrate,
   repeat until the stage duration is reached. The fix then reports "done" (scalar = 1) and
   stops advancing; a deck loop reads it (run N pre no post no + if ... jump).
   Documentation: src_ext/doc/fix_creep_clock.txt
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(creep/clock,FixCreepClock)

#else

#ifndef LMP_FIX_CREEP_CLOCK_H
#define LMP_FIX_CREEP_CLOCK_H

#include "fix.h"

namespace LAMMPS_NS {

class FixCreepClock : public Fix {
 public:
  FixCreepClock(class LAMMPS *, int, char **);
  ~FixCreepClock();
  int setmask();
  void init();
  void setup(int);
  void end_of_step();
  double compute_scalar();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);

  // read-only state for other code (e.g. further time-dependent models)
  double stage_time() const { return stage_time_; }   // creep time elapsed in this stage [s]
  double last_increment() const { return last_dt_; }  // last Δt_creep [s]
  bool done() const { return done_; }

 private:
  double unbalanced_ratio();                 // collective
  double next_increment(double remaining);   // Δt_creep for the next increment [s]
  void progress_line(const char *what);
  void finish(const char *why);

  char *bond_id_;
  class FixParallelBond *pb_;
  class PairGran *pair_;

  // parameters
  double duration_;          // stage duration [s]
  bool in_hours_;            // the duration was given in hours (progress lines print hours anyway)
  double fraction_;          // max relative change per increment (< 0: the bond fix's creep_fraction)
  double fixed_step_;        // > 0: fixed degradation step [s]
  double dt_max_;            // > 0: cap of the adaptive increment [s]
  double tol_;               // unbalanced-force ratio tolerance
  int every_;                // steps between ratio checks (and contact-force stores)
  long max_steps_;           // step cap of one equilibration
  bool stop_at_break_;       // end the stage at the first bond break of the stage
  int progress_every_;       // progress line every N increments (0: none)

  // state
  double stage_time_;        // creep time of this stage [s]
  double last_dt_;
  long n_incr_;
  long n_capped_;            // increments taken at the step cap (not quasi-static)
  long steps_since_;         // mechanical steps since the last increment
  long n_steps_;             // mechanical steps in this stage
  double ratio_;             // last unbalanced-force ratio
  bool done_;
  double breaks_at_start_;
  double pb_time_at_start_;
  bool start_known_;
  bool warned_time_, warned_nobonds_;
};

}

#endif
#endif
