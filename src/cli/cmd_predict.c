/* spraybed predict: a product property from a model file and the statistics of runs, with
 * a warning for every feature outside the calibrated range (paper section 2.5). */
#include "analysis/sb_model.h"
#include "analysis/sb_stats.h"
#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "core/sb_json.h"
#include "core/sb_log.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define SB_PREDICT_MAXRUNS 1024

static void part_json(SbJson j, const char *name, int has, double var, double half, double dof) {
  if (!has) {
    sb_json_null(j, name);
    return;
  }
  sb_json_begin_object(j, name);
  sb_json_number(j, "sd", sqrt(var));
  sb_json_number(j, "half_width", half);
  sb_json_number(j, "dof", dof);
  sb_json_end_object(j);
}

static PetscErrorCode emit(SbJson j, int w, const char *id, const char *where, const double *x,
                           const SbModel *m, const int *out, const SbPrediction *pr,
                           const SbIntervalParts *ip, int features, const double *win) {
  double L = win && isfinite(win[0]) && isfinite(win[1]) ? win[1] - win[0] : NAN;
  PetscFunctionBegin;
  int p = m->p, has = !isnan(ip->half);
  if (j) {
    sb_json_begin_object(j, NULL);
    sb_json_string(j, "id", id);
    sb_json_string(j, "source", where);
    sb_json_number(j, "value", pr->value);
    if (has) {
      sb_json_begin_object(j, "interval");
      sb_json_number(j, "lower", ip->lower);
      sb_json_number(j, "upper", ip->upper);
      sb_json_number(j, "dof", ip->dof);
      sb_json_end_object(j);
    } else
      sb_json_null(j, "interval");
    sb_json_begin_object(j, "parts");
    part_json(j, "model", ip->has_model, ip->var_model, ip->half_model, ip->dof_model);
    part_json(j, "run", ip->has_run, ip->var_run, ip->half_run, ip->dof_run);
    part_json(j, "seeds", ip->has_seeds, ip->var_seeds, ip->half_seeds, ip->nseeds - 1);
    if (ip->has_seeds) sb_json_bool(j, "seeds_stand_for_sampling", ip->seeds_used);
    sb_json_end_object(j);
    if (ip->want_half > 0 && ip->has_run) {
      sb_json_begin_object(j, "run_length_for_half_width");
      sb_json_number(j, "half_width", ip->want_half);
      sb_json_number(j, "window_factor", pow(ip->half_run / ip->want_half, 2));
      if (isfinite(L)) {
        sb_json_begin_array(j, "window");
        sb_json_number(j, NULL, win[0]);
        sb_json_number(j, NULL, win[1]);
        sb_json_end_array(j);
        sb_json_number(j, "window_needed", L * pow(ip->half_run / ip->want_half, 2));
      }
      sb_json_end_object(j);
    }
    if (features) {
      sb_json_begin_object(j, "features");
      for (int c = 0; c < p; c++)
        sb_json_number(j, m->names[c], x[c]);
      sb_json_end_object(j);
      sb_json_begin_array(j, "out_of_range");
      for (int c = 0; c < p; c++)
        if (out[c]) sb_json_string(j, NULL, m->names[c]);
      sb_json_end_array(j);
    }
    sb_json_end_object(j);
  } else {
    char iv[64] = "-", a[32] = "-", b[32] = "-", c[32] = "-";
    if (has) snprintf(iv, sizeof iv, "[%.6g, %.6g]", ip->lower, ip->upper);
    if (ip->has_model) snprintf(a, sizeof a, "%.3g", ip->half_model);
    if (ip->has_run) snprintf(b, sizeof b, "%.3g", ip->half_run);
    if (ip->has_seeds) snprintf(c, sizeof c, "%.3g", ip->half_seeds);
    printf("%-*s %14.6g   %-27s %11s %11s %11s", w, id, pr->value, iv, a, b, c);
    if (features && pr->nout)
      printf("   (extrapolated: %d feature%s outside the range)", pr->nout,
             pr->nout == 1 ? "" : "s");
    printf("\n");
    if (ip->want_half > 0 && ip->has_run) {
      double f = pow(ip->half_run / ip->want_half, 2);
      printf("%-*s   run's sampling +-%.3g; +-%.3g needs the sampling windows %.3g times as long "
             "(SE ~ 1/sqrt(T))%s\n",
             w, "", ip->half_run, ip->want_half, f, f <= 1 ? ": the run is long enough" : "");
      if (isfinite(L))
        printf("%-*s   sampling window [%.4g, %.4g] s: %.4g s of it now, about %.4g s needed "
               "(a run to %.4g s when the windows start at %.4g s and grow with the run: "
               "track windows of 0)\n",
               w, "", win[0], win[1], L, L * f, win[0] + L * f, win[0]);
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_cmd_predict(int argc, char **argv) {
  const char *model = NULL, *table = NULL, *id = "id", *runs[SB_PREDICT_MAXRUNS];
  int nruns = 0, json = 0;
  double want_half = 0; /* --half-width: how long a run would need */
  double level = 0.95;
  SbModel *m = NULL;
  SbFeatureRows *rows = NULL;
  PetscFunctionBegin;
  for (int i = 1; i < argc; i++) {
    const char *v;
    if (sb_arg_value(argc, argv, &i, "--table", &v)) {
      SB_ARG_NEED("predict", "--table", v);
      table = v;
    } else if (sb_arg_value(argc, argv, &i, "--id", &v)) {
      SB_ARG_NEED("predict", "--id", v);
      id = v;
    } else if (sb_arg_value(argc, argv, &i, "--level", &v)) {
      SB_ARG_NEED("predict", "--level", v);
      SB_USER_CHECK(sb_parse_double(v, &level) && level > 0 && level < 1,
                    "--level %s: give a "
                    "probability in (0, 1), e.g. 0.95",
                    v);
    } else if (sb_arg_value(argc, argv, &i, "--half-width", &v)) {
      SB_ARG_NEED("predict", "--half-width", v);
      SB_USER_CHECK(sb_parse_double(v, &want_half) && want_half > 0 && isfinite(want_half),
                    "--half-width %s: give the half-width of the run's sampling interval you "
                    "want, in the target's unit, e.g. 0.5",
                    v);
    } else if (sb_arg_flag(argv, i, "--json")) {
      json = 1;
    } else if (argv[i][0] != '-') {
      if (!model)
        model = argv[i];
      else {
        SB_USER_CHECK(nruns < SB_PREDICT_MAXRUNS, "more than %d run directories",
                      SB_PREDICT_MAXRUNS);
        runs[nruns++] = argv[i];
      }
    } else
      PetscCall(sb_arg_unknown("predict", argv[i]));
  }
  SB_USER_CHECK(model, "no model; usage: spraybed predict MODEL (RUNDIR... | --table CSV)");
  SB_USER_CHECK(table || nruns, "nothing to predict for; give run directories or --table CSV");
  SB_USER_CHECK(!(table && nruns), "give either run directories or --table CSV, not both");
  PetscCall(sb_model_read(model, &m));
  if (table && m->p > m->p_model) {
    /* the bootstrap's covariance holds candidates the model dropped: without their
     * columns the model's part cannot be computed */
    SbCsv *c;
    PetscCall(sb_csv_read(table, 1, &c));
    const char *miss = NULL;
    for (int j = m->p_model; j < m->p && !miss; j++)
      if (sb_csv_column(c, m->names[j]) < 0) miss = m->names[j];
    if (miss) {
      sb_warn("%s has no column '%s' (a candidate of the fit with coefficient 0 that the "
              "bootstrap's covariance holds): the model's part of the interval is left out; "
              "add the fit's candidate columns for it",
              table, miss);
      m->p = m->p_model;
      m->has_interval = 0;
    }
    PetscCall(sb_csv_destroy(&c));
  }
  if (table)
    PetscCall(sb_featrows_read_csv(table, id, m->p, (const char *const *)m->names, &rows));
  else
    PetscCall(sb_featrows_read_runs(nruns, runs, m->p, (const char *const *)m->names, &rows));

  int p = m->p, n = rows->n;
  const char *unit = m->target_unit;
  if (!m->has_range)
    sb_info("%s: calibrated range unknown (%s); extrapolation cannot be checked", model,
            m->range_note ? m->range_note : "the model file has no 'range'");
  int out[p > 0 ? p : 1];
  SbPrediction pr = {.out = out};
  /* the run's sampling (run directories with track files) and the cases' groups */
  double *se = NULL, *yhat = NULL;
  char **key = NULL;
  double *dof = NULL, *win = NULL;
  PetscCall(PetscCalloc3(n, &se, n, &yhat, n, &key));
  PetscCall(PetscCalloc1(n, &dof));
  PetscCall(PetscMalloc1(2 * (size_t)(n > 0 ? n : 1), &win));
  for (int r = 0; r < 2 * n; r++)
    win[r] = NAN;
  int nrun_se = 0;
  for (int r = 0; r < n; r++) {
    se[r] = NAN;
    if (!nruns) continue;
    PetscBool found;
    char why[512];
    SbBlocking bl;
    PetscCall(sb_stats_run_sampling_window(runs[r], p, (const char *const *)m->names, m->coef,
                                           &se[r], &bl, &found, why, sizeof why, win + 2 * r));
    dof[r] = bl.dof;
    if (found && !bl.converged)
      sb_warn("%s: the blocking of the run's sampling of %s did not converge (the run is short "
              "for its correlation): the run's part is likely too small",
              runs[r], m->target);
    if (found)
      nrun_se++;
    else
      sb_info("%s: the run's sampling is not known (%s)", runs[r], why);
    PetscCall(sb_stats_case_key(runs[r], &key[r]));
  }
  SbJson j = NULL;
  if (json) {
    PetscCall(sb_json_create(stdout, &j));
    sb_json_begin_object(j, NULL);
    sb_json_string(j, "model", model);
    sb_json_string(j, "method", m->method);
    sb_json_string(j, "target", m->target);
    if (unit)
      sb_json_string(j, "target_unit", unit);
    else
      sb_json_null(j, "target_unit");
    sb_json_bool(j, "range_known", m->has_range);
    if (m->range_note) sb_json_string(j, "range_note", m->range_note);
    sb_json_number(j, "level", level);
    sb_json_bool(j, "model_interval", m->has_interval);
    sb_json_begin_array(j, "predictions");
  } else {
    printf("model: %s (%s; %s%s%s%s)\n", model, m->method, m->target, unit ? " in " : "",
           unit ? unit : "",
           m->has_interval ? ""
           : nrun_se       ? "; no model covariance: the interval is the run's sampling alone"
                           : "; no prediction interval");
  }
  int w = 4;
  for (int r = 0; r < n; r++)
    if ((int)strlen(rows->id[r]) > w) w = (int)strlen(rows->id[r]);
  if (!json) {
    char head[64];
    snprintf(head, sizeof head, "%s%s%s%s", m->target, unit ? " [" : "", unit ? unit : "",
             unit ? "]" : "");
    char ivh[64];
    snprintf(ivh, sizeof ivh, "%g%% prediction interval", 100 * level);
    printf("%-*s %14s   %-27s %11s %11s %11s\n", w, "id", head, ivh, "model +-", "run +-",
           "seeds +-");
  }
  for (int r = 0; r < n; r++) {
    const double *x = rows->X + (size_t)r * p;
    SbIntervalParts ip;
    PetscCall(sb_interval_of_run(m, x, se[r], dof[r], level, &pr, &ip));
    yhat[r] = pr.value;
    if (pr.nout) {
      char msg[2048];
      size_t k = 0;
      msg[0] = 0;
      for (int c = 0; c < p && k + 64 < sizeof msg; c++)
        if (out[c])
          k += (size_t)snprintf(msg + k, sizeof msg - k, "%s%s = %g not in [%g, %g]", k ? ", " : "",
                                m->names[c], x[c], m->lo[c], m->hi[c]);
      sb_warn("%s (%s): outside the calibrated range: %s; the prediction extrapolates", rows->id[r],
              rows->where[r], msg);
    }
    ip.want_half = want_half;
    PetscCall(emit(j, w, rows->id[r], rows->where[r], x, m, out, &pr, &ip, 1, win + 2 * r));
  }
  /* several runs of one case: pooled over the seeds */
  if (nruns) {
    int *done = NULL;
    PetscCall(PetscCalloc1(n, &done));
    for (int r = 0; r < n; r++) {
      if (done[r] || !key[r]) continue;
      int k = 0;
      double xm[p > 0 ? p : 1];
      for (int c = 0; c < p; c++)
        xm[c] = 0;
      for (int q = r; q < n; q++)
        if (key[q] && !strcmp(key[q], key[r])) {
          k++;
          for (int c = 0; c < p; c++)
            xm[c] += rows->X[(size_t)q * p + c];
        }
      if (k < 2) continue;
      double gy[k], gse[k], gdof[k];
      char id[300];
      size_t len = (size_t)snprintf(id, sizeof id, "pooled(%s", rows->id[r]);
      for (int q = r, g = 0; q < n; q++)
        if (key[q] && !strcmp(key[q], key[r])) {
          done[q] = 1;
          gy[g] = yhat[q];
          gse[g] = se[q];
          gdof[g++] = dof[q];
          if (q != r && len + 2 < sizeof id)
            len += (size_t)snprintf(id + len, sizeof id - len, ",%s", rows->id[q]);
        }
      if (len + 2 < sizeof id) snprintf(id + len, sizeof id - len, ")");
      for (int c = 0; c < p; c++)
        xm[c] /= k;
      SbIntervalParts ip;
      double sd;
      PetscCall(sb_interval_pooled(m, k, gy, gse, gdof, xm, level, &pr, &ip, &sd));
      if (!json)
        printf("%-*s   between-seed SD of %s: %.3g over %d runs of one case\n", w, "", m->target,
               sd, k);
      PetscCall(emit(j, w, id, "pooled over seeds", xm, m, out, &pr, &ip, 0, NULL));
    }
    PetscCall(PetscFree(done));
  }
  if (json) {
    sb_json_end_array(j);
    sb_json_end_object(j);
    PetscCall(sb_json_destroy(&j));
  } else {
    printf("interval: %g %% of the parts shown (model: fit and residual; run: the run's own "
           "sampling, blocking through the model; seeds: spread of runs of one case)%s\n",
           100 * level,
           m->has_cal_sampling ? "; the model's residual net of the calibration runs' sampling"
                               : "");
  }
  for (int r = 0; r < n; r++)
    free(key[r]);
  PetscCall(PetscFree3(se, yhat, key));
  PetscCall(PetscFree(dof));
  PetscCall(PetscFree(win));
  PetscCall(sb_featrows_destroy(&rows));
  PetscCall(sb_model_destroy(&m));
  PetscFunctionReturn(0);
}
