/* `report` on synthetic run directories: three runs written through the tracker (impacts
 * and dry-outs of known distributions, each run shifted), monitors.csv for two of them, a
 * model (the paper's (32)) with a table for a parity plot.  Checked: the figures made and
 * their series (figures.json against the input), every PNG valid (signature, IHDR size,
 * CRCs, inflated size), every SVG parsed as XML with one colour per series, and each
 * figure a run cannot give listed as missing in figures.json and index.html; and the values
 * drawn (each figure's CSV file) against those computed here from the input: the moments
 * and histograms of the events written, the dry-outs' survival, the monitors in degC, the
 * paper's (32) by hand at every table row and the medians, the run's sampling half-width
 * of (32) in its interval figure (a published model: no model part, no bars). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <zlib.h>
#include "analysis/sb_model.h"
#include "analysis/sb_report.h"
#include "analysis/sb_stats.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "core/sb_jsonread.h"
#include "track/sb_tracker.h"
#include <hdf5.h>

static char root[64];
static uint64_t rng = 99;
static double uniform(void) {
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (double)(rng >> 11) / 9007199254740992.0;
}

static void put(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs(text, f);
  fclose(f);
}

/* the events written, for the figures' values */
static double ev_x[3][3000], ev_v[3][3000], ev_t[3][3000];
static int nev_t[3];

/* Run k: x_s uniform on [0.3, 0.5 + 0.1k], v uniform on [1, 5 + k], t_evap exponential
 * with mean 0.5 (1 + k) s. */
static void make_run(int k, int with_monitors) {
  char dir[128], path[256];
  snprintf(dir, sizeof dir, "%s/run-%c", root, 'A' + k);
  assert_int_equal(mkdir(dir, 0777), 0);
  SbTrackOptions opt = {.t_evap_window = 0,
                        .impact_window = 0,
                        .dry_threshold = 0.01,
                        .buffer = 64,
                        .hist_bins = 20,
                        .hist_t_evap_max = 20,
                        .hist_v_imp_max = 20};
  SbTrackerSetup su = {.rundir = dir,
                       .rank = 0,
                       .nranks = 1,
                       .options = &opt,
                       .t_start = 0,
                       .t_end = 10,
                       .n_droplet = 100,
                       .threshold = 1e-12};
  SbTracker tr;
  assert_int_equal(sb_tracker_create(&su, &tr), 0);
  for (int i = 0; i < 3000; i++) {
    SbImpact e = {.t = 10.0 * i / 3000,
                  .particle = i % 50,
                  .x_s = 0.3 + (0.2 + 0.1 * k) * uniform(),
                  .v = 1 + (4 + k) * uniform(),
                  .mass = 1e-12,
                  .x = {0, 0, 0},
                  .wetting = 1};
    assert_int_equal(sb_tracker_impact(tr, &e), 0);
    ev_x[k][i] = e.x_s;
    ev_v[k][i] = e.v;
    double te = -0.5 * (1 + k) * log(1 - uniform());
    SbDryout d = {.particle = i % 50,
                  .t_wet = e.t,
                  .t_dry = e.t + te,
                  .t_evap = te,
                  .water = 1e-10,
                  .impacts = 1};
    if (d.t_dry <= 10) {
      assert_int_equal(sb_tracker_dryout(tr, &d), 0);
      ev_t[k][nev_t[k]++] = te;
    }
  }
  assert_int_equal(sb_tracker_destroy(&tr), 0);
  snprintf(path, sizeof path, "%s/run.json", dir);
  put(path, "{\"status\": \"finished\"}\n");
  if (!with_monitors) return;
  snprintf(path, sizeof path, "%s/monitors.csv", dir);
  FILE *f = fopen(path, "w");
  fprintf(f, "time [s],mean particle temperature [K],mean surface water per parcel [kg]\n");
  for (int i = 0; i <= 100; i++) {
    double t = 0.1 * i;
    fprintf(f, "%g,%.6g,%.6g\n", t, 293.15 + (50 - 5 * k) * (1 - exp(-t / 2)),
            (1.3 + k) * 1e-9 * (1 - exp(-t / (1 + k))));
  }
  fclose(f);
}

static void dataset(hid_t f, const char *name, int n, int ncomp, const double *v) {
  hsize_t dims[2] = {(hsize_t)n, (hsize_t)ncomp};
  hid_t sp = H5Screate_simple(ncomp > 1 ? 2 : 1, dims, NULL);
  hid_t ds = H5Dcreate2(f, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  assert_true(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0);
  H5Dclose(ds);
  H5Sclose(sp);
}

/* Particle snapshots as src/io/sb_snapshot_particles.h writes them: x uniform on [0, 1] m,
 * temperature 330 K + 10 K x (k + 1), surface water (1 + k) (1 + x) ug, at t = 1 ... 4 s. */
static void make_snapshots(int k) {
  enum { N = 2000 };
  static double pos[3 * N], T[N], M[N];
  for (int s = 0; s < 4; s++) {
    char path[256];
    snprintf(path, sizeof path, "%s/run-%c/particles_%05d.h5", root, 'A' + k, s);
    for (int i = 0; i < N; i++) {
      double x = uniform();
      pos[3 * i] = x, pos[3 * i + 1] = 0.1 * uniform(), pos[3 * i + 2] = 0;
      T[i] = 330 + 10 * x * (k + 1);
      M[i] = (1 + k) * (1 + x) * 1e-9;
    }
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(f >= 0);
    dataset(f, "position", N, 3, pos);
    dataset(f, "temperature", N, 1, T);
    dataset(f, "m_surface", N, 1, M);
    double t = s + 1; /* s: the root attribute "time" (after the start-up at t = 0) */
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, "time", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(H5Awrite(a, H5T_NATIVE_DOUBLE, &t) >= 0);
    H5Aclose(a);
    H5Sclose(sp);
    H5Fclose(f);
  }
}

static unsigned long get32(const unsigned char *p) {
  return ((unsigned long)p[0] << 24) | ((unsigned long)p[1] << 16) | ((unsigned long)p[2] << 8) |
         p[3];
}

static void check_png(const char *path) {
  FILE *f = fopen(path, "rb");
  assert_non_null(f);
  fseek(f, 0, SEEK_END);
  size_t n = (size_t)ftell(f);
  rewind(f);
  unsigned char *b = malloc(n), *z = malloc(n);
  assert_int_equal(fread(b, 1, n, f), n);
  fclose(f);
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  assert_memory_equal(b, sig, 8);
  assert_memory_equal(b + 12, "IHDR", 4);
  unsigned long w = get32(b + 16), h = get32(b + 20);
  assert_true(w >= 600 && w <= 2000 && h >= 300 && h <= 2000);
  size_t off = 8, nz = 0;
  while (off + 12 <= n) {
    unsigned long len = get32(b + off);
    assert_true(off + 12 + len <= n);
    assert_int_equal(crc32(0L, b + off + 4, (uInt)(4 + len)), get32(b + off + 8 + len));
    if (!memcmp(b + off + 4, "IDAT", 4)) memcpy(z + nz, b + off + 8, len), nz += len;
    off += 12 + len;
  }
  assert_int_equal(off, n);
  uLongf want = (uLongf)(w * 3 + 1) * h, got = want + 1;
  unsigned char *raw = malloc(want + 1);
  assert_int_equal(uncompress(raw, &got, z, nz), Z_OK);
  assert_int_equal(got, want);
  printf("  %s: PNG %lu x %lu\n", path, w, h);
  free(raw);
  free(z);
  free(b);
}

static const SbJv *figure(const SbJv *doc, const char *name) {
  const SbJv *figs = sb_jv_get(doc, "figures");
  for (int i = 0; i < figs->n; i++)
    if (!strcmp(sb_jv_get(figs->item[i], "name")->string, name)) return figs->item[i];
  return NULL;
}

static int nmissing(const SbJv *doc, const char *fig, const char *run) {
  const SbJv *m = sb_jv_get(doc, "missing");
  int n = 0;
  for (int i = 0; i < m->n; i++) {
    const SbJv *r = sb_jv_get(m->item[i], "run");
    n += !strcmp(sb_jv_get(m->item[i], "figure")->string, fig) &&
         (run ? r->type == SB_JV_STRING && !strcmp(r->string, run) : 1);
  }
  return n;
}

/* The rows of OUT/<fig>.csv (panel,series,x,y,ylo,yhi) of one panel and series. */
static int fig_rows(const char *out, const char *fig, int panel, const char *series, double *x,
                    double *y, double *lo, double *hi, int max) {
  char path[256];
  snprintf(path, sizeof path, "%s/%s.csv", out, fig);
  SbCsv *c;
  assert_int_equal(sb_csv_read(path, 1, &c), 0);
  assert_int_equal(c->ncol, 6);
  int n = 0;
  for (int i = 0; i < c->nrow; i++) {
    if (atoi(sb_csv_cell(c, i, 0)) != panel || strcmp(sb_csv_cell(c, i, 1), series)) continue;
    assert_true(n < max);
    x[n] = atof(sb_csv_cell(c, i, 2));
    y[n] = atof(sb_csv_cell(c, i, 3));
    lo[n] = *sb_csv_cell(c, i, 4) ? atof(sb_csv_cell(c, i, 4)) : NAN;
    hi[n] = *sb_csv_cell(c, i, 5) ? atof(sb_csv_cell(c, i, 5)) : NAN;
    n++;
  }
  sb_csv_destroy(&c);
  return n;
}

static double rel(double a, double b) {
  return fabs(a - b) / fmax(fabs(b), 1e-300);
}

/* mu0, mu1 (population variance), mu2 (third central moment) of v[n], two passes */
static void moments3(const double *v, int n, double mu[3]) {
  double m = 0, s2 = 0, s3 = 0;
  for (int i = 0; i < n; i++)
    m += v[i];
  m /= n;
  for (int i = 0; i < n; i++) {
    double d = v[i] - m;
    s2 += d * d;
    s3 += d * d * d;
  }
  mu[0] = m, mu[1] = s2 / n, mu[2] = s3 / n;
}

/* The values drawn, from the figures' CSV files, against the values computed here from
 * the events, monitors and table the test wrote. */
static void check_values(const char *out, const char *table) {
  static double x[4096], y[4096], lo[4096], hi[4096];
  const char *run[3] = {"run-A", "run-B", "run-C"};
  double worst = 0;
  for (int k = 0; k < 3; k++) {
    const double *ev[3] = {ev_t[k], ev_x[k], ev_v[k]};
    int nq[3] = {nev_t[k], 3000, 3000};
    for (int q = 0; q < 3; q++) {
      double mu[3];
      moments3(ev[q], nq[q], mu);
      for (int m = 0; m < 3; m++) { /* moments: panel q*3+m, one bar at x = k */
        assert_int_equal(fig_rows(out, "moments", q * 3 + m, run[k], x, y, lo, hi, 4), 1);
        assert_true(x[0] == k);
        double e = fabs(y[0] - mu[m]) / fmax(fabs(mu[m]), 1e-3 * sqrt(mu[1]) * mu[1]);
        worst = fmax(worst, e);
        assert_true(e < 1e-9);
      }
      /* the distribution: 30 bins from the minimum to the maximum, count/(N w) */
      static const char *dn[3] = {"dist-t_evap", "dist-x_s_imp", "dist-v_imp"};
      double mn = INFINITY, mx = -INFINITY;
      for (int i = 0; i < nq[q]; i++)
        mn = fmin(mn, ev[q][i]), mx = fmax(mx, ev[q][i]);
      int cnt[30] = {0};
      for (int i = 0; i < nq[q]; i++) {
        int b = (int)((ev[q][i] - mn) / (mx - mn) * 30);
        cnt[b > 29 ? 29 : b]++;
      }
      assert_int_equal(fig_rows(out, dn[q], 0, run[k], x, y, lo, hi, 64), 30);
      double w = (mx - mn) / 30;
      for (int b = 0; b < 30; b++) {
        assert_true(rel(x[b], mn + (b + 0.5) * w) < 1e-12);
        assert_true(rel(y[b], cnt[b] / (nq[q] * w)) < 1e-12);
      }
      if (q == 0) { /* the dry-outs' survival at the bin edges: 1 - F */
        assert_int_equal(fig_rows(out, "t_evap-survival", 1, run[k], x, y, lo, hi, 64), 31);
        int cum = 0;
        assert_true(y[0] == 1 && fabs(x[0] - mn) < 1e-12 * (mx - mn)); /* t_evap: t_dry - t_wet */
        for (int b = 0; b < 30; b++) {
          cum += cnt[b];
          assert_true(fabs(x[b + 1] - (mn + (b + 1) * w)) < 1e-12 * (mx - mn));
          assert_true(fabs(y[b + 1] - (1 - (double)cum / nq[q])) < 1e-12);
        }
      }
    }
    if (k < 2) { /* temperature: the monitors' K in degC */
      assert_int_equal(fig_rows(out, "temperature", 0, run[k], x, y, lo, hi, 256), 101);
      for (int i = 0; i <= 100; i++) {
        char t[64];
        snprintf(t, sizeof t, "%.6g", 293.15 + (50 - 5 * k) * (1 - exp(-0.1 * i / 2)));
        assert_true(fabs(x[i] - 0.1 * i) < 1e-12 && fabs(y[i] - (atof(t) - 273.15)) < 1e-9);
      }
    }
  }
  /* parity: the paper's (32) by hand at each row; the medians of the replicates */
  SbModel *m;
  assert_int_equal(sb_model_read("../models/paper-eq32.json", &m), 0);
  SbCsv *c;
  assert_int_equal(sb_csv_read(table, 1, &c), 0);
  int n = fig_rows(out, "parity-1", 0, "measurements", x, y, lo, hi, 16);
  assert_int_equal(n, c->nrow);
  for (int i = 0; i < n; i++) {
    double v = m->intercept;
    for (int j = 0; j < m->p; j++)
      v += m->coef[j] * atof(sb_csv_cell(c, i, sb_csv_column(c, m->names[j])));
    assert_true(rel(y[i], v) < 1e-12 && x[i] == atof(sb_csv_cell(c, i, 1)));
    assert_true(isnan(lo[i])); /* a published model: no interval, no bars */
  }
  double med[3] = {4.3, 3.3, 2.2};
  assert_int_equal(fig_rows(out, "parity-1", 0, "median of each id", x, y, lo, hi, 16), 3);
  for (int i = 0; i < 3; i++)
    assert_true(fabs(x[i] - med[i]) < 1e-12);
  sb_csv_destroy(&c);
  /* the interval's parts of run A: the run's sampling SE of (32) at t(0.975, dof) */
  double se, want;
  PetscBool found;
  char why[256];
  SbBlocking bl;
  char dir[128];
  snprintf(dir, sizeof dir, "%s/run-A/", root);
  assert_int_equal(sb_stats_run_sampling_se(dir, m->p, (const char *const *)m->names, m->coef, &se,
                                            &bl, &found, why, sizeof why),
                   0);
  assert_true(found);
  want = sb_t_quantile(0.975, bl.dof) * se;
  assert_int_equal(fig_rows(out, "interval-run-A", 0, "sampling (the run's own)", x, y, lo, hi, 4),
                   1);
  printf("  interval-run-A: sampling half-width %.6g, from the run's SE %.6g\n", y[0], want);
  assert_true(rel(y[0], want) < 1e-12);
  assert_int_equal(fig_rows(out, "interval-run-A", 0, "combined", x, y, lo, hi, 4), 1);
  assert_true(rel(y[0], want) < 1e-12); /* a published model: the run's part alone */
  assert_int_equal(fig_rows(out, "interval-run-A", 0, "model", x, y, lo, hi, 4), 1);
  assert_true(isnan(y[0]));
  sb_model_destroy(&m);
  printf("  figure values equal the input's (moments: worst relative difference %.1e)\n", worst);
}

static void test_report(void **state) {
  (void)state;
  snprintf(root, sizeof root, "/tmp/sb_report_XXXXXX");
  assert_non_null(mkdtemp(root));
  for (int k = 0; k < 3; k++)
    make_run(k, k < 2);
  make_snapshots(0);
  make_snapshots(1);
  char table[128], out[128];
  snprintf(table, sizeof table, "%s/sa.csv", root);
  put(table, "id,Sa,mu0_t_evap,mu0_x_s_imp,mu1_x_s_imp,mu2_x_s_imp,mu2_v_imp\n"
             "1,4.1,1.0,0.40,0.01,0.0001,0.1\n1,4.5,1.0,0.40,0.01,0.0001,0.1\n"
             "2,3.0,2.0,0.35,0.02,0.0002,0.2\n2,3.6,2.0,0.35,0.02,0.0002,0.2\n"
             "3,2.2,3.0,0.33,0.01,0.0000,0.3\n");
  snprintf(out, sizeof out, "%s/report", root);
  assert_int_equal(mkdir(out, 0777), 0);
  char r[3][128];
  const char *runs[3] = {r[0], r[1], r[2]};
  for (int k = 0; k < 3; k++)
    snprintf(r[k], sizeof r[k], "%s/run-%c/", root, 'A' + k);
  const char *models[1] = {"../models/paper-eq32.json"}, *tables[1] = {table};
  SbReportInput in = {.nrun = 3,
                      .runs = runs,
                      .nfit = 1,
                      .fit_model = models,
                      .fit_table = tables,
                      .id_col = "id",
                      .model = "../models/paper-eq32.json",
                      .nbins = 30};
  PetscErrorCode ierr = sb_report_make(&in, out);
  if (ierr) printf("  error: %s\n", sb_error_message());
  assert_int_equal(ierr, 0);

  char path[256];
  snprintf(path, sizeof path, "%s/figures.json", out);
  SbJv *doc;
  assert_int_equal(sb_jsonread_file(path, &doc), 0);
  static const struct {
    const char *name;
    int nseries;
  } want[] = {{"temperature", 2},    {"surface-water", 2},  {"dist-t_evap", 3},
              {"dist-x_s_imp", 3},   {"dist-v_imp", 3},     {"moments", 3},
              {"parity-1", 2},       {"profiles", 2},       {"t_evap-survival", 3},
              {"interval-run-A", 4}, {"interval-run-B", 4}, {"interval-run-C", 4}};
  int nw = (int)(sizeof want / sizeof want[0]);
  assert_int_equal(sb_jv_get(doc, "figures")->n, nw);
  FILE *py = NULL;
  snprintf(path, sizeof path, "%s/check.py", root);
  py = fopen(path, "w");
  fputs("import sys, re, xml.etree.ElementTree as ET\n"
        "bad = 0\n"
        "for arg in sys.argv[1:]:\n"
        "    path, want = arg.rsplit(':', 1)\n"
        "    cols = set()\n"
        "    for e in ET.parse(path).iter():\n"
        "        for a in ('stroke', 'fill'):\n"
        "            v = e.get(a, '').upper()\n"
        "            if re.fullmatch('#[0-9A-F]{6}', v) and v not in ('#000000', '#FFFFFF'):\n"
        "                cols.add(v)\n"
        "    print('  ', path, 'series colours', sorted(cols))\n"
        "    bad += len(cols) != int(want)\n"
        "sys.exit(bad)\n",
        py);
  fclose(py);
  char cmd[4096];
  snprintf(cmd, sizeof cmd, "python3 %s/check.py", root);
  for (int i = 0; i < nw; i++) {
    const SbJv *f = figure(doc, want[i].name);
    assert_non_null(f);
    const SbJv *s = sb_jv_get(f, "series");
    printf("  figure %s: %d series\n", want[i].name, s->n);
    assert_int_equal(s->n, want[i].nseries);
    snprintf(path, sizeof path, "%s/%s.png", out, want[i].name);
    check_png(path);
    size_t l = strlen(cmd);
    snprintf(cmd + l, sizeof cmd - l, " %s/%s.svg:%d", out, want[i].name, want[i].nseries);
  }
  assert_int_equal(system(cmd), 0); /* one python for every SVG */
  check_values(out, table);
  const SbJv *s = sb_jv_get(figure(doc, "dist-t_evap"), "series");
  assert_string_equal(s->item[0]->string, "run-A"); /* legend names: the run directories */
  assert_string_equal(s->item[2]->string, "run-C");
  /* run C has no monitors and no particle snapshots; no run has gas snapshots */
  assert_int_equal(nmissing(doc, "temperature", "run-C"), 1);
  assert_int_equal(nmissing(doc, "surface-water", "run-C"), 1);
  assert_int_equal(nmissing(doc, "temperature", "run-A"), 0);
  assert_int_equal(nmissing(doc, "profiles", NULL), 1);
  assert_int_equal(nmissing(doc, "profiles", "run-C"), 1);
  assert_int_equal(nmissing(doc, "gas-midplane", NULL), 3);
  sb_jsonread_destroy(&doc);
  snprintf(path, sizeof path, "grep -c 'class=\"missing\"' %s/index.html | grep -qx 6", out);
  assert_int_equal(system(path), 0);
  snprintf(path, sizeof path, "grep -q 'img src=\"moments.png\"' %s/index.html", out);
  assert_int_equal(system(path), 0);
  if (!getenv("SB_KEEP")) {
    snprintf(path, sizeof path, "rm -rf %s", root);
    assert_int_equal(system(path), 0);
  } else
    printf("  kept %s\n", root);
}

int main(void) {
  setenv("OMPI_MCA_ess_singleton_isolated", "1", 0); /* a quick serial MPI start */
  PetscInitializeNoArguments();
  sb_error_install();
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_report)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
