/* Overlaps of a settled bed as deep as the GF3 bed, against Hertz theory.
 *
 * The GF3 bed (2 kg of 650 um particles, delta_CG = 4: parcels of d = 2.6 mm, 1400 kg/m3,
 * Table 4: Y_p = 1e6 Pa, Y_w = 2e6 Pa, nu = 0.22) settles to a surface at H = 64 mm with
 * a core solid fraction phi = 0.62 (docs/validation.md).  Its vertical stress at the
 * distributor is sigma = phi rho g H = 550 Pa (the hydrostatic estimate; 2 kg on the
 * 0.2 m plate would be 624 Pa, the flared wall carries the difference).  Hertz:
 *   F = 4/3 Y* sqrt(R*) delta^(3/2),  so  delta = (3 F / (4 Y* sqrt(R*)))^(2/3),
 * pair:  Y* = Y_p / (2 (1 - nu^2)) = 5.25e5 Pa, R* = d/4;
 * plate: Y* = 1/((1 - nu^2)(1/Y_p + 1/Y_w)) = 7.0e5 Pa, R* = d/2.
 * The mean contact force follows from the stress: at the plate F = sigma / n_w (n_w plate
 * contacts per area); between parcels sigma_yy = n_c d <F n_y^2> (n_c contacts per volume,
 * n the contact normal).  The overlaps scale as sigma^(2/3) and the force distribution of
 * a granular packing has an exponential tail, so that the largest forces are several times
 * the mean.
 *
 * The rig: a 35 mm column of 3900 GF3 parcels settled as deep as GF3 (67 mm) with
 * frictionless side walls and plate (mu_w = mu_r,w = 0): the plate then carries the whole
 * weight, an exact balance to check the overlaps against.  The time step is a quarter of
 * Table 4's: at 5e-5 s this deep bed keeps a jitter of 1 cm/s (the explicit limit of the
 * tangential dashpot, docs/dem.md "Known behaviour").  Asserted:
 *  - at rest (rms speed below 2 mm/s after 0.7 s);
 *  - plate: the Hertz forces of the plate overlaps sum to the bed's weight (3 %), their
 *    mean overlap is at most (Jensen) and within 15 % of the Hertz overlap of the mean
 *    plate force;
 *  - eight horizontal slabs of contact points: the Hertz normal forces give the vertical
 *    stress sigma_yy = (1/V) sum F l n_y^2 of the weight above (10 %, the top slab
 *    excepted: the surface), i.e. the overlaps are those that carry the bed's weight;
 *  - bottom slab: the mean pair overlap is at most the Hertz overlap of the mean force that
 *    the stress gives, F = sigma / (n_c d <n_y^2>_F), and within 25 % of it (an exponential
 *    force distribution gives Gamma(5/3) = 0.90 of it);
 *  - the finding: the mean pair overlap of the bottom slab exceeds 1 % of d, the largest
 *    exceeds 2.5 %: the "no overlap above 1 % of d" cannot hold at the bottom of
 *    the GF3 bed with the paper's materials (docs/dem.md "Overlaps").
 * Printed: the overlap distribution by depth, and the GF3 prediction scaled from it. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/sb_error.h"
#include "couple/sb_run_dem.h"
#include "couple/sb_setup.h"
#include "couple/sb_walls_build.h"

#define NPARCELS 3900
#define COLUMN_D 0.035
#define NSLAB    8

static double hertz_overlap(double f, double y_eff, double r_eff) {
  return pow(3 * f / (4 * y_eff * sqrt(r_eff)), 2.0 / 3.0);
}

static void test_overlap(void **state) {
  SbCase c;
  SbSetup s;
  assert_int_equal(sb_case_load("../cases/gf3/gf3-ref.cfg", &c), 0);
  assert_int_equal(sb_case_set(c, "gas.enabled=false"), 0);
  assert_int_equal(sb_setup_read(c, &s), 0);
  memset(&s.apparatus, 0, sizeof s.apparatus);
  s.apparatus.shape = SB_SHAPE_CYLINDER;
  s.apparatus.base_diameter = s.apparatus.top_diameter = COLUMN_D;
  s.apparatus.height = 0.3;
  s.spray.n_nozzles = 0;
  s.dem.pw.friction = 0;
  s.dem.pw.rolling_friction = 0;
  s.dem.timestep = 2.5e-5; /* a quarter of Table 4's: see the header */
  const double d = sb_bed_parcel_diameter(&s.bed), r = 0.5 * d, mp = sb_bed_parcel_mass(&s.bed);
  const double g = s.dem.gravity;
  s.bed.mass = NPARCELS * mp;
  const SbMaterial *pp = &s.dem.pp, *pw = &s.dem.pw;
  const double nu = pp->poisson_ratio;
  const double y_pp = pp->youngs_modulus / (2 * (1 - nu * nu));
  const double y_pw = 1.0 / ((1 - nu * nu) / pp->youngs_modulus +
                             (1 - pw->poisson_ratio * pw->poisson_ratio) / pw->youngs_modulus);
  SbDem dem;
  assert_int_equal(sb_run_dem_build(&s, &dem), 0);
  SbParticles *p = sb_dem_particles(dem);
  const int n = p->n_owned;
  assert_int_equal(n, NPARCELS);
  assert_int_equal(sb_dem_run(dem, 28000), 0); /* 0.7 s */
  double v2 = 0, ytop = 0;
  for (int i = 0; i < n; i++) {
    for (int k = 0; k < 3; k++)
      v2 += p->v[3 * i + k] * p->v[3 * i + k];
    ytop = fmax(ytop, p->x[3 * i + 1]);
  }
  const double vrms = sqrt(v2 / n), area = M_PI * 0.25 * COLUMN_D * COLUMN_D;
  const double weight = n * mp * g;
  printf("%d parcels settled for %.2f s: rms speed %.2e m/s, top %.1f mm\n", n, sb_dem_time(dem),
         vrms, 1e3 * ytop);
  assert_true(vrms < 2e-3);

  /* plate contacts */
  int nw = 0;
  double fw = 0, dw_sum = 0, dw_max = 0;
  for (int i = 0; i < n; i++) {
    double dl = r - p->x[3 * i + 1];
    if (dl <= 0) continue;
    nw++;
    fw += 4.0 / 3.0 * y_pw * sqrt(r) * pow(dl, 1.5);
    dw_sum += dl;
    dw_max = fmax(dw_max, dl);
  }
  const double fw_mean = weight / nw, dw_pred = hertz_overlap(fw_mean, y_pw, r);
  const double dw_mean = dw_sum / nw;
  printf("plate: %d contacts (%.3f per d^2), Hertz load %.4f N of a weight of %.4f N (%+.2f %%)\n",
         nw, nw * d * d / area, fw, weight, 100 * (fw / weight - 1));
  printf("plate overlap: mean %.3f %% of d, Hertz of the mean force (%.3e N) %.3f %%, ratio "
         "%.3f; largest %.3f %%\n",
         100 * dw_mean / d, fw_mean, 100 * dw_pred / d, dw_mean / dw_pred, 100 * dw_max / d);
  assert_true(fabs(fw / weight - 1) < 0.03);
  assert_true(dw_mean / dw_pred <= 1.0 + 1e-3 && dw_mean / dw_pred > 0.85);

  /* pair contacts (brute force over the settled positions), by height of the contact point */
  /* contact points lie above the centres of the plate layer (y = r) */
  const double hbed = ytop + r, slab = (hbed - r) / NSLAB;
  long cnt[NSLAB] = {0}, above1[NSLAB] = {0};
  double dsum[NSLAB] = {0}, dmax[NSLAB] = {0}, syy[NSLAB] = {0};
  for (int i = 0; i < n; i++)
    for (int j = i + 1; j < n; j++) {
      const double *a = &p->x[3 * i], *b = &p->x[3 * j];
      double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
      double l2 = dx * dx + dy * dy + dz * dz;
      if (l2 >= d * d) continue;
      double l = sqrt(l2), dl = d - l, ny = dy / l;
      int k = (int)((0.5 * (a[1] + b[1]) - r) / slab);
      if (k < 0) k = 0;
      if (k >= NSLAB) k = NSLAB - 1;
      cnt[k]++;
      dsum[k] += dl;
      dmax[k] = fmax(dmax[k], dl);
      above1[k] += dl > 0.01 * d;
      syy[k] += 4.0 / 3.0 * y_pp * sqrt(0.25 * d) * pow(dl, 1.5) * l * ny * ny;
    }
  /* weight above each slab's middle: parcels (centres) above it */
  printf("slab [mm]   contacts  mean %%d  max %%d  >1%%d   sigma_yy(Hertz) / weight above\n");
  double ratio0 = 0, dmean0 = 0, dpred0 = 0, worst = 0;
  for (int k = 0; k < NSLAB; k++) {
    double ymid = r + (k + 0.5) * slab;
    int nab = 0;
    for (int i = 0; i < n; i++)
      nab += p->x[3 * i + 1] > ymid;
    double sig = nab * mp * g / area, vol = area * slab;
    double ratio = syy[k] / vol / sig;
    printf("%5.1f-%5.1f  %7ld  %6.3f  %6.3f  %5.1f %%  %.3f\n", 1e3 * (r + k * slab),
           1e3 * (r + (k + 1) * slab), cnt[k], cnt[k] ? 100 * dsum[k] / cnt[k] / d : 0,
           100 * dmax[k] / d, cnt[k] ? 100.0 * above1[k] / cnt[k] : 0, ratio);
    if (k < NSLAB - 1) worst = fmax(worst, fabs(ratio - 1));
    if (k == 0) {
      /* mean force from the stress of the weight above: sigma = n_c d <F n_y^2>_F <F> */
      ratio0 = ratio;
      dmean0 = dsum[0] / cnt[0];
      double fsum = 0, fny2 = 0;
      for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
          const double *a = &p->x[3 * i], *b = &p->x[3 * j];
          double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
          double l2 = dx * dx + dy * dy + dz * dz;
          if (l2 >= d * d || 0.5 * (a[1] + b[1]) >= r + slab) continue;
          double l = sqrt(l2), f = 4.0 / 3.0 * y_pp * sqrt(0.25 * d) * pow(d - l, 1.5);
          fsum += f;
          fny2 += f * dy * dy / l2;
        }
      double fabric = fny2 / fsum; /* force-weighted <n_y^2> */
      double fmean = sig / (cnt[0] / vol * d * fabric);
      dpred0 = hertz_overlap(fmean, y_pp, 0.25 * d);
      printf("bottom slab: force-weighted <n_y^2> %.3f, mean force from the stress %.3e N, "
             "Hertz overlap %.3f %% of d, measured mean %.3f %% (ratio %.3f)\n",
             fabric, fmean, 100 * dpred0 / d, 100 * dmean0 / d, dmean0 / dpred0);
    }
  }
  printf("stress from the Hertz forces against the weight above: bottom slab %.3f, worst of "
         "the %d lower slabs %.3f off\n",
         ratio0, NSLAB - 1, worst);
  assert_true(worst < 0.1);
  assert_true(dmean0 / dpred0 <= 1.0 && dmean0 / dpred0 > 0.75);
  /* the GF3 bed: the same depth; its stress at the plate relative to this rig's */
  const double sig_rig = weight / area, sig_gf3 = 0.62 * s.bed.particle_density * g * 0.064;
  double scale = pow(sig_gf3 / sig_rig, 2.0 / 3.0);
  printf("GF3 (sigma %.0f Pa vs %.0f Pa here): mean pair overlap at the bottom %.2f %% of d, "
         "largest %.2f %%; plate mean %.2f %%, largest %.2f %%\n",
         sig_gf3, sig_rig, 100 * scale * dmean0 / d, 100 * scale * dmax[0] / d,
         100 * scale * dw_mean / d, 100 * scale * dw_max / d);
  assert_true(dmean0 > 0.01 * d);
  assert_true(dmax[0] > 0.025 * d);
  assert_int_equal(sb_dem_destroy(&dem), 0);
  assert_int_equal(sb_case_destroy(&c), 0);
}

int main(void) {
  PetscInitializeNoArguments();
  sb_error_install();
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_overlap)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
