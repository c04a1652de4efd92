#include "closure/sb_closure.h"
#include <math.h>
#include <string.h>

#define SB_PI 3.14159265358979323846

double sb_closure_reynolds(double eps_g, double rho_g, double slip, double d, double mu_g) {
  return eps_g * rho_g * fabs(slip) * d / mu_g;
}

static double sb_cg3(const SbDragInput *in) {
  return in->cg * in->cg * in->cg;
}

/* Beetstra, van der Hoef and Kuipers (2007), AIChE J. 53, 489, eq. 16, as in
 * CFDEMcoupling-PFM BeetstraDrag::F:
 * F = 10 phi/eps^2 + eps^2 (1 + 1.5 phi^0.5)
 *   + 0.413 Re/(24 eps^2) (1/eps + 3 eps phi + 8.4 Re^-0.343) / (1 + 10^(3 phi) Re^-(1+4 phi)/2) */
double sb_closure_beetstra_f(double eps_g, double re) {
  double phi = 1.0 - eps_g, e2 = eps_g * eps_g;
  double f = 10.0 * phi / e2 + e2 * (1.0 + 1.5 * sqrt(phi));
  if (re > 0.0) { /* the powers as exponentials of one ln Re */
    double lr = log(re);
    f += 0.413 * re / (24.0 * e2) * (1.0 / eps_g + 3.0 * eps_g * phi + 8.4 * exp(-0.343 * lr)) /
         (1.0 + exp(3.0 * phi * M_LN10 - 0.5 * (1.0 + 4.0 * phi) * lr));
  }
  return f;
}

/* CFDEMcoupling-PFM BeetstraDrag: beta = F(eps, Re) 3 pi mu eps d, times cg^3. */
double sb_closure_drag_beetstra(const SbDragInput *in) {
  double re = sb_closure_reynolds(in->eps_g, in->rho_g, in->slip, in->d, in->mu_g);
  return sb_closure_beetstra_f(in->eps_g, re) * 3.0 * SB_PI * in->mu_g * in->eps_g * in->d *
         sb_cg3(in);
}

/* Gidaspow (1994) as in CFDEMcoupling-PFM GidaspowDrag (sphericity 1): beta = V_p beta_P with
 * V_p = pi d^3/6 and, per unit particle volume,
 *   eps > 0.8 (Wen-Yu):  beta_P = 3/4 Cd rho eps |slip| eps^-2.65 / d,
 *                        Cd = 24/Re (1 + 0.15 Re^0.687)  (no Cd = 0.44 cap, as in PFM)
 *   eps <= 0.8 (Ergun):  beta_P = 150 (1-eps) mu/(eps d^2) + 1.75 rho |slip|/d. */
double sb_closure_drag_gidaspow(const SbDragInput *in) {
  const double eps = in->eps_g, d = in->d, mu = in->mu_g, rho = in->rho_g, u = fabs(in->slip);
  double betaP;
  if (eps > SB_GIDASPOW_SWITCH) {
    double re = sb_closure_reynolds(eps, rho, u, d, mu);
    double cd_u = 24.0 * mu / (rho * d * eps) * (1.0 + 0.15 * pow(re, 0.687)); /* Cd |slip| */
    betaP = 0.75 * rho * eps * cd_u / (d * pow(eps, 2.65));
  } else {
    betaP = 150.0 * (1.0 - eps) * mu / (eps * d * d) + 1.75 * rho * u / d;
  }
  return SB_PI * d * d * d / 6.0 * betaP * sb_cg3(in);
}

/* Di Felice (1994) as in CFDEMcoupling-PFM DiFeliceDrag:
 * Cd = (0.63 + 4.8 Re^-0.5)^2, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2/2),
 * beta = pi/8 Cd rho d^2 eps^(2-chi) |slip|.  Cd |slip| = (0.63 |slip|^0.5 + 4.8 (mu/(rho eps
 * d))^0.5)^2 keeps the limit slip -> 0 finite (chi -> 3.7). */
double sb_closure_drag_difelice(const SbDragInput *in) {
  const double eps = in->eps_g, d = in->d, mu = in->mu_g, rho = in->rho_g, u = fabs(in->slip);
  double re = sb_closure_reynolds(eps, rho, u, d, mu);
  double chi = 3.7;
  if (re > 0.0) {
    double l = 1.5 - log10(re);
    chi -= 0.65 * exp(-0.5 * l * l);
  }
  double s = 0.63 * sqrt(u) + 4.8 * sqrt(mu / (rho * eps * d));
  return 0.125 * SB_PI * s * s * rho * d * d * pow(eps, 2.0 - chi) * sb_cg3(in);
}

/* Koch and Hill (2001) as in CFDEMcoupling-PFM KochHillDrag (Re on the diameter, hence the
 * 0.5 on F3, van Buijtenen et al. 2011):
 *   phi < 0.4: F0 = (1 + 3 (phi/2)^0.5 + 135/64 phi ln phi + 16.14 phi)
 *                   / (1 + 0.681 phi - 8.48 phi^2 + 8.16 phi^3)
 *   else       F0 = 10 phi/eps^3
 *   F3 = 0.0673 + 0.212 phi + 0.0232/eps^5,  F = eps (F0 + F3 Re/2)
 *   beta = V_p 18 mu eps F/d^2, V_p = pi d^3/6  (i.e. 3 pi mu d eps F). */
double sb_closure_drag_kochhill(const SbDragInput *in) {
  const double eps = in->eps_g, d = in->d, mu = in->mu_g;
  double phi = 1.0 - eps;
  if (phi < 1e-15) phi = 1e-15; /* PFM's SMALL: phi ln phi -> 0 */
  double re = sb_closure_reynolds(eps, in->rho_g, in->slip, d, mu);
  double F0;
  if (phi < 0.4)
    F0 = (1.0 + 3.0 * sqrt(phi / 2.0) + 135.0 / 64.0 * phi * log(phi) + 16.14 * phi) /
         (1.0 + 0.681 * phi - 8.48 * phi * phi + 8.16 * phi * phi * phi);
  else
    F0 = 10.0 * phi / (eps * eps * eps);
  double F3 = 0.0673 + 0.212 * phi + 0.0232 / pow(eps, 5.0);
  double F = eps * (F0 + 0.5 * F3 * re);
  return SB_PI * d * d * d / 6.0 * 18.0 * mu * eps * F / (d * d) * sb_cg3(in);
}

/* Schiller and Naumann (1933), single particle, as in CFDEMcoupling-PFM SchillerNaumannDrag:
 * Re_p = rho |slip| d/mu (no eps), Cd = max(0.44, 24/Re_p (1 + 0.15 Re_p^0.687)),
 * beta = pi/8 Cd rho d^2 |slip|  (-> 3 pi mu d, Stokes, as Re_p -> 0). */
double sb_closure_drag_schiller_naumann(const SbDragInput *in) {
  const double d = in->d, mu = in->mu_g, rho = in->rho_g, u = fabs(in->slip);
  double re = rho * u * d / mu;
  double cd_u = 24.0 * mu / (rho * d) * (1.0 + 0.15 * pow(re, 0.687)); /* Cd |slip| */
  if (cd_u < 0.44 * u) cd_u = 0.44 * u;
  return 0.125 * SB_PI * cd_u * rho * d * d * sb_cg3(in);
}

static const struct {
  const char *name;
  SbDragLaw law;
} sb_drag_laws[] = {
    {"beetstra", sb_closure_drag_beetstra},
    {"gidaspow", sb_closure_drag_gidaspow},
    {"difelice", sb_closure_drag_difelice},
    {"kochhill", sb_closure_drag_kochhill},
    {"schiller-naumann", sb_closure_drag_schiller_naumann},
};

SbDragLaw sb_closure_drag_find(const char *name) {
  if (!name) return NULL;
  for (size_t i = 0; i < sizeof sb_drag_laws / sizeof sb_drag_laws[0]; i++)
    if (!strcmp(name, sb_drag_laws[i].name)) return sb_drag_laws[i].law;
  return NULL;
}

const char *sb_closure_drag_names(void) {
  return "beetstra|gidaspow|difelice|kochhill|schiller-naumann";
}
