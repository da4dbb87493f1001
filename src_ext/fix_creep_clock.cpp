/* ----------------------------------------------------------------------
   geomech-dem extension of LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)
   fix creep/clock: see fix_creep_clock.h and src_ext/doc/fix_creep_clock.txt
------------------------------------------------------------------------- */

#include "fix_creep_clock.h"
#include "fix_parallel_bond.h"
#include "fix_contact_property_atom.h"
#include "fix_property_global.h"
#include "pair_gran.h"
#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "update.h"
#include "ext_parse.h"
#include <mpi.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const double kSecondsPerHour = 3600.0;
// global vector (1-based for thermo):
//  1 stage creep time [s]   2 stage creep time [h]   3 last Δt_creep [s]   4 increments
//  5 unbalanced-force ratio 6 done (0/1)             7 steps since the last increment
//  8 bond breaks in this stage                        9 increments taken at the step cap
// 10 mechanical steps of this stage (until done)
const int NVEC = 10;
const double kDefaultTol = 1e-3;           // unbalanced-force ratio
const int kDefaultEvery = 10;              // steps between ratio checks
const long kDefaultMaxSteps = 20000;       // step cap of one equilibration
// the bond fix reports 1.8e308 when no bond degrades; anything above this is "unlimited"
const double kUnlimitedSafeDt = 1e300;
// the stage is complete when less than this fraction of the duration is left (round-off)
const double kStageEndRelTol = 1e-12;
// creep time of the bond fix and of this clock may differ by this relative amount (round-off)
const double kTimeConsistencyRelTol = 1e-9;
const int NRESTART = 9;

std::string msg(const char *fmt, const char *a = "", double v = 0.0)
{
  char buf[400];
  snprintf(buf, sizeof(buf), fmt, a, v);
  return std::string(buf);
}
}

FixCreepClock::FixCreepClock(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg),
  bond_id_(NULL), pb_(NULL), pair_(NULL),
  duration_(-1.0), in_hours_(false), fraction_(-1.0), fixed_step_(0.0), dt_max_(0.0),
  tol_(kDefaultTol), every_(kDefaultEvery), max_steps_(kDefaultMaxSteps),
  stop_at_break_(false), progress_every_(0),
  stage_time_(0.0), last_dt_(0.0), n_incr_(0), n_capped_(0), steps_since_(0), n_steps_(0),
  ratio_(-1.0), done_(false), breaks_at_start_(0.0), pb_time_at_start_(0.0),
  start_known_(false), warned_time_(false), warned_nobonds_(false)
{
  const geomech::parse::Args args(error, "fix creep/clock");
  int iarg = 3;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    const char *val = args.value(iarg, narg, arg);
    const std::string got = std::string(", got '") + val + "'";
    if (strcmp(kw, "bond") == 0) {
      delete [] bond_id_;
      bond_id_ = new char[strlen(val) + 1];
      strcpy(bond_id_, val);
      iarg += 2;
    } else if (strcmp(kw, "duration") == 0) {
      duration_ = args.real(kw, val, "a stage length and a unit (hours or seconds)");
      const char *unit = args.value(iarg, narg, arg, 1, "a unit (hours or seconds) after the length");
      if (strcmp(unit, "hours") == 0 || strcmp(unit, "h") == 0) {
        in_hours_ = true;
      } else if (strcmp(unit, "seconds") == 0 || strcmp(unit, "s") == 0) {
        in_hours_ = false;
      } else {
        args.fail(kw, std::string("unit must be hours or seconds, got '") + unit + "'");
      }
      if (!(duration_ > 0.0)) args.fail(kw, "must be > 0" + got);
      if (in_hours_) duration_ *= kSecondsPerHour;
      if (!std::isfinite(duration_)) args.fail(kw, "must be finite" + got);
      iarg += 3;
    } else if (strcmp(kw, "fraction") == 0) {
      fraction_ = args.real(kw, val, "a fraction in (0,1)");
      if (!(fraction_ > 0.0 && fraction_ < 1.0)) args.fail(kw, "must be in (0,1)" + got);
      iarg += 2;
    } else if (strcmp(kw, "step") == 0) {
      fixed_step_ = args.real(kw, val, "a creep time increment [s]");
      if (!(fixed_step_ > 0.0)) args.fail(kw, "must be > 0 [s]" + got);
      iarg += 2;
    } else if (strcmp(kw, "dt_max") == 0) {
      dt_max_ = args.real(kw, val, "a creep time increment [s]");
      if (!(dt_max_ > 0.0)) args.fail(kw, "must be > 0 [s]" + got);
      iarg += 2;
    } else if (strcmp(kw, "tol") == 0) {
      tol_ = args.real(kw, val, "an unbalanced-force ratio in (0,1)");
      if (!(tol_ > 0.0 && tol_ < 1.0)) args.fail(kw, "(unbalanced-force ratio) must be in (0,1)" + got);
      iarg += 2;
    } else if (strcmp(kw, "every") == 0) {
      every_ = args.int_value(kw, val, "a number of steps");
      if (every_ < 1) args.fail(kw, "must be >= 1" + got);
      iarg += 2;
    } else if (strcmp(kw, "max_steps") == 0) {
      max_steps_ = args.integer(kw, val, "a number of steps");
      if (max_steps_ < 1) args.fail(kw, "must be >= 1" + got);
      iarg += 2;
    } else if (strcmp(kw, "stop_at_break") == 0) {
      stop_at_break_ = args.yes_no(kw, val);
      iarg += 2;
    } else if (strcmp(kw, "progress") == 0) {
      progress_every_ = args.int_value(kw, val, "a number of increments");
      if (progress_every_ < 0) args.fail(kw, "must be >= 0" + got);
      iarg += 2;
    } else {
      args.fail_command(std::string("unknown keyword ") + kw);
    }
  }
  if (!bond_id_) args.fail_command("keyword bond (ID of the fix parallel/bond) is required");
  if (duration_ < 0.0) args.fail_command("keyword duration (stage length, hours or seconds) is required");
  if (fixed_step_ > 0.0 && (fraction_ > 0.0 || dt_max_ > 0.0))
    args.fail_command("keyword step (fixed increment) excludes fraction and dt_max (adaptive increment)");
  if (max_steps_ < every_) args.fail_command("keyword max_steps must be >= every");

  int ifix = modify->find_fix(bond_id_);
  if (ifix < 0)
    error->fix_error(FLERR, this, msg("keyword bond: no fix with ID %s (define the fix parallel/bond first)", bond_id_).c_str());
  if (strcmp(modify->fix[ifix]->style, "parallel/bond") != 0)
    error->fix_error(FLERR, this, msg("keyword bond: fix %s is not of style parallel/bond", bond_id_).c_str());
  pb_ = static_cast<FixParallelBond *>(modify->fix[ifix]);
  breaks_at_start_ = pb_->compute_scalar();
  pb_time_at_start_ = pb_->compute_vector(3);
  start_known_ = true;

  pair_ = static_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pair_) error->fix_error(FLERR, this, "needs pair_style gran (define it before this fix)");
  // the pair stores every contact force every N steps (fix "contactforces"): the denominator
  // of the unbalanced-force ratio
  pair_->do_store_contact_forces_every(every_);

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = NVEC;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  restart_global = 1;
  nevery = 1;
}

FixCreepClock::~FixCreepClock()
{
  delete [] bond_id_;
}

int FixCreepClock::setmask()
{
  return END_OF_STEP;
}

void FixCreepClock::init()
{
  int ifix = modify->find_fix(bond_id_);
  if (ifix < 0 || strcmp(modify->fix[ifix]->style, "parallel/bond") != 0)
    error->fix_error(FLERR, this, msg("keyword bond: fix parallel/bond %s no longer exists", bond_id_).c_str());
  pb_ = static_cast<FixParallelBond *>(modify->fix[ifix]);
  int me = modify->find_fix(id);
  if (me < ifix)
    error->fix_error(FLERR, this, "must be defined after its fix parallel/bond (it reads the bond fix's per-step values)");
  if (modify->n_fixes_style("creep/clock") > 1)
    error->fix_error(FLERR, this, "only one fix creep/clock may be defined at a time");

  // time-dependent bonds: some type pair must have pbDegradation > 0
  const int nt = atom->ntypes;
  FixPropertyGlobal *deg = static_cast<FixPropertyGlobal *>(
      modify->find_fix_property("pbDegradation", "property/global", "peratomtypepair", nt, nt, style, false));
  bool any = false;
  if (deg)
    for (int a = 0; a < nt; ++a)
      for (int b = 0; b < nt; ++b)
        if (deg->compute_array(a, b) > 0.0) any = true;
  pair_ = static_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pair_) error->fix_error(FLERR, this, "needs pair_style gran");
  // contact creep in creep time: tangential_model burgers moves its dashpots by the increments
  if (!any && !pair_->contact_match("tangential", "burgers"))
    error->fix_error(FLERR, this, msg("keyword bond: nothing creeps in creep time: the bonds of fix %s "
                                      "are not time-dependent (pbDegradation missing or 0 for every "
                                      "type pair) and the pair style has no tangential burgers", bond_id_).c_str());
  pair_->do_store_contact_forces_every(every_);
  if (!pair_->fix_contact_forces())
    error->fix_error(FLERR, this, "pair gran did not create its contact-force store (define this fix before the first run)");
}

void FixCreepClock::setup(int)
{
  if (!start_known_) {
    breaks_at_start_ = pb_->compute_scalar();
    pb_time_at_start_ = pb_->compute_vector(3);
    start_known_ = true;
  }
}

// mean |net force| over the group's owned atoms / mean |contact force| over their contacts
double FixCreepClock::unbalanced_ratio()
{
  double **f = atom->f;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  FixContactPropertyAtom *cf = pair_->fix_contact_forces();
  if (!cf)
    error->fix_error(FLERR, this, "no contact-force store: the first run after defining this fix must "
                                  "not use 'pre no'");
  double loc[4] = {0.0, 0.0, 0.0, 0.0}, glob[4];   // sum |f|, atoms, sum |Fc|, contacts
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    loc[0] += std::sqrt(f[i][0]*f[i][0] + f[i][1]*f[i][1] + f[i][2]*f[i][2]);
    loc[1] += 1.0;
    const int np = cf->get_npartners(i);
    for (int p = 0; p < np; ++p) {
      const double *c = cf->contacthistory(i, p);
      loc[2] += std::sqrt(c[0]*c[0] + c[1]*c[1] + c[2]*c[2]);
      loc[3] += 1.0;
    }
  }
  MPI_Allreduce(loc, glob, 4, MPI_DOUBLE, MPI_SUM, world);
  if (glob[1] == 0.0 || glob[0] == 0.0) return 0.0;
  if (glob[3] == 0.0 || glob[2] == 0.0) return std::numeric_limits<double>::infinity();
  return (glob[0] / glob[1]) / (glob[2] / glob[3]);
}

double FixCreepClock::next_increment(double remaining)
{
  double dt;
  if (fixed_step_ > 0.0) {
    dt = fixed_step_;
  } else {
    const double safe = pb_->compute_vector(4);
    if (safe >= kUnlimitedSafeDt) {
      dt = remaining;              // no bond degrades: nothing changes until the stage end
      if (pb_->compute_vector(2) == 0.0 && !warned_nobonds_ && comm->me == 0) {
        error->warning(FLERR, "fix creep/clock: no intact bond left; the creep time jumps to the stage end");
        warned_nobonds_ = true;
      }
    } else {
      const double f = fraction_ > 0.0 ? fraction_ : pb_->creep_fraction();
      dt = safe * f / pb_->creep_fraction();   // the safe increment is linear in the fraction
    }
    if (dt_max_ > 0.0 && dt > dt_max_) dt = dt_max_;
  }
  if (dt > remaining) dt = remaining;
  if (!(dt > 0.0) || std::isinf(dt))
    error->fix_error(FLERR, this, "the creep increment is not a positive finite number");
  return dt;
}

void FixCreepClock::progress_line(const char *what)
{
  if (comm->me != 0) return;
  char line[512];
  snprintf(line, sizeof(line),
           "creep/clock %s: %s: increment %ld, creep time %.6g h (%.4g %% of %.6g h), dt_creep %.4g s, "
           "ratio %.3g, step " BIGINT_FORMAT ", breaks %.0f\n",
           id, what, n_incr_, stage_time_ / kSecondsPerHour, 100.0 * stage_time_ / duration_,
           duration_ / kSecondsPerHour, last_dt_, ratio_, update->ntimestep,
           pb_->compute_scalar() - breaks_at_start_);
  if (screen) fputs(line, screen);
  if (logfile) fputs(line, logfile);
}

void FixCreepClock::finish(const char *why)
{
  done_ = true;
  progress_line(why);
}

void FixCreepClock::end_of_step()
{
  if (done_) return;
  ++steps_since_;
  ++n_steps_;
  if (stop_at_break_ && pb_->compute_scalar() > breaks_at_start_) {
    finish("stage ended at a bond break");
    return;
  }
  if (update->ntimestep % every_) return;

  ratio_ = unbalanced_ratio();
  const bool quasi_static = ratio_ <= tol_;
  const bool capped = steps_since_ >= max_steps_;
  if (!quasi_static && !capped) return;

  // the bond fix's creep time must have advanced by exactly our increments (else it has creep_dt)
  const double applied = pb_->compute_vector(3) - pb_time_at_start_;
  const double diff = std::fabs(applied - stage_time_);
  if (!warned_time_ && diff > kTimeConsistencyRelTol * duration_) {
    if (comm->me == 0)
      error->warning(FLERR, "fix creep/clock: the creep time of the bond fix advanced by more than the clock's "
                            "increments (does fix parallel/bond also have creep_dt?)");
    warned_time_ = true;
  }

  const double remaining = duration_ - stage_time_;
  if (remaining <= kStageEndRelTol * duration_) {
    finish(quasi_static ? "stage complete (quasi-static)" : "stage complete (step cap)");
    return;
  }
  if (!quasi_static) ++n_capped_;
  const double dt = next_increment(remaining);
  pb_->add_creep_increment(dt);
  stage_time_ = (remaining - dt <= kStageEndRelTol * duration_) ? duration_ : stage_time_ + dt;
  last_dt_ = dt;
  ++n_incr_;
  steps_since_ = 0;
  if (progress_every_ > 0 && n_incr_ % progress_every_ == 0) progress_line("progress");
}

double FixCreepClock::compute_scalar()
{
  return done_ ? 1.0 : 0.0;
}

double FixCreepClock::compute_vector(int n)
{
  switch (n) {
    case 0: return stage_time_;
    case 1: return stage_time_ / kSecondsPerHour;
    case 2: return last_dt_;
    case 3: return (double) n_incr_;
    case 4: return ratio_;
    case 5: return done_ ? 1.0 : 0.0;
    case 6: return (double) steps_since_;
    case 7: return pb_ ? pb_->compute_scalar() - breaks_at_start_ : 0.0;
    case 8: return (double) n_capped_;
    case 9: return (double) n_steps_;
  }
  return 0.0;
}

void FixCreepClock::write_restart(FILE *fp)
{
  double list[NRESTART] = {stage_time_, last_dt_, (double) n_incr_, (double) n_capped_,
                           (double) steps_since_, (double) n_steps_, done_ ? 1.0 : 0.0,
                           breaks_at_start_, pb_time_at_start_};
  if (comm->me == 0) {
    int size = NRESTART * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list, sizeof(double), NRESTART, fp);
  }
}

void FixCreepClock::restart(char *buf)
{
  double *list = (double *) buf;
  stage_time_ = list[0];
  last_dt_ = list[1];
  n_incr_ = (long) list[2];
  n_capped_ = (long) list[3];
  steps_since_ = (long) list[4];
  n_steps_ = (long) list[5];
  done_ = list[6] != 0.0;
  breaks_at_start_ = list[7];
  pb_time_at_start_ = list[8];
  start_known_ = true;
}
