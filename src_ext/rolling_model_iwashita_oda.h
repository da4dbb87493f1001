/* ----------------------------------------------------------------------
   rolling_friction iwashita_oda -- Bardet/Li rolling stiffness with the Iwashita-Oda/Li moment cap
   (geomech src_ext for LIGGGHTS-PUBLIC 3.8.0)

   Seed 003: Wang, Lau & Gao (2014), Granular Matter 16, DOI 10.1007/s10035-014-0514-4, §2.1.3,
   Eq 9-12, Table 1 (Jn = 0.8, eta = 0.15).

     Eq 9   M = 2*R*N*Jn*theta_r                         (Bardet & Huang)
     Eq 10  dM1 = -2*Jn*N*(R1*w1' - R2*w2')*dt = -dM2     (Li)
     Eq 12  |M| <= eta*min(R1,R2)*N                       (Li, after Iwashita & Oda Eq 11)

   3D reading (details in src_ext/kernels/rolling_kernel.h): w_i' = w_i - w_c, w_c = n x (v2-v1)/d the
   rotation rate of the branch vector (n from 1 to 2, d the centre distance), all three directions of
   the moment (the twisting part with the objective relative spin 2*R1*R2/(R1+R2)*(w1-w2).n), cap on
   the magnitude of the 3D moment vector. The stored moment is projected onto the current contact
   plane every step; the twisting part is stored as a scalar along n. Wall contacts use the limit
   R2 -> infinity for a non-rotating wall (W = R1*w1_t + n x (v_wall - v1) + 2*R1*(w1.n) n);
   switch rolling off at walls with `rolling_friction off` in fix wall/gran.
   N is the elastic normal force kn*delta_n of the normal model (normal dashpot excluded).

   Units: Jn, eta dimensionless; M in force*length.

   Parameters (fix property/global ... peratomtypepair n ...):
     coefficientRollingJn           Jn  >= 0   required
     coefficientRotationalSliding   eta >= 0   required
     coefficientRollingDamping      beta >= 0  only with rollingDamping on: damping ratio of the
                                               optional rolling dashpot (rolling_kernel.h)
   Model keywords: torsionTorque on|off (default on = the paper's three directions; off drops the
   twisting part); rollingDamping on|off (default off: no dashpot, the results of seed 003's model
   bit for bit; on: the viscous rolling damper of Iwashita & Oda 1998, M_d = -c*W below the cap,
   c = 2*beta*sqrt(2*Jn*N*J), J = 1/(R1/I1 + R2/I2)).

   History slots (per contact): rolling_Mx rolling_My rolling_Mz (moment on particle i, in the contact
   plane), rolling_Mtwist (moment on particle i along the normal e_n = (x_i - x_j)/r).
------------------------------------------------------------------------- */

#ifdef ROLLING_MODEL
ROLLING_MODEL(ROLLING_IWASHITA_ODA,iwashita_oda,12)
#else
#ifndef ROLLING_MODEL_IWASHITA_ODA_H_
#define ROLLING_MODEL_IWASHITA_ODA_H_

#include "contact_models.h"
#include "rolling_model_base.h"
#include <cmath>
#include "update.h"
#include "atom.h"
#include "error.h"
#include "global_properties.h"
#include "rolling_kernel.h"

namespace LIGGGHTS {
namespace ContactModels
{
  namespace IwashitaOdaProps {
    static MatrixProperty * createJn(PropertyRegistry & registry, const char * caller, bool sanity_checks)
    {
      return MODEL_PARAMS::createPerTypePairProperty(registry, "coefficientRollingJn", caller);
    }
    static MatrixProperty * createEta(PropertyRegistry & registry, const char * caller, bool sanity_checks)
    {
      return MODEL_PARAMS::createPerTypePairProperty(registry, "coefficientRotationalSliding", caller);
    }
    static MatrixProperty * createBeta(PropertyRegistry & registry, const char * caller, bool sanity_checks)
    {
      return MODEL_PARAMS::createPerTypePairProperty(registry, "coefficientRollingDamping", caller);
    }
  }

  template<>
  class RollingModel<ROLLING_IWASHITA_ODA> : public RollingModelBase
  {
  public:
    RollingModel(class LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase * c) :
        RollingModelBase(lmp, hsetup, c), Jn_(NULL), eta_(NULL), beta_(NULL), torsion_(true), damping_(false)
    {
      history_offset = hsetup->add_history_value("rolling_Mx", "1");
      hsetup->add_history_value("rolling_My", "1");
      hsetup->add_history_value("rolling_Mz", "1");
      // a moment along e_n on i is the same vector seen from j (e_n flips, the moment on j flips too)
      hsetup->add_history_value("rolling_Mtwist", "0");
      c->add_history_offset("rolling_iwashita_oda", history_offset);
    }

    void registerSettings(Settings& settings)
    {
      settings.registerOnOff("torsionTorque", torsion_, true);
      settings.registerOnOff("rollingDamping", damping_, false);
    }

    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}

    void connectToProperties(PropertyRegistry & registry)
    {
      registry.registerProperty("coefficientRollingJn", &IwashitaOdaProps::createJn);
      registry.registerProperty("coefficientRotationalSliding", &IwashitaOdaProps::createEta);
      registry.connect("coefficientRollingJn", Jn_, "rolling_friction iwashita_oda");
      registry.connect("coefficientRotationalSliding", eta_, "rolling_friction iwashita_oda");
      if (damping_)
      {
        registry.registerProperty("coefficientRollingDamping", &IwashitaOdaProps::createBeta);
        registry.connect("coefficientRollingDamping", beta_, "rolling_friction iwashita_oda rollingDamping on");
      }
      // fix property/global reads its values with atof (1e400 -> inf): finiteness is checked here
      const int n = registry.max_type();
      for (int i = 1; i <= n; i++)
        for (int j = 1; j <= n; j++)
        {
          if (!(Jn_[i][j] >= 0.0) || !std::isfinite(Jn_[i][j]))
            error->all(FLERR, "rolling_friction iwashita_oda: parameter coefficientRollingJn (Jn) must be >= 0 and finite");
          if (!(eta_[i][j] >= 0.0) || !std::isfinite(eta_[i][j]))
            error->all(FLERR, "rolling_friction iwashita_oda: parameter coefficientRotationalSliding (eta) must be >= 0 and finite");
          if (damping_ && (!(beta_[i][j] >= 0.0) || !std::isfinite(beta_[i][j])))
            error->all(FLERR, "rolling_friction iwashita_oda: parameter coefficientRollingDamping (beta, damping ratio of rollingDamping on) must be >= 0 and finite");
        }
      if (force->cg_active())
        error->cg(FLERR, "rolling_friction iwashita_oda");
    }

    // The common case, kept small so that the compiler can inline it into the pair loop: particle
    // pair, pass that updates history. Fused kinematics + step (rolling_kernel.h pair_step), called
    // with LIGGGHTS's normal e_n (from j to i) and dv = v_i - v_j, so that the stored twist is the
    // moment along e_n as it is (pair_step's sign symmetry). Walls and passes without history update
    // go to surfacesIntersectGeneral.
    inline void surfacesIntersect(SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
      using namespace geomech::rolling;
      if (sidata.is_wall || !(sidata.computeflag && sidata.shearupdate))
      {
        surfacesIntersectGeneral(sidata, i_forces, j_forces);
        return;
      }
      if(sidata.contact_flags) *sidata.contact_flags |= CONTACT_ROLLING_MODEL;
      double * const hist = &sidata.contact_history[history_offset];
      const double Nel = sidata.kn * sidata.deltan;
      const double N = Nel > 0.0 ? Nel : 0.0;
      Params p;
      p.Jn = Jn_[sidata.itype][sidata.jtype];
      p.eta = eta_[sidata.itype][sidata.jtype];
      const double * const vi = sidata.v_i;
      const double * const vj = sidata.v_j;
      const double dv[3] = { vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2] };
      State st;
      st.Mt[0] = hist[0]; st.Mt[1] = hist[1]; st.Mt[2] = hist[2];
      st.Mtw = hist[3];
      double M[3];
      const bool sliding = pair_step(st, p, sidata.en, sidata.omega_i, sidata.omega_j, dv, sidata.radi,
                                     sidata.radj, sidata.rinv, N, update->dt, torsion_, M);
      if (damping_)
      {
        double W[3];
        pair_step_rolling_velocity(sidata.en, sidata.omega_i, sidata.omega_j, dv, sidata.radi, sidata.radj,
                                   sidata.rinv, torsion_, W);
        const double J = pair_inertia_per_length(sidata.mi, sidata.radi, sidata.mj, sidata.radj);
        add_dashpot(sliding, dashpot_coefficient(p, beta_[sidata.itype][sidata.jtype], N, J), W, M);
      }
      hist[0] = st.Mt[0]; hist[1] = st.Mt[1]; hist[2] = st.Mt[2];
      hist[3] = st.Mtw;
      for (int k = 0; k < 3; k++)
      {
        i_forces.delta_torque[k] += M[k];
        j_forces.delta_torque[k] -= M[k];
      }
    }

    // Walls (kinematics of a non-rotating wall), and passes that must not update history (moment of
    // the stored state, re-capped); in the kernel's orientation: n12 from particle 1 = i to
    // particle 2 = j or the wall, twist along n12 = -e_n.
    void surfacesIntersectGeneral(SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
      using namespace geomech::rolling;
      if(sidata.contact_flags) *sidata.contact_flags |= CONTACT_ROLLING_MODEL;
      double * const hist = &sidata.contact_history[history_offset];
      const double * const en = sidata.en;
      const double n12[3] = { -en[0], -en[1], -en[2] };
      const double R1 = sidata.radi;
      const double R2 = sidata.is_wall ? R1 : sidata.radj;  // min(R1, R_wall = inf) = R1
      const double Nel = sidata.kn * sidata.deltan;
      const double N = Nel > 0.0 ? Nel : 0.0;
      Params p;
      p.Jn = Jn_[sidata.itype][sidata.jtype];
      p.eta = eta_[sidata.itype][sidata.jtype];
      const bool update_history = sidata.computeflag && sidata.shearupdate;

      State st;
      st.Mt[0] = hist[0]; st.Mt[1] = hist[1]; st.Mt[2] = hist[2];
      st.Mtw = -hist[3];

      double M[3];
      if (update_history)
      {
        double W[3];
        wall_rolling_velocity(R1, sidata.omega_i, sidata.v_i, sidata.v_j, n12, W);
        if (!torsion_)
        {
          const double Wn = W[0]*n12[0] + W[1]*n12[1] + W[2]*n12[2];
          for (int k = 0; k < 3; k++) W[k] -= Wn*n12[k];
        }
        StepResult r = step(st, p, n12, W, N, R1, R2, update->dt);
        for (int k = 0; k < 3; k++) M[k] = r.M[k];
        if (damping_)
        {
          // the dashpot acts in passes that update the history (as the spring increment)
          const double J = sidata.is_wall ? wall_inertia_per_length(sidata.mi, R1)
                                          : pair_inertia_per_length(sidata.mi, R1, sidata.mj, R2);
          add_dashpot(r.sliding, dashpot_coefficient(p, beta_[sidata.itype][sidata.jtype], N, J), W, M);
        }
        hist[0] = st.Mt[0]; hist[1] = st.Mt[1]; hist[2] = st.Mt[2];
        hist[3] = -st.Mtw;
      }
      else
        moment(st, p, n12, N, R1, R2, M);

      if (sidata.is_wall)
      {
        const double area_ratio = sidata.area_ratio;
        for (int k = 0; k < 3; k++) i_forces.delta_torque[k] += M[k] * area_ratio;
      }
      else
      {
        for (int k = 0; k < 3; k++)
        {
          i_forces.delta_torque[k] += M[k];
          j_forces.delta_torque[k] -= M[k];
        }
      }
    }

    void surfacesClose(SurfacesCloseData & scdata, ForceData&, ForceData&)
    {
      if(scdata.contact_flags) *scdata.contact_flags &= ~CONTACT_ROLLING_MODEL;
      if(!scdata.contact_history) return;
      double * const hist = &scdata.contact_history[history_offset];
      hist[0] = hist[1] = hist[2] = hist[3] = 0.0;
    }

    void beginPass(SurfacesIntersectData&, ForceData&, ForceData&){}
    void endPass(SurfacesIntersectData&, ForceData&, ForceData&){}

  private:
    double ** Jn_;
    double ** eta_;
    double ** beta_;
    int history_offset;
    bool torsion_;
    bool damping_;
  };
}
}
#endif // ROLLING_MODEL_IWASHITA_ODA_H_
#endif
