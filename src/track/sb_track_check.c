#include "track/sb_track_check.h"
#include "track/sb_moments.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct {
  int64_t particle;
  double t0, t1;
} SbSpan;

typedef struct {
  SbTrackBalance *b;
  double imp0;                /* wettings from this time on are all held (stride 1) */
  double water[2], solids[2]; /* Neumaier sums: value, compensation */
  SbSpan *wet, *dry;
  size_t nwet, capwet, ndry, capdry;
  int oom;
} SbBalanceCtx;

static int push(SbSpan **a, size_t *n, size_t *cap, SbSpan v) {
  if (*n == *cap) {
    size_t c = *cap ? 2 * *cap : 1024;
    SbSpan *t = realloc(*a, sizeof *t * c);
    if (!t) return -1;
    *a = t;
    *cap = c;
  }
  (*a)[(*n)++] = v;
  return 0;
}

static PetscErrorCode on_impacts(void *vctx, const SbImpact *e, size_t n) {
  PetscFunctionBegin;
  SbBalanceCtx *c = vctx;
  double nd = c->b->n_droplet;
  for (size_t i = 0; i < n; i++) {
    double m = nd * e[i].mass;
    sb_moments_neumaier(c->water, m * (1 - e[i].x_s));
    sb_moments_neumaier(c->solids, m * e[i].x_s);
    if (e[i].wetting) {
      c->b->wettings_recorded++;
      if (push(&c->wet, &c->nwet, &c->capwet, (SbSpan){e[i].particle, e[i].t, e[i].t})) c->oom = 1;
    } else if (push(&c->wet, &c->nwet, &c->capwet, (SbSpan){e[i].particle, NAN, NAN}))
      c->oom = 1;
  }
  c->b->impacts_recorded += (long long)n;
  PetscCheck(!c->oom, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory checking the track files");
  PetscFunctionReturn(0);
}

static PetscErrorCode on_dryouts(void *vctx, const SbDryout *e, size_t n) {
  PetscFunctionBegin;
  SbBalanceCtx *c = vctx;
  for (size_t i = 0; i < n; i++) {
    c->b->impacts_in_dryouts += e[i].impacts;
    if (push(&c->dry, &c->ndry, &c->capdry, (SbSpan){e[i].particle, e[i].t_wet, e[i].t_dry}))
      c->oom = 1;
  }
  c->b->dryouts_recorded += (long long)n;
  PetscCheck(!c->oom, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory checking the track files");
  PetscFunctionReturn(0);
}

/* By particle, then start time; NaN (a non-wetting impact) after the numbers. */
static int cmp_span(const void *pa, const void *pb) {
  const SbSpan *a = pa, *b = pb;
  if (a->particle != b->particle) return a->particle < b->particle ? -1 : 1;
  int na = isnan(a->t0), nb = isnan(b->t0);
  if (na || nb) return na - nb;
  return (a->t0 > b->t0) - (a->t0 < b->t0);
}

static void match(SbBalanceCtx *c) {
  SbTrackBalance *b = c->b;
  if (c->nwet) qsort(c->wet, c->nwet, sizeof *c->wet, cmp_span); /* NULL when empty */
  if (c->ndry) qsort(c->dry, c->ndry, sizeof *c->dry, cmp_span);
  for (size_t i = 0; i < c->nwet; i++)
    if (i == 0 || c->wet[i].particle != c->wet[i - 1].particle) b->particles++;
  size_t j = 0; /* walks the wettings */
  for (size_t i = 0; i < c->ndry; i++) {
    const SbSpan *d = &c->dry[i];
    if (i > 0 && c->dry[i - 1].particle == d->particle && d->t0 < c->dry[i - 1].t1)
      b->overlapping++;
    if (!(d->t1 >= d->t0)) b->overlapping++;
    while (j < c->nwet && cmp_span(&c->wet[j], d) < 0)
      j++;
    if (j < c->nwet && c->wet[j].particle == d->particle && c->wet[j].t0 == d->t0)
      j++; /* used once */
    else if (d->t0 >= c->imp0)
      b->unmatched++;
    else
      b->unchecked++; /* its wetting was not written */
  }
}

PetscErrorCode sb_track_balance(const char *rundir, SbTrackBalance *b) {
  PetscFunctionBegin;
  *b = (SbTrackBalance){0};
  SbTrackRun run;
  PetscCall(sb_track_run_open(rundir, &run));
  SbBalanceCtx c = {.b = b};
  PetscErrorCode ierr = sb_track_run_n_droplet(run, &b->n_droplet);
  if (!ierr) ierr = sb_track_run_recording(run, &b->recording);
  c.imp0 = b->recording.stride == 1 ? b->recording.impacts[0] : INFINITY;
  if (!ierr) ierr = sb_track_run_impacts(run, on_impacts, &c);
  if (!ierr) ierr = sb_track_run_dryouts(run, on_dryouts, &c);
  long long wettings_attr = 0;
  if (!ierr) ierr = sb_track_run_films(run, &wettings_attr, &b->open_films, &b->complete);
  if (!ierr) ierr = sb_track_run_totals(run, &b->attr, &b->totals);
  if (!ierr) match(&c);
  free(c.wet);
  free(c.dry);
  PetscCall(sb_track_run_close(&run));
  PetscCall(ierr);
  b->water_recorded = c.water[0] + c.water[1];
  b->solids_recorded = c.solids[0] + c.solids[1];
  if (b->totals) {
    b->impacts = b->attr.impacts;
    b->dryouts = b->attr.dryouts;
    b->wettings = b->attr.wettings;
    b->water = b->attr.water;
    b->solids = b->attr.solids;
  } else { /* version-1 or incomplete files: the records are all there is */
    b->impacts = b->impacts_recorded;
    b->dryouts = b->dryouts_recorded;
    b->wettings = b->wettings_recorded;
    b->water = b->water_recorded;
    b->solids = b->solids_recorded;
    PetscCheck(!b->complete || wettings_attr == b->wettings, PETSC_COMM_SELF, PETSC_ERR_PLIB,
               "%s: %lld wettings recorded but %lld impacts flagged wetting", rundir, wettings_attr,
               b->wettings);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_track_check_run(const char *rundir, double water, double solids, double rtol,
                                  SbTrackBalance *bout, PetscBool *ok, char *why, size_t n) {
  PetscFunctionBegin;
  SbTrackBalance b;
  PetscCall(sb_track_balance(rundir, &b));
  if (bout) *bout = b;
  double scale = fabs(water) + fabs(solids);
  double rscale = fabs(b.water_recorded) + fabs(b.solids_recorded);
  *ok = PETSC_FALSE;
  if (!(fabs(b.water - water) <= rtol * scale))
    snprintf(why, n, "water: impacts carry %.17g kg, %.17g kg deposited", b.water, water);
  else if (!(fabs(b.solids - solids) <= rtol * scale))
    snprintf(why, n, "solids: impacts carry %.17g kg, %.17g kg deposited", b.solids, solids);
  else if (b.totals && !(fabs(b.water_recorded - b.attr.water_recorded) <= rtol * rscale &&
                         fabs(b.solids_recorded - b.attr.solids_recorded) <= rtol * rscale))
    snprintf(why, n,
             "the impact records carry %.17g kg water and %.17g kg solids, the tracker wrote "
             "%.17g and %.17g",
             b.water_recorded, b.solids_recorded, b.attr.water_recorded, b.attr.solids_recorded);
  else if (b.totals && b.wettings_recorded != b.attr.wettings_recorded)
    snprintf(why, n, "%lld impact records flag a wetting, the tracker wrote %lld",
             b.wettings_recorded, b.attr.wettings_recorded);
  else if (b.totals && b.recording.all &&
           (b.impacts_recorded != b.impacts || b.dryouts_recorded != b.dryouts))
    snprintf(why, n, "the files hold %lld impacts and %lld dry-outs of the %lld and %lld tracked",
             b.impacts_recorded, b.dryouts_recorded, b.impacts, b.dryouts);
  else if (b.dryouts > b.wettings)
    snprintf(why, n, "%lld dry-outs exceed %lld wettings", b.dryouts, b.wettings);
  else if (b.unmatched)
    snprintf(why, n, "%lld dry-outs have no wetting impact of their particle at their t_wet",
             b.unmatched);
  else if (b.overlapping)
    snprintf(why, n, "%lld dry-outs overlap the particle's previous wet interval", b.overlapping);
  else if (b.impacts_in_dryouts > b.impacts)
    snprintf(why, n, "dry-outs count %lld impacts, only %lld recorded", b.impacts_in_dryouts,
             b.impacts);
  else if (!b.complete)
    snprintf(why, n, "the track files are incomplete (the tracker was not destroyed)");
  else if (b.wettings != b.dryouts + b.open_films)
    snprintf(why, n, "%lld wettings but %lld dry-outs + %lld open films", b.wettings, b.dryouts,
             b.open_films);
  else {
    *ok = PETSC_TRUE;
    if (n) why[0] = 0;
  }
  PetscFunctionReturn(0);
}
