/* ----------------------------------------------------------------------
   tangential_model burgers -- Burgers contact creep (geomech src_ext for LIGGGHTS-PUBLIC 3.8.0)

   Seed 003: Wang, Lau & Gao (2014), "Examining the mechanisms of sand creep using DEM simulations",
   Granular Matter 16, DOI 10.1007/s10035-014-0514-4, §2.1.1-2.1.2 (Eq 2-8) and §2.2.3.

   Two phases, chosen per run by the global scalar property burgersCreep (re-read at every run):

   burgersCreep 0 (default) -- Hertz-Mindlin phase, identical to `tangential history`:
       s += vt*dt (projected on the contact plane), Ft = -kt*s - gammat*vt,
       |kt*s| <= mu*|Fn| (slider, s rescaled), kt = 8*G*sqrt(R*delta) from `model hertz`
       (= seed 003 Eq 2 with R~ = 2*R1*R2/(R1+R2)).
   burgersCreep 1 -- Burgers creep (Maxwell Km-Cm in series with Kelvin Kk||Ck and a Coulomb slider):
       F = Km*a = Cm*dc/dt = Kk*k + Ck*dk/dt,  u = a + c + k                       (Eq 3-6)
       constant T: u(t) = T/Km + T*t/Cm + T/Kk*(1 - exp(-Kk*t/Ck))                   (Eq 7)
       Ft = -F - gammat*vt (no gammat while sliding), |F| <= mu*|Fn|.
     A contact is converted at the first step it is seen in creep mode (§2.2.3):
       Km = fm*kt, Kk = fk*kt with that contact's current kt (defaults fm = fk = 2, so the series
       stiffness is kt: equivalent stiffness and equilibrium unchanged), a = F/Km, k = F/Kk, c = 0.
     The springs keep these per-contact values for the rest of the contact's life (paper: "quantified
     by the Hertz-Mindlin model at the end of stage two"). Contacts created during creep are converted
     with their kt at creation. Switching back to burgersCreep 0 turns a converted contact into the
     Hertz-Mindlin spring carrying the same force (s = F/kt).
   Integration per step (src_ext/kernels/burgers_kernel.h): Kelvin exact (exponential), Maxwell dashpot
   implicit in F; exact for constant force at any dt, unconditionally stable. Slip beyond mu*|Fn| is
   irreversible displacement like the Maxwell dashpot flow (not stored: the force does not depend
   on it). dt/Cm and dt/Ck are kept per type pair (refreshed when dt changes); the Kelvin factor
   1 - exp(-Kk*dt/Ck) is per contact (Kk is) and is a polynomial, not exp(), for Kk*dt/Ck < 1e-2.

   Creep time (with a fix parallel/bond, pair_style gran only): the dashpots of a step move over
   dt + dt_c, dt_c the creep increment the bond fix applies to that force evaluation (its keyword
   creep_dt or fix creep/clock), so physical viscosities creep in creep time while the mechanical
   cycling between increments finds equilibrium; each contact bounds the safe increment (f_pb[5])
   by creep_fraction/(Km/Cm + Km/Ck). Wall contacts creep in mechanical time only (WARNING).

   Units: LIGGGHTS units (SI: Km, Kk in N/m; Cm, Ck in N*s/m).

   Parameters (fix property/global ... peratomtypepair n ...):
     coefficientFriction            mu >= 0                   required
     burgersViscosityMaxwell        Cm > 0 [N s/m]            default 3.8e8 (seed 003 Table 1, SI only)
     burgersViscosityKelvin         Ck > 0 [N s/m]            default 3.8e7 (seed 003 Table 1, SI only)
     burgersStiffnessFactorMaxwell  fm > 0  (Km = fm*kt)      default 2
     burgersStiffnessFactorKelvin   fk > 0  (Kk = fk*kt)      default 2
   and (fix property/global burgersCreep scalar 0|1)           default 0,
       (fix property/global burgersViscosityScaling scalar 0|1)  default 0:
       0 = the viscosities are constants [N s/m];
       1 = they are per unit normal force [s/m]: a contact's dashpots are Cm*|Fn| and Ck*|Fn|, so
           its Maxwell flow rate F/(Cm*|Fn|) depends on the force ratio F/|Fn| only (rate-process
           view of creep: the rate is set by the shear stress relative to the contact's frictional
           strength mu*|Fn|, Mitchell 1964); at a fixed stress ratio the specimen creeps at the
           same rate at any confining stress, where constant dashpots creep in proportion to it.
           |Fn| is the contact's current normal force (floored at 1e-300 force units).

   History slots (per contact, in this order; 8 values):
     shearx sheary shearz   Hertz-Mindlin phase: spring displacement s; creep phase: Maxwell spring
                            elongation a (so F = Km*a)
     burgers_kelvinx/y/z    Kelvin displacement k
     burgers_Km             Maxwell stiffness of this contact (0 = not converted)
     burgers_Kk             Kelvin stiffness of this contact
   (Until Dec 2026 the layout had 11 values, with the irreversible displacement c in three more
   slots; restart files of that layout are refused by LIGGGHTS's contact history.)

   Requires `model hertz` (kt = 8*G*sqrt(R*delta)) or `model hooke/stiffness` (kt = the constant
   tangential stiffness kt of that model, PFC's linear contact; the Hertz-Mindlin phase is then
   the linear tangential spring): Km = fm*kt, Kk = fk*kt either way. Works in pair_style gran and
   in fix wall/gran. With `cohesion parallel/bond` (compiled with hooke/stiffness, with and without
   `rolling_friction iwashita_oda`) the bond acts in parallel with the Burgers element: a bonded
   contact's creep is arrested when the bond carries the whole shear load (closed form in
   tests/test_bonded_contact_creep.py).
------------------------------------------------------------------------- */

#ifdef TANGENTIAL_MODEL
TANGENTIAL_MODEL(TANGENTIAL_BURGERS,burgers,12)
#else
#ifndef TANGENTIAL_MODEL_BURGERS_H_
#define TANGENTIAL_MODEL_BURGERS_H_
#include "contact_models.h"
#include "tangential_model_base.h"
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>
#include "update.h"
#include "global_properties.h"
#include "atom.h"
#include "modify.h"
#include "comm.h"
#include "error.h"
#include "fix_property_global.h"
#include "pair_gran.h"
#include "fix_wall_gran.h"
#include "fix_parallel_bond.h"
#include "burgers_kernel.h"

namespace LIGGGHTS {
namespace ContactModels
{
  namespace BurgersDefaults {
    // seed 003 Table 1 (SI units)
    static const double VISCOSITY_MAXWELL_SI = 3.8e8;   // N s/m
    static const double VISCOSITY_KELVIN_SI = 3.8e7;    // N s/m
    // seed 003 §2.2.3: Km = Kk = 2 x Hertz-Mindlin tangential stiffness
    static const double STIFFNESS_FACTOR = 2.0;
  }

  template<>
  class TangentialModel<TANGENTIAL_BURGERS> : public TangentialModelBase
  {
    double ** coeffFrict;
    int history_offset;
    IContactHistorySetup * hsetup_;
    ContactModelBase * cmb_;
    int ntypes_;
    std::vector<double> Cm_, Ck_, fm_, fk_;   // (ntypes+1)^2, index itype*(ntypes+1)+jtype
    std::vector<double> dtCm_, dtCk_;         // dt/Cm, dt/Ck for dt = dt_tables_ (same index)
    double dt_tables_;
    bool creep_;
    bool per_normal_force_;                  // burgersViscosityScaling 1: dashpots Cm*|Fn|, Ck*|Fn|
    bool creep_checked_;
    long n_creep_contacts_;
    LAMMPS_NS::FixParallelBond * pb_fix_;   // its creep increments also move the dashpots (pairs)

    // optional peratomtypepair property: values > 0 required; default used when absent (or error)
    void read_positive_pair_property(const char *name, std::vector<double> &out, double default_value,
                                     bool has_default, PropertyRegistry &registry)
    {
      char msg[512];
      const int n = registry.max_type();
      ntypes_ = n;
      out.assign((n+1)*(n+1), default_value);
      FixPropertyGlobal * fp = static_cast<FixPropertyGlobal*>(
          modify->find_fix_property(name, "property/global", "peratomtypepair", n, n,
                                    "tangential_model burgers", false));
      if (!fp)
      {
        if (!has_default)
        {
          snprintf(msg, sizeof(msg), "tangential_model burgers: parameter %s must be given with "
                   "fix property/global %s peratomtypepair %d ... (no default in unit style '%s'; "
                   "the defaults of seed 003 are SI)", name, name, n, update->unit_style);
          error->all(FLERR, msg);
        }
        return;
      }
      for (int i = 1; i <= n; i++)
        for (int j = 1; j <= n; j++)
        {
          const double v = fp->compute_array(i-1, j-1);
          if (!(v > 0.0))
          {
            snprintf(msg, sizeof(msg), "tangential_model burgers: parameter %s must be > 0 "
                     "(got %g for types %d %d)", name, v, i, j);
            error->all(FLERR, msg);
          }
          out[i*(n+1)+j] = v;
        }
    }

    // optional 0/1 scalar property (fix property/global NAME scalar 0|1; absent: 0); another
    // value stops with msg
    bool read_switch(const char *name, const char *msg)
    {
      FixPropertyGlobal * f = static_cast<FixPropertyGlobal*>(
          modify->find_fix_property(name, "property/global", "scalar", 0, 0, "tangential_model burgers", false));
      if (!f) return false;
      const double v = f->compute_scalar();
      if (v != 0.0 && v != 1.0) error->all(FLERR, msg);
      return v == 1.0;
    }

    // the normal models whose sidata.kt the Burgers springs are scaled from (see the header)
    bool normal_model_supported()
    {
      static const char * const ok[] = { "hertz", "hooke/stiffness" };
      PairGran * pg = dynamic_cast<PairGran*>(hsetup_);
      FixWallGran * fwg = dynamic_cast<FixWallGran*>(hsetup_);
      for (const char * m : ok)
      {
        if (pg && pg->contact_match("normal", m)) return true;
        if (fwg && fwg->contact_match("normal", m)) return true;
      }
      return false;
    }

  public:
    TangentialModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase *c) :
        TangentialModelBase(lmp, hsetup, c),
        coeffFrict(NULL),
        hsetup_(hsetup),
        cmb_(c),
        ntypes_(0),
        dt_tables_(-1.0),
        creep_(false),
        per_normal_force_(false),
        creep_checked_(false),
        n_creep_contacts_(0),
        pb_fix_(NULL)
    {
        history_offset = hsetup->add_history_value("shearx", "1");
        hsetup->add_history_value("sheary", "1");
        hsetup->add_history_value("shearz", "1");
        hsetup->add_history_value("burgers_kelvinx", "1");
        hsetup->add_history_value("burgers_kelviny", "1");
        hsetup->add_history_value("burgers_kelvinz", "1");
        hsetup->add_history_value("burgers_Km", "0");
        hsetup->add_history_value("burgers_Kk", "0");
        c->add_history_offset("burgers", history_offset);
    }

    inline void registerSettings(Settings&) {}
    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}

    inline void connectToProperties(PropertyRegistry & registry)
    {
        registry.registerProperty("coeffFrict", &MODEL_PARAMS::createCoeffFrict);
        registry.connect("coeffFrict", coeffFrict, "tangential_model burgers");

        if (!normal_model_supported())
            error->all(FLERR, "tangential_model burgers: requires 'model hertz' or 'model hooke/stiffness' "
                       "(the Maxwell and Kelvin stiffnesses are scaled from that model's tangential "
                       "stiffness kt)");

        const int n = registry.max_type();
        for (int i = 1; i <= n; i++)
          for (int j = 1; j <= n; j++)
            if (coeffFrict[i][j] < 0.0)
              error->all(FLERR, "tangential_model burgers: parameter coefficientFriction must be >= 0");

        const bool si = strcmp(update->unit_style, "si") == 0;
        read_positive_pair_property("burgersViscosityMaxwell", Cm_, BurgersDefaults::VISCOSITY_MAXWELL_SI, si, registry);
        read_positive_pair_property("burgersViscosityKelvin", Ck_, BurgersDefaults::VISCOSITY_KELVIN_SI, si, registry);
        read_positive_pair_property("burgersStiffnessFactorMaxwell", fm_, BurgersDefaults::STIFFNESS_FACTOR, true, registry);
        read_positive_pair_property("burgersStiffnessFactorKelvin", fk_, BurgersDefaults::STIFFNESS_FACTOR, true, registry);

        creep_ = read_switch("burgersCreep", "tangential_model burgers: parameter burgersCreep must "
                             "be 0 (Hertz-Mindlin) or 1 (creep)");
        per_normal_force_ = read_switch("burgersViscosityScaling", "tangential_model burgers: parameter "
                                        "burgersViscosityScaling must be 0 (viscosities in force*time/"
                                        "length) or 1 (per unit normal force, time/length)");
        creep_checked_ = false;
        n_creep_contacts_ = 0;
        dt_tables_ = -1.0;   // viscosities may have changed: tables rebuilt at the first creep step

        // creep time beside the mechanical time: a fix parallel/bond's creep increments (keyword
        // creep_dt, fix creep/clock) advance the dashpots of particle-particle contacts as well
        LAMMPS_NS::Fix * f = modify->find_fix_style("parallel/bond", 0);
        const bool wall = dynamic_cast<FixWallGran*>(hsetup_) != NULL;
        pb_fix_ = wall ? NULL : static_cast<LAMMPS_NS::FixParallelBond*>(f);
        if (wall && f && comm->me == 0)
          error->warning(FLERR, "tangential_model burgers in fix wall/gran: the wall contacts' dashpots "
                         "move in the mechanical time only, not in the creep time of fix parallel/bond");
    }

    // Coefficients of a creep-phase step at a particle pair. The dashpots move over dt plus the
    // creep increment fix parallel/bond applies to this force evaluation (0 without one); the
    // contact reports the largest increment that changes its force by at most the fix's
    // creep_fraction f at fixed displacement: f / (Km/Cm + Km/Ck) (Maxwell flow F/Cm and Kelvin
    // flow <= F/Ck per unit time, each through the spring Km).
    // inv_fn: 1 for constant viscosities, 1/|Fn| for viscosities per unit normal force (the
    // contact's dashpots are then Cm*|Fn|, Ck*|Fn|).
    inline geomech::burgers::StepCoeffs creepCoeffs(double Km, double Kk, int ij, double dt, double inv_fn)
    {
        if (dt != dt_tables_) refresh_dt_tables(dt);
        const double sm = dtCm_[ij] * inv_fn, sk = dtCk_[ij] * inv_fn;
        if (!pb_fix_) return geomech::burgers::step_coeffs(Km, Kk, sm, sk);
        pb_fix_->note_creep_limit(pb_fix_->creep_fraction() / ((Km / Cm_[ij] + Km / Ck_[ij]) * inv_fn));
        const double cdt = pb_fix_->creep_dt_now();
        if (!(cdt > 0.0)) return geomech::burgers::step_coeffs(Km, Kk, sm, sk);
        const double t = dt + cdt;
        return geomech::burgers::step_coeffs(Km, Kk, t / Cm_[ij] * inv_fn, t / Ck_[ij] * inv_fn);
    }

    // dt/Cm and dt/Ck per type pair, rebuilt when dt changes (fix creep/clock, a new timestep command)
    void refresh_dt_tables(double dt)
    {
        const size_t n = Cm_.size();
        dtCm_.resize(n);
        dtCk_.resize(n);
        for (size_t ij = 0; ij < n; ij++)
        {
          dtCm_[ij] = dt / Cm_[ij];
          dtCk_[ij] = dt / Ck_[ij];
        }
        dt_tables_ = dt;
    }

    // Slots of this model's block of the contact history (see the header comment).
    enum { SLOT_SHEAR = 0, SLOT_KELVIN = 3, SLOT_KM = 6, SLOT_KK = 7, N_SLOTS = 8 };

    // Dispatch: the two common cases of a pass that updates history at a particle pair get short
    // paths (Hertz-Mindlin phase at a contact not converted; creep phase at a converted contact);
    // everything else (conversion, back-conversion, walls, passes without history update) goes to
    // surfacesIntersectGeneral. All paths give the same results as surfacesIntersectGeneral.
    inline void surfacesIntersect(const SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
        double * const hist = &sidata.contact_history[history_offset];
        const bool pair_update = !sidata.is_wall && sidata.computeflag && sidata.shearupdate;
        const bool converted = hist[SLOT_KM] > 0.0;
        if (pair_update && !creep_ && !converted)
          hertzMindlinPair(sidata, hist, i_forces, j_forces);
        else if (pair_update && creep_ && converted)
          creepPair(sidata, hist, i_forces, j_forces);
        else
          surfacesIntersectGeneral(sidata, i_forces, j_forces);
    }

    // Tangential force (Ft on particle i, -Ft on j) and its torques at a particle pair, as
    // `tangential history` applies them.
    inline void applyPairForce(const SurfacesIntersectData & sidata, const double Ft1, const double Ft2,
                               const double Ft3, ForceData & i_forces, ForceData & j_forces)
    {
        const double * const en = sidata.en;
        const double tor1 = en[1] * Ft3 - en[2] * Ft2;
        const double tor2 = en[2] * Ft1 - en[0] * Ft3;
        const double tor3 = en[0] * Ft2 - en[1] * Ft1;
        i_forces.delta_F[0] += Ft1;
        i_forces.delta_F[1] += Ft2;
        i_forces.delta_F[2] += Ft3;
        j_forces.delta_F[0] += -Ft1;
        j_forces.delta_F[1] += -Ft2;
        j_forces.delta_F[2] += -Ft3;
        i_forces.delta_torque[0] += -sidata.cri * tor1;
        i_forces.delta_torque[1] += -sidata.cri * tor2;
        i_forces.delta_torque[2] += -sidata.cri * tor3;
        j_forces.delta_torque[0] += -sidata.crj * tor1;
        j_forces.delta_torque[1] += -sidata.crj * tor2;
        j_forces.delta_torque[2] += -sidata.crj * tor3;
    }

    // Tail shared by every path: the tangential dashpot -gammat*vtr while the contact sticks (none
    // while it slides, as in `tangential history`), then forces and torques on the pair or wall.
    inline void dampAndApply(const SurfacesIntersectData & sidata, double Ft1, double Ft2, double Ft3,
                             const bool sliding, ForceData & i_forces, ForceData & j_forces)
    {
        if (!sliding)
        {
          const double gammat = sidata.gammat;
          Ft1 -= (gammat*sidata.vtr1);
          Ft2 -= (gammat*sidata.vtr2);
          Ft3 -= (gammat*sidata.vtr3);
        }
        if (!sidata.is_wall)
        {
          applyPairForce(sidata, Ft1, Ft2, Ft3, i_forces, j_forces);
          return;
        }
        const double * const en = sidata.en;
        const double tor1 = en[1] * Ft3 - en[2] * Ft2;
        const double tor2 = en[2] * Ft1 - en[0] * Ft3;
        const double tor3 = en[0] * Ft2 - en[1] * Ft1;
        const double area_ratio = sidata.area_ratio;
        i_forces.delta_F[0] += Ft1 * area_ratio;
        i_forces.delta_F[1] += Ft2 * area_ratio;
        i_forces.delta_F[2] += Ft3 * area_ratio;
        i_forces.delta_torque[0] += -sidata.cri * tor1 * area_ratio;
        i_forces.delta_torque[1] += -sidata.cri * tor2 * area_ratio;
        i_forces.delta_torque[2] += -sidata.cri * tor3 * area_ratio;
    }

    // Hertz-Mindlin phase, particle pair, contact not converted, pass that updates history: the
    // kernel's elastic_step, the same operations in the same order as `tangential history`
    // (results equal bit for bit).
    inline void hertzMindlinPair(const SurfacesIntersectData & sidata, double * const shear,
                                 ForceData & i_forces, ForceData & j_forces)
    {
        if(sidata.contact_flags)
            *sidata.contact_flags |= CONTACT_TANGENTIAL_MODEL;
        const double dt = update->dt;
        const double du[3] = { sidata.vtr1 * dt, sidata.vtr2 * dt, sidata.vtr3 * dt };
        const double Fmax = coeffFrict[sidata.itype][sidata.jtype] * fabs(sidata.Fn);
        const geomech::burgers::ElasticStepResult r =
            geomech::burgers::elastic_step(shear, du, sidata.en, sidata.kt, Fmax);
        dampAndApply(sidata, -r.F[0], -r.F[1], -r.F[2], r.sliding, i_forces, j_forces);
    }

    // Creep phase, particle pair, converted contact, pass that updates history (the creep branch of
    // surfacesIntersectGeneral without its conversion step).
    inline void creepPair(const SurfacesIntersectData & sidata, double * const hist,
                          ForceData & i_forces, ForceData & j_forces)
    {
        using namespace geomech::burgers;
        if(sidata.contact_flags)
            *sidata.contact_flags |= CONTACT_TANGENTIAL_MODEL;
        n_creep_contacts_++;
        const double dt = update->dt;
        const int ij = sidata.itype*(ntypes_+1) + sidata.jtype;
        const double inv_fn = per_normal_force_ ? 1.0 / std::max(fabs(sidata.Fn), 1e-300) : 1.0;
        const StepCoeffs c = creepCoeffs(hist[SLOT_KM], hist[SLOT_KK], ij, dt, inv_fn);
        State st;
        for (int d = 0; d < 3; d++) { st.a[d] = hist[SLOT_SHEAR+d]; st.k[d] = hist[SLOT_KELVIN+d]; }
        const double du[3] = { sidata.vtr1 * dt, sidata.vtr2 * dt, sidata.vtr3 * dt };
        const double Fmax = coeffFrict[sidata.itype][sidata.jtype] * fabs(sidata.Fn);
        double F[3];
        const bool sliding = step_force(st, c, sidata.en, du, Fmax, F);
        for (int d = 0; d < 3; d++) { hist[SLOT_SHEAR+d] = st.a[d]; hist[SLOT_KELVIN+d] = st.k[d]; }
        dampAndApply(sidata, -F[0], -F[1], -F[2], sliding, i_forces, j_forces);
    }

    // Every case: both phases, conversion and back-conversion, walls, passes without history update.
    void surfacesIntersectGeneral(const SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
        using namespace geomech::burgers;
        const double * const en = sidata.en;

        if(sidata.contact_flags)
            *sidata.contact_flags |= CONTACT_TANGENTIAL_MODEL;

        double * const hist = &sidata.contact_history[history_offset];
        double * const shear = &hist[SLOT_SHEAR];
        double * const kel = &hist[SLOT_KELVIN];
        double & Km_c = hist[SLOT_KM];
        double & Kk_c = hist[SLOT_KK];

        const bool update_history = sidata.computeflag && sidata.shearupdate;
        const double dt = update->dt;
        const double kt = sidata.kt;
        const int itype = sidata.itype, jtype = sidata.jtype;
        const double xmu = coeffFrict[itype][jtype];
        const double Fmax = xmu * fabs(sidata.Fn);
        const double du[3] = { sidata.vtr1 * dt, sidata.vtr2 * dt, sidata.vtr3 * dt };

        double F[3];
        bool sliding = false;

        if (!creep_ && Km_c > 0.0 && !update_history)
        {
          // converted contact seen in a pass that must not update history: its current force
          for (int d = 0; d < 3; d++) F[d] = Km_c * shear[d];
          sliding = cap_force(F, Fmax);
        }
        else if (!creep_)
        {
          if (Km_c > 0.0)
          {
            // creep switched off again: Hertz-Mindlin spring displacement carrying the same force
            Params p; p.Km = Km_c; p.Kk = Kk_c; p.Cm = 1.0; p.Ck = 1.0;
            State st;
            for (int d = 0; d < 3; d++) { st.a[d] = shear[d]; st.k[d] = kel[d]; }
            to_elastic(st, p, kt, shear);
            for (int d = 0; d < 3; d++) kel[d] = 0.0;
            Km_c = Kk_c = 0.0;
          }
          // the kernel's Hertz-Mindlin step (same operations, in the same order, as tangential
          // history); without history update only the force of the stored spring, capped
          if (update_history)
          {
            const ElasticStepResult r = elastic_step(shear, du, en, kt, Fmax);
            for (int d = 0; d < 3; d++) F[d] = r.F[d];
            sliding = r.sliding;
          }
          else
            sliding = elastic_force(shear, kt, Fmax, false, F);
        }
        else
        {
          const int ij = itype*(ntypes_+1)+jtype;
          if (update_history)
          {
            n_creep_contacts_++;
            if (!(Km_c > 0.0))
            {
              if (!(kt > 0.0))
                error->one(FLERR, "tangential_model burgers: Hertz-Mindlin stiffness kt <= 0 at creep switch-on");
              // conversion at switch-on (seed 003 §2.2.3): same force, Km = fm*kt, Kk = fk*kt
              State st; Params p;
              from_elastic(shear, kt, fm_[ij], fk_[ij], st, p);
              for (int d = 0; d < 3; d++) { shear[d] = st.a[d]; kel[d] = st.k[d]; }
              Km_c = p.Km; Kk_c = p.Kk;
            }
            const double inv_fn = per_normal_force_ ? 1.0 / std::max(fabs(sidata.Fn), 1e-300) : 1.0;
            const StepCoeffs c = creepCoeffs(Km_c, Kk_c, ij, dt, inv_fn);   // walls: pb_fix_ is NULL
            State st;
            for (int d = 0; d < 3; d++) { st.a[d] = shear[d]; st.k[d] = kel[d]; }
            sliding = step_force(st, c, en, du, Fmax, F);
            for (int d = 0; d < 3; d++) { shear[d] = st.a[d]; kel[d] = st.k[d]; }
          }
          else
          {
            // pass without history update (e.g. setup): force of the current state, re-capped
            if (Km_c > 0.0) for (int d = 0; d < 3; d++) F[d] = Km_c * shear[d];
            else            for (int d = 0; d < 3; d++) F[d] = kt * shear[d];
            sliding = cap_force(F, Fmax);
          }
        }

        dampAndApply(sidata, -F[0], -F[1], -F[2], sliding, i_forces, j_forces);
    }

    inline void surfacesClose(SurfacesCloseData & scdata, ForceData&, ForceData&)
    {
        if(scdata.contact_flags) *scdata.contact_flags &= ~CONTACT_TANGENTIAL_MODEL;
        if(!scdata.contact_history)
          return;
        double * const hist = &scdata.contact_history[history_offset];
        for (int d = 0; d < N_SLOTS; d++) hist[d] = 0.0;
    }

    inline void beginPass(SurfacesIntersectData&, ForceData&, ForceData&) {}

    // pair_style gran only (fix wall/gran has no passes): on the first updating pass in creep mode
    // of a run, check that creep acts on at least one contact.
    inline void endPass(SurfacesIntersectData& sidata, ForceData&, ForceData&)
    {
        if (!creep_ || creep_checked_ || !(sidata.computeflag && sidata.shearupdate))
          return;
        creep_checked_ = true;
        double mine = static_cast<double>(n_creep_contacts_), all = 0.0;
        MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_SUM, world);
        if (all == 0.0)
          error->all(FLERR, "tangential_model burgers: creep switched on (burgersCreep = 1) before any "
                     "particle-particle contact exists; switch it on after the assembly has contacts");
    }
  };
}
}
#endif // TANGENTIAL_MODEL_BURGERS_H_
#endif
