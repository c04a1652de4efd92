/* The contact kernel: one call per touching pair or particle-wall contact, inlined into
 * the force loops (the hot path).  Formulas: closure/sb_contact.h (LIGGGHTS `hertz`,
 * `tangential history`, `rolling_friction epsd2`):
 *   F_n = k_n delta + gamma_n u_n,  u_n the approach speed, force on i: -F_n n
 *   xi += v_t dt, projected on the tangent plane;  F_t = -k_t xi - gamma_t v_t, and when
 *   k_t |xi| > mu |F_n|: F_t = -mu |F_n| xi/|xi|, xi = -F_t/k_t (no damping while sliding)
 *   M_r -= k_r w_t dt, k_r = k_t R*^2, |M_r| <= mu_r R* |F_n|  (torque on i)
 * Inputs in one struct (LIGGGHTS' SurfacesIntersectData).
 */
#pragma once
#include <math.h>

typedef struct {
  double kn_c;    /* 4/3 Y*          : k_n = kn_c sqrt(R* delta) */
  double kt_c;    /* 8 G*            : k_t = kt_c sqrt(R* delta) */
  double gn_c;    /* -2 sqrt(5/6) beta sqrt(2 Y*): gamma_n = gn_c sqrt(sqrt(R* delta) m*) */
  double gt_c;    /* -2 sqrt(5/6) beta sqrt(8 G*) */
  double mu, mur; /* Coulomb and rolling friction coefficients */
} SbContactMat;

typedef struct {
  double n[3];  /* unit normal from i towards j (or the wall) */
  double delta; /* m, overlap > 0 */
  double r_eff, m_eff;
  double s, sm;   /* sqrt(R* delta) and sqrt(s m*), precomputed by the caller (batched) */
  double vrel[3]; /* m/s, velocity of i's contact point relative to j's */
  double wrel[3]; /* rad/s, omega_i - omega_j */
  double dt;
  const SbContactMat *mat;
  double *shear, *roll; /* history, updated */
} SbContactIn;

typedef struct {
  double fn;      /* N, normal force (positive: repulsive) */
  double ft[3];   /* N, tangential force on i */
  double elastic; /* J, 2/5 k_n delta^2 */
} SbContactOut;

/* The law on scalars (one lane of the vectorised pair loop): in: n, v (contact-point
 * velocity of i relative to j), w (omega_i - omega_j), x (shear history), m (rolling
 * torque); out: fn, f (tangential force on i), x and m updated, elastic. */
typedef struct {
  double n0, n1, n2, v0, v1, v2, w0, w1, w2, x0, x1, x2, m0, m1, m2;
  double fn, f0, f1, f2, elastic;
} SbContactVals;

static inline __attribute__((always_inline)) void
sb_dem_contact_vals(SbContactVals *c, double delta, double r_eff, double s, double sm, double dt,
                    double kn_c, double kt_c, double gn_c, double gt_c, double mu, double mur) {
  const double n0 = c->n0, n1 = c->n1, n2 = c->n2;
  const double v0 = c->v0, v1 = c->v1, v2 = c->v2;
  const double kn = kn_c * s, kt = kt_c * s;
  const double un = v0 * n0 + v1 * n1 + v2 * n2;
  const double fn = kn * delta + gn_c * sm * un;
  const double t0 = v0 - un * n0, t1 = v1 - un * n1, t2 = v2 - un * n2;
  /* shear history: integrate, then project on the tangent plane */
  double x0 = c->x0 + t0 * dt, x1 = c->x1 + t1 * dt, x2 = c->x2 + t2 * dt;
  const double xn = x0 * n0 + x1 * n1 + x2 * n2;
  x0 -= xn * n0;
  x1 -= xn * n1;
  x2 -= xn * n2;
  const double ft2 = kt * kt * (x0 * x0 + x1 * x1 + x2 * x2);
  const double fmax = mu * fabs(fn);
  /* branch free (sliding and sticking contacts mix unpredictably in a bed, and the pair
   * loop is vectorised): the square root and the division are always evaluated, of a
   * positive number */
  const int slide = ft2 > fmax * fmax;
  const double q = fmax / sqrt(slide ? ft2 : 1.0);
  const double ratio = slide ? q : 1.0;
  const double gt = slide ? 0.0 : gt_c * sm;
  x0 *= ratio;
  x1 *= ratio;
  x2 *= ratio;
  c->f0 = -kt * x0 - gt * t0;
  c->f1 = -kt * x1 - gt * t1;
  c->f2 = -kt * x2 - gt * t2;
  c->x0 = x0;
  c->x1 = x1;
  c->x2 = x2;
  /* rolling, always evaluated: with mu_r = 0 the limit is 0 and the torque stays 0 */
  const double w0 = c->w0, w1 = c->w1, w2 = c->w2;
  const double wn = w0 * n0 + w1 * n1 + w2 * n2;
  const double kr = kt * r_eff * r_eff * dt;
  double m0 = c->m0 - kr * (w0 - wn * n0), m1 = c->m1 - kr * (w1 - wn * n1),
         m2 = c->m2 - kr * (w2 - wn * n2);
  const double mr2 = m0 * m0 + m1 * m1 + m2 * m2;
  const double mmax = mur * r_eff * fabs(fn);
  const int limit = mr2 > mmax * mmax;
  const double qr = mmax / sqrt(limit ? mr2 : 1.0);
  const double rr = limit ? qr : 1.0;
  c->m0 = m0 * rr;
  c->m1 = m1 * rr;
  c->m2 = m2 * rr;
  c->fn = fn;
  c->elastic = 0.4 * kn * delta * delta;
}

static inline __attribute__((always_inline)) void sb_dem_contact(const SbContactIn *in,
                                                                 SbContactOut *out) {
  const SbContactMat *m = in->mat;
  SbContactVals c = {in->n[0],
                     in->n[1],
                     in->n[2],
                     in->vrel[0],
                     in->vrel[1],
                     in->vrel[2],
                     in->wrel[0],
                     in->wrel[1],
                     in->wrel[2],
                     in->shear[0],
                     in->shear[1],
                     in->shear[2],
                     in->roll[0],
                     in->roll[1],
                     in->roll[2],
                     0,
                     0,
                     0,
                     0,
                     0};
  sb_dem_contact_vals(&c, in->delta, in->r_eff, in->s, in->sm, in->dt, m->kn_c, m->kt_c, m->gn_c,
                      m->gt_c, m->mu, m->mur);
  in->shear[0] = c.x0;
  in->shear[1] = c.x1;
  in->shear[2] = c.x2;
  in->roll[0] = c.m0;
  in->roll[1] = c.m1;
  in->roll[2] = c.m2;
  out->fn = c.fn;
  out->ft[0] = c.f0;
  out->ft[1] = c.f1;
  out->ft[2] = c.f2;
  out->elastic = c.elastic;
}
