/* ----------------------------------------------------------------------
   geomech-dem extension of LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)
   fix parallel/bond: see fix_parallel_bond.h and src_ext/doc/fix_parallel_bond.txt
------------------------------------------------------------------------- */

#include "fix_parallel_bond.h"
#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "input.h"
#include "update.h"
#include "variable.h"
#include "memory.h"
#include "modify.h"
#include "ext_parse.h"
#include <cstring>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
// layout of one crack record: step creep_time x y z mode id_i id_j sigma tau sigma_c tau_c
const int NREC = 12;
// global vector: 1 tensile breaks, 2 shear breaks, 3 intact bonds, 4 creep time,
//                5 largest safe creep increment (fraction creep_fraction), 6 bonds created
const int NVEC = 6;
const double kDefaultCreepFraction = 0.01;
}

FixParallelBond::FixParallelBond(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg),
  seed_(0), gap_(0.0), create_step_(-1), creep_dt_const_(0.0), creep_dt_var_(NULL),
  creep_dt_ivar_(-1), creep_fraction_(kDefaultCreepFraction), logname_(NULL), logfp_(NULL),
  creep_time_(0.0), creep_dt_now_(0.0), pending_creep_dt_(0.0),
  n_tensile_(0.0), n_shear_(0.0), n_created_(0.0), n_intact_(0.0), max_creep_dt_(0.0),
  pass_intact_(0), pass_created_(0), pass_min_dt_(0.0),
  local_every_(0), published_step_(-1)
{
  create_step_ = update->ntimestep;   // default: the next force evaluation (setup of next run)
  const geomech::parse::Args args(error, "fix parallel/bond");
  // one fix parallel/bond per run: the cohesion model, fix creep/clock and the crack log refer to
  // "the" bond fix (Modify deletes a fix of the same ID before it builds its replacement)
  for (int i = 0; i < modify->nfix; i++)
    if (modify->fix[i] && strcmp(modify->fix[i]->style, "parallel/bond") == 0)
      args.fail_command(std::string("only one fix parallel/bond is allowed (fix ") + modify->fix[i]->id +
                        " is one already); unfix it first");
  // the bonds need radii (bond radius, contact search), rotations and torques; checked here, at the
  // command, before any core command (set diameter, pair gran, fix nve/sphere) meets the atom style
  if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    args.fail_command("requires atom_style sphere (per-atom radius, omega, torque)");
  bool have_seed = false;
  int iarg = 3;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "seed") == 0) {
      const char *val = args.value(iarg, narg, arg, 0, "a positive integer");
      seed_ = args.integer(kw, val, "a positive integer");
      if (seed_ <= 0) args.fail(kw, std::string("must be > 0, got '") + val + "'");
      have_seed = true;
    } else if (strcmp(kw, "gap") == 0) {
      const char *val = args.value(iarg, narg, arg, 0, "a distance");
      gap_ = args.real(kw, val, "a distance");
      if (gap_ < 0.0) args.fail(kw, std::string("must be >= 0, got '") + val + "'");
    } else if (strcmp(kw, "create_at") == 0) {
      const char *val = args.value(iarg, narg, arg, 0, "an integer step, next or none");
      if (strcmp(val, "none") == 0) create_step_ = -1;
      else if (strcmp(val, "next") == 0) create_step_ = update->ntimestep;
      else {
        create_step_ = args.integer(kw, val, "an integer step, next or none");
        if (create_step_ < 0) args.fail(kw, std::string("must be >= 0, next or none, got '") + val + "'");
      }
    } else if (strcmp(kw, "creep_dt") == 0) {
      const char *val = args.value(iarg, narg, arg, 0, "a time increment or v_name");
      if (strncmp(val, "v_", 2) == 0) {
        if (val[2] == '\0') args.fail(kw, "expects a variable name after v_");
        int n = strlen(&val[2]) + 1;
        delete [] creep_dt_var_;
        creep_dt_var_ = new char[n];
        strcpy(creep_dt_var_, &val[2]);
      } else {
        creep_dt_const_ = args.real(kw, val, "a time increment [s] or v_name");
        if (creep_dt_const_ < 0.0) args.fail(kw, std::string("must be >= 0, got '") + val + "'");
      }
    } else if (strcmp(kw, "creep_fraction") == 0) {
      const char *val = args.value(iarg, narg, arg, 0, "a fraction");
      creep_fraction_ = args.real(kw, val, "a fraction in (0,1)");
      if (creep_fraction_ <= 0.0 || creep_fraction_ >= 1.0)
        args.fail(kw, std::string("must be in (0,1), got '") + val + "'");
    } else if (strcmp(kw, "local_every") == 0) {
      const char *val = args.value(iarg, narg, arg, 0, "a positive integer");
      local_every_ = args.int_value(kw, val, "a positive integer");
      if (local_every_ <= 0) args.fail(kw, std::string("must be > 0, got '") + val + "'");
    } else if (strcmp(kw, "file") == 0) {
      const char *val = args.value(iarg, narg, arg, 0, "a file name");
      int n = strlen(val) + 1;
      delete [] logname_;
      logname_ = new char[n];
      strcpy(logname_, val);
    } else {
      args.fail_command(std::string("unknown keyword ") + kw);
    }
    iarg += 2;
  }
  if (!have_seed) args.fail_command("keyword seed is required (bond strength draws)");

  if (logname_) {
    // rank 0 writes the log; the outcome is shared so that every rank stops with a printed ERROR
    // (error->one on rank 0 alone aborts before the buffered message reaches the screen)
    int opened = 1;
    if (comm->me == 0) {
      logfp_ = fopen(logname_, "w");
      opened = logfp_ ? 1 : 0;
    }
    MPI_Bcast(&opened, 1, MPI_INT, 0, world);
    if (!opened)
      args.fail("file", std::string("cannot open crack log file '") + logname_ + "' for writing");
  }
  if (logfp_) {
    fprintf(logfp_, "# crack log of fix %s parallel/bond: mode 1 = tensile, 2 = shear; stresses in Pa, + tension\n", id);
    fprintf(logfp_, "# step creep_time x y z mode id1 id2 sigma_max tau_max sigma_c tau_c\n");
    fflush(logfp_);
  }

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = NVEC;
  global_freq = 1;
  extscalar = 1;
  extvector = 0;
  restart_global = 1;
  if (local_every_ > 0) {
    local_flag = 1;
    local_freq = local_every_;
    size_local_cols = NREC;
    size_local_rows = 0;
    array_local = NULL;
  }
}

FixParallelBond::~FixParallelBond()
{
  delete [] creep_dt_var_;
  delete [] logname_;
  if (logfp_) fclose(logfp_);
}

int FixParallelBond::setmask()
{
  return PRE_FORCE | END_OF_STEP;
}

void FixParallelBond::init()
{
  if (creep_dt_var_) {
    creep_dt_ivar_ = input->variable->find(creep_dt_var_);
    if (creep_dt_ivar_ < 0) error->fix_error(FLERR, this, "variable of creep_dt does not exist");
    if (!input->variable->equalstyle(creep_dt_ivar_))
      error->fix_error(FLERR, this, "variable of creep_dt must be equal-style");
  }
}

void FixParallelBond::setup_pre_force(int)
{
  creep_dt_now_ = 0.0;   // the setup force evaluation advances no creep time
}

void FixParallelBond::setup(int)
{
  reduce_and_log();
  // a dump at this setup must not list again the rows it (or another dump) wrote before;
  // breaks of this setup force evaluation wait in the window for the next multiple of N
  if (local_every_ > 0 && published_step_ != update->ntimestep) {
    published_.clear();
    publish_rows();
  }
}

void FixParallelBond::pre_force(int)
{
  double dt = creep_dt_const_;
  if (creep_dt_var_) {
    dt = input->variable->compute_equal(creep_dt_ivar_);
    if (!(dt >= 0.0)) error->fix_error(FLERR, this, "creep_dt variable gave a negative or NaN value");
  }
  creep_dt_now_ = dt + pending_creep_dt_;
  pending_creep_dt_ = 0.0;
}

void FixParallelBond::end_of_step()
{
  creep_time_ += creep_dt_now_;
  creep_dt_now_ = 0.0;
  reduce_and_log();
  if (local_every_ > 0 && update->ntimestep % local_every_ == 0) publish_local();
}

// end of a window: its records become the local array (one row per break on this rank)
void FixParallelBond::publish_local()
{
  published_.swap(window_);
  window_.clear();
  published_step_ = update->ntimestep;
  publish_rows();
}

void FixParallelBond::publish_rows()
{
  const int nrows = (int) (published_.size() / NREC);
  published_rows_.resize(nrows > 0 ? nrows : 1);
  for (int r = 0; r < nrows; ++r) published_rows_[r] = &published_[r * NREC];
  size_local_rows = nrows;
  array_local = nrows > 0 ? &published_rows_[0] : NULL;
}

void FixParallelBond::begin_pass()
{
  pass_intact_ = 0;
  pass_created_ = 0;
  pass_min_dt_ = std::numeric_limits<double>::infinity();
}

void FixParallelBond::record_break(int mode, int tag_i, int tag_j, const double *xc,
                                   double sigma, double tau, double sigma_c, double tau_c)
{
  const double rec[NREC] = {(double) update->ntimestep, creep_time_now(), xc[0], xc[1], xc[2],
                            (double) mode, (double) (tag_i < tag_j ? tag_i : tag_j),
                            (double) (tag_i < tag_j ? tag_j : tag_i), sigma, tau, sigma_c, tau_c};
  breaks_.insert(breaks_.end(), rec, rec + NREC);
  if (local_every_ > 0) window_.insert(window_.end(), rec, rec + NREC);
}

// collective: sum counts, gather new crack records to rank 0 and write them.
// Two reductions per step (counts by sum, safe creep increment by min); the records travel to
// rank 0 only when a crack file is written and some rank has a new break.
void FixParallelBond::reduce_and_log()
{
  const int nloc = (int) breaks_.size();
  double loc[4] = {(double) pass_intact_, (double) pass_created_, 0.0, 0.0}, glob[4];
  for (int r = 0; r < nloc / NREC; ++r) loc[(int) breaks_[r * NREC + 5] == 1 ? 2 : 3] += 1.0;
  MPI_Allreduce(loc, glob, 4, MPI_DOUBLE, MPI_SUM, world);
  n_intact_ = glob[0];
  n_created_ += glob[1];
  n_tensile_ += glob[2];
  n_shear_ += glob[3];
  pass_created_ = 0;
  double mdt = pass_min_dt_, gmdt;
  MPI_Allreduce(&mdt, &gmdt, 1, MPI_DOUBLE, MPI_MIN, world);
  // no degrading bond: report a huge but finite number so variables stay usable
  max_creep_dt_ = std::isinf(gmdt) ? std::numeric_limits<double>::max() : gmdt;

  if (logname_ && glob[2] + glob[3] > 0.0) {
    const int nprocs = comm->nprocs;
    std::vector<int> counts(nprocs), displs(nprocs);
    MPI_Gather(&nloc, 1, MPI_INT, &counts[0], 1, MPI_INT, 0, world);
    int ntot = 0;
    if (comm->me == 0) for (int p = 0; p < nprocs; ++p) { displs[p] = ntot; ntot += counts[p]; }
    std::vector<double> all(comm->me == 0 && ntot > 0 ? ntot : 1);
    MPI_Gatherv(nloc ? &breaks_[0] : NULL, nloc, MPI_DOUBLE, &all[0], &counts[0], &displs[0],
                MPI_DOUBLE, 0, world);
    if (comm->me == 0 && logfp_) {
      for (int r = 0; r < ntot / NREC; ++r) {
        const double *c = &all[r * NREC];
        fprintf(logfp_, "%ld %.10g %.10g %.10g %.10g %d %d %d %.8g %.8g %.8g %.8g\n",
                (long) c[0], c[1], c[2], c[3], c[4], (int) c[5], (int) c[6], (int) c[7],
                c[8], c[9], c[10], c[11]);
      }
      fflush(logfp_);
    }
  }
  breaks_.clear();
}

double FixParallelBond::compute_scalar()
{
  return n_tensile_ + n_shear_;
}

double FixParallelBond::compute_vector(int n)
{
  switch (n) {
    case 0: return n_tensile_;
    case 1: return n_shear_;
    case 2: return n_intact_;
    case 3: return creep_time_;
    case 4: return max_creep_dt_;
    case 5: return n_created_;
  }
  return 0.0;
}

double FixParallelBond::memory_usage()
{
  return (double) (breaks_.capacity() + window_.capacity() + published_.capacity()) * sizeof(double)
         + (double) published_rows_.capacity() * sizeof(double *);
}

void FixParallelBond::write_restart(FILE *fp)
{
  const int n = 4;
  double list[n] = {creep_time_, n_tensile_, n_shear_, n_created_};
  if (comm->me == 0) {
    int size = n * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list, sizeof(double), n, fp);
  }
}

void FixParallelBond::restart(char *buf)
{
  double *list = (double *) buf;
  creep_time_ = list[0];
  n_tensile_ = list[1];
  n_shear_ = list[2];
  n_created_ = list[3];
}
