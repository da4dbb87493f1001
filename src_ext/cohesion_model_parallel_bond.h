/* ----------------------------------------------------------------------
   geomech-dem extension of LIGGGHTS-PUBLIC 3.8.0 (GPL v2 or later, as LIGGGHTS)

   cohesion model parallel/bond -- the parallel bond of Potyondy & Cundall (2004) with
   optional time-dependent degradation per type pair: stress corrosion (PSC, Potyondy 2007)
   or bond ageing (Tran et al. 2009). Documentation: src_ext/doc/cohesion_model_parallel_bond.txt

   DESIGN (adaptor over src_ext/kernels/parallel_bond_kernel.h, bond_degradation_kernel.h)
   * The bond lives in the per-pair contact history of pair gran (fix contacthistory). The
     history of a pair survives neighbour-list rebuilds, rank migration and restarts as long
     as (a) the pair's contact flag is set and (b) the pair stays closer than
     contact_distance_factor*(Ri+Rj) (neigh_gran.cpp restores history only inside that range).
     Pair gran calls surfacesClose() for pairs in that range that do not touch; this model
     sets CONTACT_COHESION_MODEL on every bonded or broken pair in both branches, and acts in
     surfacesClose() too, so a bond keeps working while the particles are apart. Verified by
     tests/test_parallel_bond.py (rebuild every step, 2 ranks with the pair crossing the
     sub-domain boundary, write_restart/read_restart).
   * A bonded pair whose centre distance exceeds kSeparationBreakRatio*cdf*(Ri+Rj) is broken
     (logged as tensile) before its record could be dropped silently. The model registers
     cdf >= kMinContactDistanceFactor.
   * The bond acts IN PARALLEL with the normal/tangential/rolling models of the pair style:
     it adds its force/torque and never touches sidata.Fn (friction sees only the contact).
     After a break only the ordinary contact law acts; a broken pair keeps state BROKEN while
     its record exists, so it never re-bonds.
   * Bond creation, the creep clock and the crack log are delegated to fix parallel/bond
     (fix_parallel_bond.h), which must exist.
   * Cost per bond and step (tools/bench.py parallel_bond_cost): the update is one inlined
     function; with no degrading type pair (pbDegradation absent or all 0) the creep bookkeeping
     is compiled out (act_t<false>, chosen once per pair); the break test first runs a division-
     and sqrt-free pre-test (geomech::pbond::may_break) whose decision equals the exact stress check.
   * With newton_pair off a pair with a ghost partner is computed on both ranks, identically;
     bookkeeping (counts, crack records) is done only by the copy with j local or tag_i<tag_j.

   History per pair (newton flag: 1 = vector that flips sign when the pair order flips):
     state(0) R̄(0) σ̄c(0) τ̄c(0) σ̄c0(0) τ̄c0(0) G(0) Fn(0) Fs[3](1) Mt(0) Mb[3](1)
   R̄ is the current bond radius (PSC shrinks it), σ̄c/τ̄c the current strengths (ageing lowers
   them), σ̄c0/τ̄c0 the drawn ones, G the ageing integral ∫g dt.

   Strength draw (optional, peratomtypepair): pbStrengthDistribution 0 = normal with the given SD,
   truncated at 0 (default), 1 = Weibull with the same mean and SD (parallel_bond_kernel.h).

   Degradation parameters (peratomtypepair; bond_degradation_kernel.h has the laws):
     psc     pbCorrosionThreshold σ̄a [Pa], pbPscRate β1 [m/s] (rate of bond-diameter loss at
             σ̄ = 0 of dD̄/dt = −β1·exp(β2·σ̄/σ̄c)), pbPscExponent β2 [-], optional
             pbCorrosionStress 0 (σ̄ = σ̄max with bending, Potyondy 2007; default) or 1 (axial only)
     ageing  pbAgeingThreshold β1 [-] (activation ratio σn/σ̄c0, in [0, 1)), pbAgeingExponent
             β2 [-], pbAgeingRate β3 [1/s] (σ̄c = σ̄c0·[1 − β3·∫exp(β2·(σn/σ̄c0 − β1)) dt])
   Deprecated (until Dec 2026 both laws shared them): pbBeta1 = pbPscRate on psc type pairs and
   pbAgeingThreshold on ageing pairs, pbBeta2 = pbPscExponent / pbAgeingExponent, pbBeta3 =
   pbAgeingRate. They are still read (WARNING), so old decks and restart decks run unchanged; a
   deck giving the old and the new name of one needed quantity is an ERROR.
------------------------------------------------------------------------- */

#ifdef COHESION_MODEL
COHESION_MODEL(COHESION_PARALLEL_BOND,parallel/bond,23)
#else

#ifndef COHESION_MODEL_PARALLEL_BOND_H_
#define COHESION_MODEL_PARALLEL_BOND_H_

#include "contact_models.h"
#include "cohesion_model_base.h"
#include "global_properties.h"
#include "fix_property_global.h"
#include "fix_parallel_bond.h"
#include "neighbor.h"
#include "modify.h"
#include "update.h"
#include "force.h"
#include "atom.h"
#include "parallel_bond_kernel.h"
#include "bond_degradation_kernel.h"
#include "bond_kelvin_kernel.h"
#include <cmath>
#include <cstdio>
#include <string>

namespace MODEL_PARAMS
{
#define PB_MATRIX_CREATOR(FN, NAME) \
  inline static MatrixProperty* FN(PropertyRegistry & registry, const char * caller, bool) \
  { return createPerTypePairProperty(registry, NAME, caller); }
  PB_MATRIX_CREATOR(createPbRadiusMultiplier, "pbRadiusMultiplier")
  PB_MATRIX_CREATOR(createPbNormalStiffness, "pbNormalStiffness")
  PB_MATRIX_CREATOR(createPbShearStiffness, "pbShearStiffness")
  PB_MATRIX_CREATOR(createPbTensileStrength, "pbTensileStrength")
  PB_MATRIX_CREATOR(createPbTensileStrengthSD, "pbTensileStrengthSD")
  PB_MATRIX_CREATOR(createPbShearStrength, "pbShearStrength")
  PB_MATRIX_CREATOR(createPbShearStrengthSD, "pbShearStrengthSD")
  PB_MATRIX_CREATOR(createPbBondable, "pbBondable")
  PB_MATRIX_CREATOR(createPbDegradation, "pbDegradation")
  PB_MATRIX_CREATOR(createPbCorrosionThreshold, "pbCorrosionThreshold")
  PB_MATRIX_CREATOR(createPbPscRate, "pbPscRate")
  PB_MATRIX_CREATOR(createPbPscExponent, "pbPscExponent")
  PB_MATRIX_CREATOR(createPbAgeingThreshold, "pbAgeingThreshold")
  PB_MATRIX_CREATOR(createPbAgeingExponent, "pbAgeingExponent")
  PB_MATRIX_CREATOR(createPbAgeingRate, "pbAgeingRate")
  PB_MATRIX_CREATOR(createPbCorrosionStress, "pbCorrosionStress")
  PB_MATRIX_CREATOR(createPbStrengthDistribution, "pbStrengthDistribution")
  PB_MATRIX_CREATOR(createPbKelvinRatio, "pbKelvinRatio")
  PB_MATRIX_CREATOR(createPbKelvinTime, "pbKelvinTime")
  // deprecated names (read with a warning, see connect_renamed)
  PB_MATRIX_CREATOR(createPbBeta1, "pbBeta1")
  PB_MATRIX_CREATOR(createPbBeta2, "pbBeta2")
  PB_MATRIX_CREATOR(createPbBeta3, "pbBeta3")
#undef PB_MATRIX_CREATOR
}

namespace LIGGGHTS {
namespace ContactModels {

  template<>
  class CohesionModel<COHESION_PARALLEL_BOND> : public CohesionModelBase {
  public:
    // pair states in history slot 0
    static const int STATE_NONE = 0, STATE_BONDED = 1, STATE_BROKEN = 2;
    // history slots relative to history_offset
    // H_KN, H_KS: the Kelvin element's state (bond_kelvin_kernel.h: K = k̄·A·u_k, normal and shear)
    enum { H_STATE = 0, H_R, H_SC, H_TC, H_SC0, H_TC0, H_G, H_FN, H_FS, H_MT = H_FS + 3, H_MB,
           H_KN = H_MB + 3, H_KS, H_N = H_KS + 3 };
    static constexpr double kSeparationBreakRatio = 0.95;     // of cdf*(Ri+Rj)
    static constexpr double kMinContactDistanceFactor = 1.1;
    static constexpr int kStreamTensile = 0, kStreamShear = 1; // random streams of the draws

    CohesionModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase * cmb) :
      CohesionModelBase(lmp, hsetup, cmb),
      errbuf_(), is_wall_(cmb->is_wall()), any_degradation_(false), history_offset(-1), fix_(NULL),
      lambda(NULL), kn(NULL), ks(NULL), sc_mean(NULL), sc_sd(NULL), tc_mean(NULL), tc_sd(NULL),
      bondable(NULL), degradation(NULL), sigma_a(NULL), psc_rate(NULL), psc_exponent(NULL),
      ageing_threshold(NULL), ageing_exponent(NULL), ageing_rate(NULL), corrosion_stress_(NULL),
      strength_dist_(NULL), kelvin_ratio_(NULL), kelvin_time_(NULL), warned_deprecated_(false)
    {
      if (is_wall_) return;   // walls: the bond model does nothing (no history slots)
      const char *names[H_N] = {"pbState","pbRadius","pbSigmaC","pbTauC","pbSigmaC0","pbTauC0",
        "pbAgeing","pbFn","pbFsx","pbFsy","pbFsz","pbMt","pbMbx","pbMby","pbMbz",
        "pbKelvinFn","pbKelvinFsx","pbKelvinFsy","pbKelvinFsz"};
      for (int h = 0; h < H_N; ++h) {
        const bool flips = (h >= H_FS && h < H_FS + 3) || (h >= H_MB && h < H_MB + 3) ||
                           (h >= H_KS && h < H_KS + 3);
        const int off = hsetup->add_history_value(names[h], flips ? "1" : "0");
        if (h == 0) history_offset = off;
        else if (off != history_offset + h)
          error->all(FLERR, "cohesion model parallel/bond: internal error, history slots not contiguous");
      }
    }

    void registerSettings(Settings&) {}
    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}

    void connectToProperties(PropertyRegistry & registry)
    {
      if (is_wall_) return;
      const char *caller = "cohesion_model parallel/bond";
      if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
        error->all(FLERR, "cohesion model parallel/bond requires atom_style sphere (radius, omega, torque)");
      if (force->cg_active())
        error->cg(FLERR, "cohesion model parallel/bond");

      connect(registry, "pbRadiusMultiplier", &MODEL_PARAMS::createPbRadiusMultiplier, lambda, caller);
      connect(registry, "pbNormalStiffness", &MODEL_PARAMS::createPbNormalStiffness, kn, caller);
      connect(registry, "pbShearStiffness", &MODEL_PARAMS::createPbShearStiffness, ks, caller);
      connect(registry, "pbTensileStrength", &MODEL_PARAMS::createPbTensileStrength, sc_mean, caller);
      connect(registry, "pbTensileStrengthSD", &MODEL_PARAMS::createPbTensileStrengthSD, sc_sd, caller);
      connect(registry, "pbShearStrength", &MODEL_PARAMS::createPbShearStrength, tc_mean, caller);
      connect(registry, "pbShearStrengthSD", &MODEL_PARAMS::createPbShearStrengthSD, tc_sd, caller);
      const bool has_bondable = optional(registry, "pbBondable", &MODEL_PARAMS::createPbBondable, bondable, caller);
      const bool has_degr = optional(registry, "pbDegradation", &MODEL_PARAMS::createPbDegradation, degradation, caller);
      has_strength_dist_ = optional(registry, "pbStrengthDistribution", &MODEL_PARAMS::createPbStrengthDistribution,
                                    strength_dist_, caller);
      // bond creep (Kelvin element): both properties or neither
      const bool has_kr = has_property("pbKelvinRatio", caller), has_kt = has_property("pbKelvinTime", caller);
      if (has_kr != has_kt)
        error->all(FLERR, has_kr ? "cohesion model parallel/bond: pbKelvinRatio is given without pbKelvinTime "
                                   "(the Kelvin retardation time [s]): give both or neither"
                                 : "cohesion model parallel/bond: pbKelvinTime is given without pbKelvinRatio "
                                   "(the Kelvin creep ratio [-]): give both or neither");
      if (has_kr) {
        connect(registry, "pbKelvinRatio", &MODEL_PARAMS::createPbKelvinRatio, kelvin_ratio_, caller);
        connect(registry, "pbKelvinTime", &MODEL_PARAMS::createPbKelvinTime, kelvin_time_, caller);
      }

      // the registry sizes per-type-pair matrices by the largest type in use (particles and
      // walls), which can be below atom->ntypes when a declared type is unused
      const int nt = registry.max_type();
      bool any_psc = false, any_ageing = false;
      for (int a = 1; a <= nt; ++a)
        for (int b = 1; b <= nt; ++b) {
          if (!(lambda[a][b] > 0.0)) param_error("pbRadiusMultiplier", "must be > 0", a, b);
          if (!(kn[a][b] >= 0.0)) param_error("pbNormalStiffness", "must be >= 0", a, b);
          if (!(ks[a][b] >= 0.0)) param_error("pbShearStiffness", "must be >= 0", a, b);
          if (!(sc_mean[a][b] >= 0.0)) param_error("pbTensileStrength", "must be >= 0", a, b);
          if (!(sc_sd[a][b] >= 0.0)) param_error("pbTensileStrengthSD", "must be >= 0", a, b);
          if (!(tc_mean[a][b] >= 0.0)) param_error("pbShearStrength", "must be >= 0", a, b);
          if (!(tc_sd[a][b] >= 0.0)) param_error("pbShearStrengthSD", "must be >= 0", a, b);
          if (has_bondable && bondable[a][b] != 0.0 && bondable[a][b] != 1.0)
            param_error("pbBondable", "must be 0 or 1", a, b);
          if (has_strength_dist_ && strength_dist_[a][b] != geomech::pbond::STRENGTH_NORMAL &&
              strength_dist_[a][b] != geomech::pbond::STRENGTH_WEIBULL)
            param_error("pbStrengthDistribution", "must be 0 (normal, truncated at 0) or 1 (Weibull)", a, b);
          if (has_degr) {
            const double d = degradation[a][b];
            if (d != geomech::bdeg::DEGRADE_NONE && d != geomech::bdeg::DEGRADE_PSC && d != geomech::bdeg::DEGRADE_AGEING)
              param_error("pbDegradation", "must be 0 (none), 1 (psc) or 2 (ageing)", a, b);
            if (d == geomech::bdeg::DEGRADE_PSC) any_psc = true;
            if (d == geomech::bdeg::DEGRADE_AGEING) any_ageing = true;
          }
        }
      any_degradation_ = any_psc || any_ageing;
      any_kelvin_ = false;
      if (has_kr)
        for (int a = 1; a <= nt; ++a)
          for (int b = 1; b <= nt; ++b) {
            const geomech::bkelvin::KelvinParams kp = {kelvin_ratio_[a][b], kelvin_time_[a][b]};
            if (!(kp.ratio >= 0.0)) param_error("pbKelvinRatio", "(Kelvin creep ratio) must be >= 0", a, b);
            if (!geomech::bkelvin::params_valid(kp))
              param_error("pbKelvinTime", "(Kelvin retardation time) must be > 0 where pbKelvinRatio > 0", a, b);
            if (geomech::bkelvin::active(kp)) {
              if (!(has_degr && degradation[a][b] != geomech::bdeg::DEGRADE_NONE))
                param_error("pbKelvinRatio", "> 0 needs pbDegradation 1 (psc) or 2 (ageing) on the type pair: "
                            "the creep clock advances creep time for time-dependent bonds only", a, b);
              any_kelvin_ = true;
            }
          }
      // per-law parameters; the deprecated pbBeta1/2/3 stand for the quantity of the law of the
      // type pair (connect_renamed: WARNING for an old name, ERROR for old and new together)
      bool deprecated = false;
      has_corrosion_stress_ = has_property("pbCorrosionStress", caller);
      if (has_corrosion_stress_ && !any_psc)
        error->all(FLERR, "cohesion_model parallel/bond: pbCorrosionStress is given but no type pair has "
                   "pbDegradation 1 (psc): it would be ignored");
      if (any_psc) {
        connect(registry, "pbCorrosionThreshold", &MODEL_PARAMS::createPbCorrosionThreshold, sigma_a, caller);
        if (has_corrosion_stress_)
          connect(registry, "pbCorrosionStress", &MODEL_PARAMS::createPbCorrosionStress, corrosion_stress_, caller);
        name_psc_rate_ = connect_renamed(registry, "pbPscRate", &MODEL_PARAMS::createPbPscRate, "pbBeta1",
            &MODEL_PARAMS::createPbBeta1, psc_rate, "PSC rate of bond-diameter loss [m/s]", caller, deprecated);
        name_psc_exponent_ = connect_renamed(registry, "pbPscExponent", &MODEL_PARAMS::createPbPscExponent, "pbBeta2",
            &MODEL_PARAMS::createPbBeta2, psc_exponent, "PSC stress exponent [-]", caller, deprecated);
      }
      if (any_ageing) {
        name_ageing_threshold_ = connect_renamed(registry, "pbAgeingThreshold", &MODEL_PARAMS::createPbAgeingThreshold,
            "pbBeta1", &MODEL_PARAMS::createPbBeta1, ageing_threshold, "ageing activation ratio [-]", caller, deprecated);
        name_ageing_exponent_ = connect_renamed(registry, "pbAgeingExponent", &MODEL_PARAMS::createPbAgeingExponent,
            "pbBeta2", &MODEL_PARAMS::createPbBeta2, ageing_exponent, "ageing exponent [-]", caller, deprecated);
        name_ageing_rate_ = connect_renamed(registry, "pbAgeingRate", &MODEL_PARAMS::createPbAgeingRate,
            "pbBeta3", &MODEL_PARAMS::createPbBeta3, ageing_rate, "ageing rate of strength loss [1/s]", caller, deprecated);
      }
      if (deprecated) warned_deprecated_ = true;   // one set of warnings per run of the deck, not per run command
      for (int a = 1; a <= nt; ++a)
        for (int b = 1; b <= nt; ++b) {
          const int d = has_degr ? (int) degradation[a][b] : 0;
          if (d == geomech::bdeg::DEGRADE_PSC) {
            if (!(sigma_a[a][b] >= 0.0)) param_error("pbCorrosionThreshold", "must be >= 0", a, b);
            if (!(sigma_a[a][b] < sc_mean[a][b]))
              param_error("pbCorrosionThreshold", "must be below pbTensileStrength (sigma_a < sigma_c)", a, b);
            if (!(psc_rate[a][b] >= 0.0)) param_error(name_psc_rate_.c_str(), "must be >= 0", a, b);
            if (!(psc_exponent[a][b] >= 0.0)) param_error(name_psc_exponent_.c_str(), "must be >= 0", a, b);
            if (has_corrosion_stress_ && corrosion_stress_[a][b] != geomech::pbond::CORROSION_MAX &&
                corrosion_stress_[a][b] != geomech::pbond::CORROSION_AXIAL)
              param_error("pbCorrosionStress", "must be 0 (maximum tensile stress, bending included) or 1 (axial)", a, b);
          } else if (d == geomech::bdeg::DEGRADE_AGEING) {
            if (!(ageing_threshold[a][b] >= 0.0 && ageing_threshold[a][b] < 1.0))
              param_error(name_ageing_threshold_.c_str(), "(ageing activation ratio) must be >= 0 and < 1", a, b);
            if (!(ageing_exponent[a][b] >= 0.0)) param_error(name_ageing_exponent_.c_str(), "must be >= 0", a, b);
            if (!(ageing_rate[a][b] >= 0.0)) param_error(name_ageing_rate_.c_str(), "must be >= 0", a, b);
          }
        }

      fix_ = static_cast<LAMMPS_NS::FixParallelBond*>(modify->find_fix_style("parallel/bond", 0));
      if (!fix_)
        error->all(FLERR, "cohesion model parallel/bond requires a fix parallel/bond (bond creation, creep clock, crack log)");
      neighbor->register_contact_dist_factor(kMinContactDistanceFactor);
    }

    inline void endSurfacesIntersect(SurfacesIntersectData &, ForceData&, ForceData&) {}
    void beginPass(SurfacesIntersectData&, ForceData&, ForceData&) { if (!is_wall_) fix_->begin_pass(); }
    void endPass(SurfacesIntersectData&, ForceData&, ForceData&) {}

    void surfacesIntersect(SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
      if (is_wall_) return;
      if (act(sidata, i_forces, j_forces)) {
        // forces are applied by pair gran anyway in the touching branch
      }
    }

    void surfacesClose(SurfacesCloseData & scdata, ForceData & i_forces, ForceData & j_forces)
    {
      if (is_wall_) return;
      if (act(scdata, i_forces, j_forces)) scdata.has_force_update = true;
    }

  private:
    template<typename CREATOR>
    void connect(PropertyRegistry & registry, const char *name, CREATOR c, double ** & var, const char *caller)
    {
      registry.registerProperty(name, c);
      registry.connect(name, var, caller);
    }
    template<typename CREATOR>
    bool optional(PropertyRegistry & registry, const char *name, CREATOR c, double ** & var, const char *caller)
    {
      if (!modify->find_fix_property(name, "property/global", "peratomtypepair", 0, 0, caller, false)) return false;
      connect(registry, name, c, var, caller);
      return true;
    }
    bool has_property(const char *name, const char *caller)
    {
      return modify->find_fix_property(name, "property/global", "peratomtypepair", 0, 0, caller, false) != NULL;
    }

    // A renamed parameter: connect `name`, or its deprecated `old_name` (WARNING, once per model
    // instance). Both given: ERROR. Neither: ERROR naming the new name. Returns the name read (for
    // the range-check messages).
    template<typename C1, typename C2>
    std::string connect_renamed(PropertyRegistry & registry, const char *name, C1 c_new, const char *old_name,
                                C2 c_old, double ** & var, const char *meaning, const char *caller, bool &deprecated)
    {
      char msg[512];
      const bool has_new = has_property(name, caller), has_old = has_property(old_name, caller);
      if (has_new && has_old) {
        snprintf(msg, sizeof(msg), "cohesion model parallel/bond: both %s and its deprecated name %s are given "
                 "(%s); give %s only", name, old_name, meaning, name);
        errbuf_ = msg;
        error->all(FLERR, errbuf_.c_str());
      }
      if (!has_new && !has_old) {
        snprintf(msg, sizeof(msg), "cohesion model parallel/bond: pbDegradation needs %s (%s): fix property/global "
                 "%s peratomtypepair N ...", name, meaning, name);
        errbuf_ = msg;
        error->all(FLERR, errbuf_.c_str());
      }
      if (has_new) {
        connect(registry, name, c_new, var, caller);
        return name;
      }
      if (!warned_deprecated_ && comm->me == 0) {
        snprintf(msg, sizeof(msg), "cohesion model parallel/bond: %s is deprecated; read as %s (%s) on the type "
                 "pairs of this law; rename it to %s", old_name, name, meaning, name);
        error->warning(FLERR, msg);
      }
      deprecated = true;
      connect(registry, old_name, c_old, var, caller);
      return std::string(old_name) + " (read as " + name + ")";
    }

    void param_error(const char *name, const char *what, int a, int b)
    {
      char msg[320];
      snprintf(msg, sizeof(msg), "cohesion model parallel/bond: %s %s (type pair %d %d)", name, what, a, b);
      errbuf_ = msg;                 // error->all may use the text after this frame is gone
      error->all(FLERR, errbuf_.c_str());
    }

    // the bond of one pair: create / update / degrade / break / apply. true if it added loads.
    // Dispatch once per pair on whether any type pair degrades (set in connectToProperties):
    // without degradation the creep-time bookkeeping is not compiled into the bond update.
    inline bool act(SurfacesCloseData & d, ForceData & i_forces, ForceData & j_forces)
    {
      return any_degradation_ ? act_t<true>(d, i_forces, j_forces) : act_t<false>(d, i_forces, j_forces);
    }

    template<bool DEGRADE>
    bool act_t(SurfacesCloseData & d, ForceData & i_forces, ForceData & j_forces)
    {
      if (!d.contact_history)
        error->one(FLERR, "cohesion model parallel/bond: the pair has no contact history (pair gran without history?)");
      double * const h = &d.contact_history[history_offset];
      const int state = (int) h[H_STATE];
      if (state == STATE_BROKEN) {
        if (d.contact_flags) *d.contact_flags |= CONTACT_COHESION_MODEL;   // keep "broken" record
        return false;
      }
      const int i = d.i, j = d.j;
      const int itype = d.itype, jtype = d.jtype;
      int * const tag = atom->tag;
      const bool counts_here = force->newton_pair || j < atom->nlocal || tag[i] < tag[j];
      const double r = std::sqrt(d.rsq);
      const double Ri = d.radi, Rj = d.radj;

      if (state == STATE_NONE) {
        if (!fix_->create_now()) {
          if (d.contact_flags) *d.contact_flags &= ~CONTACT_COHESION_MODEL;
          return false;
        }
        const int gb = fix_->bond_groupbit();
        const int *mask = atom->mask;
        if (!(mask[i] & gb) || !(mask[j] & gb) || r - (Ri + Rj) > fix_->gap()
            || (bondable && bondable[itype][jtype] == 0.0)) {
          if (d.contact_flags) *d.contact_flags &= ~CONTACT_COHESION_MODEL;
          return false;
        }
        create(h, tag[i], tag[j], itype, jtype, Ri, Rj);
        if (counts_here) fix_->note_created();
      }
      if (d.contact_flags) *d.contact_flags |= CONTACT_COHESION_MODEL;

      // geometry from what pair gran has already computed: delta = x_i - x_j, rsq = |delta|²
      // one division for both 1/r and r/(Ri+Rj): q = 1/(r·(Ri+Rj))
      const double q = 1.0 / (r * (Ri + Rj));
      const double rinv = q * (Ri + Rj);
      const double n[3] = {d.delta[0] * rinv, d.delta[1] * rinv, d.delta[2] * rinv};
      const double r_over_sum = q * d.rsq;
      const double di = Ri * r_over_sum, dj = Rj * r_over_sum;   // d_i = r·Ri/(Ri+Rj)

      geomech::pbond::State s;
      s.Fn = h[H_FN]; s.Mt = h[H_MT];
      for (int c = 0; c < 3; ++c) { s.Fs[c] = h[H_FS + c]; s.Mb[c] = h[H_MB + c]; }
      geomech::pbond::Geometry g = geomech::pbond::geometry_from_radius(h[H_R]);

      if (d.shearupdate && d.computeflag) {
        double * const vi = atom->v[i], * const vj = atom->v[j];
        double * const wi = atom->omega[i], * const wj = atom->omega[j];
        const double dt = update->dt;
        const geomech::pbond::Stiffness k = {kn[itype][jtype], ks[itype][jtype]};
        double vrel[3];
        geomech::pbond::rotate_with_bond_plane(s, n, wi, wj, dt);
        if (DEGRADE && any_kelvin_ && kelvin_ratio_[itype][jtype] > 0.0)
          geomech::bkelvin::carry_with_bond_plane(&h[H_KS], n, wi, wj, dt);
        geomech::pbond::contact_velocity(n, di, dj, vi, vj, wi, wj, vrel);
        geomech::pbond::increment(s, g, k, n, vrel, wi, wj, dt);
      }

      geomech::pbond::Stress st = {0.0, 0.0};
      double max_cdt = geomech::bdeg::unlimited(), max_kelvin_cdt = geomech::bdeg::unlimited();
      if (DEGRADE) {
        // time-dependent degradation over the creep increment of this force evaluation
        st = geomech::pbond::max_stress(s, geomech::pbond::stress_factors(g));
        const int mode_d = (int) degradation[itype][jtype];
        const double cdt = fix_->creep_dt_now();
        if (any_kelvin_) {
          // bond creep: the Kelvin element takes up load from the springs over the increment
          const geomech::bkelvin::KelvinParams kp = {kelvin_ratio_[itype][jtype], kelvin_time_[itype][jtype]};
          if (geomech::bkelvin::active(kp)) {
            if (cdt > 0.0) {
              const double a = geomech::bkelvin::step_fraction(cdt, kp);
              geomech::bkelvin::step(s.Fn, h[H_KN], kp.ratio, a);
              geomech::bkelvin::step3(s.Fs, &h[H_KS], kp.ratio, a);
              st = geomech::pbond::max_stress(s, geomech::pbond::stress_factors(g));
            }
            max_kelvin_cdt = geomech::bkelvin::max_dt(kp, fix_->creep_fraction());
          }
        }
        if (mode_d == geomech::bdeg::DEGRADE_PSC) {
          const geomech::bdeg::PscParams p = {sigma_a[itype][jtype], psc_rate[itype][jtype], psc_exponent[itype][jtype]};
          const int cmode = has_corrosion_stress_ ? (int) corrosion_stress_[itype][jtype] : geomech::pbond::CORROSION_MAX;
          double sig = geomech::pbond::corrosion_stress(cmode, s, geomech::pbond::stress_factors(g), st);
          if (cdt > 0.0 && st.sigma < h[H_SC]) {
            const double D = geomech::bdeg::psc_advance(2.0 * h[H_R], sig, h[H_SC], p, cdt);
            h[H_R] = 0.5 * D;
            g = geomech::pbond::geometry_from_radius(h[H_R]);
            const geomech::pbond::StressFactors f = geomech::pbond::stress_factors(g);
            st = geomech::pbond::max_stress(s, f);
            sig = geomech::pbond::corrosion_stress(cmode, s, f, st);
          }
          max_cdt = geomech::bdeg::psc_max_dt(2.0 * h[H_R], sig, h[H_SC], p, fix_->creep_fraction());
        } else if (mode_d == geomech::bdeg::DEGRADE_AGEING) {
          const geomech::bdeg::AgeingParams p = {ageing_threshold[itype][jtype], ageing_exponent[itype][jtype],
                                        ageing_rate[itype][jtype]};
          if (cdt > 0.0 && st.sigma < h[H_SC]) {
            h[H_G] = geomech::bdeg::ageing_advance(h[H_G], st.sigma, h[H_SC0], p, cdt);
            const double f = geomech::bdeg::ageing_factor(h[H_G], p);
            h[H_SC] = h[H_SC0] * f;
            h[H_TC] = h[H_TC0] * f;
          }
          max_cdt = geomech::bdeg::ageing_max_dt(h[H_G], st.sigma, h[H_SC0], p, fix_->creep_fraction());
        }
        if (max_kelvin_cdt < max_cdt) max_cdt = max_kelvin_cdt;
      }

      // break check: the exact stresses only where the division-free pre-test cannot exclude
      // a break (geomech::pbond::may_break; the decision equals max_stress + break_mode)
      int mode = geomech::pbond::BREAK_NONE;
      if (DEGRADE || !(h[H_R] > 0.0) || geomech::pbond::may_break(s, g, h[H_SC], h[H_TC])) {
        if (!DEGRADE) st = geomech::pbond::max_stress(s, geomech::pbond::stress_factors(g));
        mode = (h[H_R] > 0.0) ? geomech::pbond::break_mode(st, h[H_SC], h[H_TC]) : geomech::pbond::BREAK_TENSILE;
      }
      if (mode == geomech::pbond::BREAK_NONE && r > kSeparationBreakRatio * neighbor->contactDistanceFactor * (Ri + Rj))
        mode = geomech::pbond::BREAK_TENSILE;
      if (mode != geomech::pbond::BREAK_NONE) {
        if (counts_here) {
          double ** const x = atom->x;
          const double xc[3] = {x[i][0] - di * n[0], x[i][1] - di * n[1], x[i][2] - di * n[2]};
          fix_->record_break(mode, tag[i], tag[j], xc, st.sigma, st.tau, h[H_SC], h[H_TC]);
        }
        for (int c = H_R; c < H_N; ++c) h[c] = 0.0;
        h[H_STATE] = STATE_BROKEN;
        return false;
      }
      if (counts_here) {
        if (DEGRADE) fix_->note_bond(max_cdt);
        else fix_->note_intact();
      }

      h[H_FN] = s.Fn; h[H_MT] = s.Mt;
      for (int c = 0; c < 3; ++c) { h[H_FS + c] = s.Fs[c]; h[H_MB + c] = s.Mb[c]; }

      double Fi[3], Ti[3], Tj[3];
      geomech::pbond::loads(s, n, di, dj, Fi, Ti, Tj);
      for (int c = 0; c < 3; ++c) {
        i_forces.delta_F[c] += Fi[c];
        i_forces.delta_torque[c] += Ti[c];
        j_forces.delta_F[c] -= Fi[c];
        j_forces.delta_torque[c] += Tj[c];
      }
      return true;
    }

    void create(double *h, int tag_i, int tag_j, int itype, int jtype, double Ri, double Rj)
    {
      const long seed = fix_->seed();
      h[H_STATE] = STATE_BONDED;
      h[H_R] = geomech::pbond::bond_radius(lambda[itype][jtype], Ri, Rj);
      const int dist = has_strength_dist_ ? (int) strength_dist_[itype][jtype] : geomech::pbond::STRENGTH_NORMAL;
      h[H_SC0] = h[H_SC] = geomech::pbond::draw_strength(dist, sc_mean[itype][jtype], sc_sd[itype][jtype], tag_i, tag_j, seed, kStreamTensile);
      h[H_TC0] = h[H_TC] = geomech::pbond::draw_strength(dist, tc_mean[itype][jtype], tc_sd[itype][jtype], tag_i, tag_j, seed, kStreamShear);
      h[H_G] = 0.0;
      for (int c = H_FN; c < H_N; ++c) h[c] = 0.0;
    }

    std::string errbuf_;
    bool is_wall_;
    bool any_degradation_;       // some type pair has pbDegradation psc or ageing
    int history_offset;
    LAMMPS_NS::FixParallelBond *fix_;
    double **lambda, **kn, **ks, **sc_mean, **sc_sd, **tc_mean, **tc_sd;
    double **bondable, **degradation, **sigma_a;
    double **psc_rate, **psc_exponent;                           // psc: β1 [m/s], β2 [-]
    double **ageing_threshold, **ageing_exponent, **ageing_rate; // ageing: β1 [-], β2 [-], β3 [1/s]
    double **corrosion_stress_;                                  // psc: 0 σ̄max, 1 axial (optional)
    double **strength_dist_;                                     // 0 normal, 1 Weibull (optional)
    double **kelvin_ratio_, **kelvin_time_;                      // bond creep: φ [-], τ [s] (optional)
    bool any_kelvin_ = false;                                    // some type pair has pbKelvinRatio > 0
    bool has_corrosion_stress_ = false, has_strength_dist_ = false;
    std::string name_psc_rate_, name_psc_exponent_;              // the deck's names (old or new)
    std::string name_ageing_threshold_, name_ageing_exponent_, name_ageing_rate_;
    bool warned_deprecated_;
  };

}
}

#endif
#endif
