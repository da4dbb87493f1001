/* ----------------------------------------------------------------------
   geomech-dem extension of LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)

   fix parallel/bond -- control and bookkeeping of the parallel bonds of
   "pair_style gran ... cohesion parallel/bond" (src_ext/cohesion_model_parallel_bond.h):
     * when and between which atoms bonds are created (group, gap, step, seed),
     * the creep clock hook: the physical creep time increment applied to the bond
       degradation laws in a force evaluation (keyword creep_dt, or add_creep_increment()),
     * the crack log (file) and running counts for thermo (global vector),
     * the break events as a local array for dump local (keyword local_every N): each rank
       lists the breaks it detected in the N steps that end at the current multiple of N.
   Documentation: src_ext/doc/fix_parallel_bond.txt
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(parallel/bond,FixParallelBond)

#else

#ifndef LMP_FIX_PARALLEL_BOND_H
#define LMP_FIX_PARALLEL_BOND_H

#include "fix.h"
#include "update.h"
#include <vector>
#include <cstdio>

namespace LAMMPS_NS {

class FixParallelBond : public Fix {
 public:
  FixParallelBond(class LAMMPS *, int, char **);
  ~FixParallelBond();
  int setmask();
  void init();
  void setup_pre_force(int);
  void setup(int);
  void pre_force(int);
  void end_of_step();
  double compute_scalar();
  double compute_vector(int);
  void write_restart(FILE *);
  double memory_usage();
  void restart(char *);

  // ---- hooks used by the cohesion model (called on every rank inside the pair loop) ----
  bool create_now() const { return create_step_ >= 0 && update->ntimestep == create_step_; }
  double gap() const { return gap_; }
  long seed() const { return seed_; }
  int bond_groupbit() const { return groupbit; }
  double creep_dt_now() const { return creep_dt_now_; }   // creep increment of this force evaluation
  double creep_time_now() const { return creep_time_ + creep_dt_now_; }  // creep time at its end
  double creep_fraction() const { return creep_fraction_; }
  void begin_pass();
  // an intact bond, counted once over all ranks (inline: called once per bond and step)
  void note_bond(double max_creep_dt) {
    ++pass_intact_;
    if (max_creep_dt < pass_min_dt_) pass_min_dt_ = max_creep_dt;
  }
  void note_intact() { ++pass_intact_; }   // the same for a bond that does not degrade
  // a creep law other than a bond's (tangential_model burgers) bounds the safe increment too
  void note_creep_limit(double max_creep_dt) {
    if (max_creep_dt < pass_min_dt_) pass_min_dt_ = max_creep_dt;
  }
  void note_created() { ++pass_created_; }
  // a break, counted once over all ranks: mode 1 tensile, 2 shear
  void record_break(int mode, int tag_i, int tag_j, const double *xc, double sigma, double tau,
                    double sigma_c, double tau_c);

  // ---- public creep clock API: add a creep time increment [s] to the NEXT force evaluation ----
  void add_creep_increment(double dt) { pending_creep_dt_ += dt; }

 private:
  void reduce_and_log();

  long seed_;
  double gap_;
  long create_step_;            // -1: never
  double creep_dt_const_;
  char *creep_dt_var_;
  int creep_dt_ivar_;
  double creep_fraction_;
  char *logname_;
  FILE *logfp_;

  double creep_time_;           // accumulated physical creep time [s]
  double creep_dt_now_;
  double pending_creep_dt_;

  // counters (global, after reduction)
  double n_tensile_, n_shear_, n_created_, n_intact_, max_creep_dt_;
  // this pass, this rank
  long pass_intact_, pass_created_;
  double pass_min_dt_;
  std::vector<double> breaks_;  // NREC doubles per local break record since last reduction

  // local output (dump local): breaks detected on this rank in the current window of
  // local_every_ steps, and the rows published at the end of the last window
  void publish_local();
  void publish_rows();
  int local_every_;             // 0: no local output
  std::vector<double> window_;          // NREC doubles per record, current window
  std::vector<double> published_;       // NREC doubles per record, last published window
  std::vector<double *> published_rows_;
  long published_step_;
};

}

#endif
#endif
