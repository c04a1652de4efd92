#include "analysis/sb_campaign.h"
#include "analysis/sb_stats.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "core/sb_jsonread.h"
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <unistd.h>

static char *dupstr(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

static int valid_id(const char *s) {
  if (!*s || strlen(s) > 64 || s[0] == '.') return 0;
  for (; *s; s++)
    if (!isalnum((unsigned char)*s) && !strchr("._-", *s)) return 0;
  return 1;
}

static int valid_key(const char *s) {
  if (!*s) return 0;
  for (; *s; s++)
    if (!isalnum((unsigned char)*s) && !strchr("._[]", *s)) return 0;
  return 1;
}

static PetscErrorCode plan_fill(const SbCsv *csv, SbPlan *p) {
  PetscFunctionBegin;
  int idc = sb_csv_column(csv, "id");
  p->nrow = csv->nrow;
  p->nkey = csv->ncol - (idc >= 0);
  SB_USER_CHECK(p->nkey > 0,
                "%s:%d: the plan has no case-key columns; give columns such as spray.rate",
                csv->path, csv->header_line);
  p->key = calloc((size_t)p->nkey, sizeof *p->key);
  p->id = calloc((size_t)p->nrow, sizeof *p->id);
  p->value = calloc((size_t)p->nrow * (size_t)p->nkey, sizeof *p->value);
  p->line = calloc((size_t)p->nrow, sizeof *p->line);
  PetscCheck(p->key && p->id && p->value && p->line, PETSC_COMM_SELF, PETSC_ERR_MEM,
             "out of memory");
  for (int c = 0, k = 0; c < csv->ncol; c++) {
    if (c == idc) continue;
    const char *h = csv->header[c];
    SB_USER_CHECK(valid_key(h),
                  "%s:%d: column '%s' is not a case key; write keys such as spray.rate or "
                  "spray.nozzles.[0].air_rate",
                  csv->path, csv->header_line, h);
    for (int k2 = 0; k2 < k; k2++)
      SB_USER_CHECK(strcmp(p->key[k2], h), "%s:%d: column '%s' appears twice; keep one", csv->path,
                    csv->header_line, h);
    PetscCheck((p->key[k++] = dupstr(h)), PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  }
  for (int r = 0; r < p->nrow; r++) {
    char num[32];
    p->line[r] = csv->line[r];
    snprintf(num, sizeof num, "%d", r + 1);
    const char *id = idc >= 0 ? sb_csv_cell(csv, r, idc) : num;
    SB_USER_CHECK(valid_id(id),
                  "%s:%d: id '%s' cannot name a run directory; use letters, digits, '.', '_' "
                  "and '-' (at most 64)",
                  csv->path, csv->line[r], id);
    for (int r2 = 0; r2 < r; r2++)
      SB_USER_CHECK(strcmp(p->id[r2], id),
                    "%s:%d: id '%s' is used already on line %d; give each row its own id",
                    csv->path, csv->line[r], id, p->line[r2]);
    PetscCheck((p->id[r] = dupstr(id)), PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    for (int c = 0, k = 0; c < csv->ncol; c++) {
      if (c == idc) continue;
      const char *v = sb_csv_cell(csv, r, c);
      SB_USER_CHECK(*v, "%s:%d: row '%s' has no value for %s; give one (with its unit)", csv->path,
                    csv->line[r], id, p->key[k]);
      PetscCheck((p->value[(size_t)r * (size_t)p->nkey + (size_t)k++] = dupstr(v)), PETSC_COMM_SELF,
                 PETSC_ERR_MEM, "out of memory");
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_campaign_plan_read(const char *path, SbPlan **plan) {
  PetscFunctionBegin;
  SbCsv *csv = NULL;
  *plan = NULL;
  PetscCall(sb_csv_read(path, 1, &csv));
  SbPlan *p = calloc(1, sizeof *p);
  PetscErrorCode ierr = p && (p->path = dupstr(path)) ? 0 : PETSC_ERR_MEM;
  if (!ierr) ierr = plan_fill(csv, p);
  PetscCall(sb_csv_destroy(&csv));
  if (ierr) {
    if (p) PetscCall(sb_campaign_plan_destroy(&p));
    PetscCheck(ierr != PETSC_ERR_MEM, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    PetscCall(ierr);
  }
  *plan = p;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_campaign_plan_destroy(SbPlan **plan) {
  PetscFunctionBegin;
  SbPlan *p = *plan;
  if (!p) PetscFunctionReturn(0);
  for (int k = 0; p->key && k < p->nkey; k++)
    free(p->key[k]);
  for (int r = 0; p->id && r < p->nrow; r++)
    free(p->id[r]);
  for (size_t i = 0; p->value && i < (size_t)p->nrow * (size_t)p->nkey; i++)
    free(p->value[i]);
  free(p->key);
  free(p->id);
  free(p->value);
  free(p->line);
  free(p->path);
  free(p);
  *plan = NULL;
  PetscFunctionReturn(0);
}

int sb_campaign_assignment(const SbPlan *plan, int r, int k, char *buf, size_t n) {
  int m = snprintf(buf, n, "%s=%s", plan->key[k],
                   plan->value[(size_t)r * (size_t)plan->nkey + (size_t)k]);
  return m >= 0 && (size_t)m < n;
}

void sb_campaign_run_dir(const char *dir, const char *id, char *buf, size_t n) {
  size_t l = strlen(dir);
  while (l > 1 && dir[l - 1] == '/')
    l--;
  snprintf(buf, n, "%.*s/run-%s", (int)l, dir, id);
}

const char *sb_campaign_state_name(SbRunState s) {
  static const char *names[] = {"absent", "running", "finished", "failed", "interrupted"};
  return names[s];
}

int sb_campaign_can_restart(const char *rundir, SbRunState s) {
  if (s != SB_RUN_INTERRUPTED && s != SB_RUN_RUNNING) return 0;
  char path[4096];
  snprintf(path, sizeof path, "%s/restart.cfg", rundir);
  if (access(path, R_OK)) return 0;
  DIR *d = opendir(rundir);
  if (!d) return 0;
  int found = 0;
  for (struct dirent *e; !found && (e = readdir(d));) {
    long long step;
    int end = 0;
    found =
        sscanf(e->d_name, "checkpoint_%lld.h5%n", &step, &end) == 1 && end > 0 && !e->d_name[end];
  }
  closedir(d);
  return found;
}

static char *slurp(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 4096, len = 0;
  char *buf = malloc(cap);
  size_t got;
  while (buf && (got = fread(buf + len, 1, cap - len - 1, f)) > 0) {
    len += got;
    if (cap - len < 2) {
      char *nb = realloc(buf, cap *= 2);
      if (!nb) free(buf);
      buf = nb;
    }
  }
  fclose(f);
  if (buf) buf[len] = 0;
  return buf;
}

SbRunState sb_campaign_run_state(const char *rundir) {
  char path[4096];
  snprintf(path, sizeof path, "%s/run.json", rundir);
  if (access(path, F_OK)) return SB_RUN_ABSENT;
  char *text = slurp(path);
  if (!text) return SB_RUN_FAILED;
  SbJv *root = NULL;
  SbRunState s = SB_RUN_FAILED;
  if (!sb_jsonread_string(text, path, &root) && root && root->type == SB_JV_OBJECT) {
    const SbJv *st = sb_jv_get(root, "status");
    if (st && st->type == SB_JV_STRING) {
      if (!strcmp(st->string, "finished"))
        s = SB_RUN_FINISHED;
      else if (!strcmp(st->string, "running"))
        s = SB_RUN_RUNNING;
      else if (!strcmp(st->string, "interrupted"))
        s = SB_RUN_INTERRUPTED;
    }
  } else
    sb_error_clear(); /* an unreadable run.json: the run is redone */
  if (root) sb_jsonread_destroy(&root);
  free(text);
  return s;
}

typedef struct {
  char *s;
  size_t len, cap;
} Buf;

static int buf_put(Buf *b, const char *s) {
  size_t n = strlen(s);
  if (b->len + n + 1 > b->cap) {
    size_t cap = b->cap ? b->cap : 1024;
    while (b->len + n + 1 > cap)
      cap *= 2;
    char *ns = realloc(b->s, cap);
    if (!ns) return 0;
    b->s = ns;
    b->cap = cap;
  }
  memcpy(b->s + b->len, s, n + 1);
  b->len += n;
  return 1;
}

/* One CSV field: quoted when it holds a comma, quote or blank at an end. */
static int buf_field(Buf *b, const char *s) {
  size_t n = strlen(s);
  if (!strpbrk(s, ",\"\n") &&
      !(n && (isspace((unsigned char)s[0]) || isspace((unsigned char)s[n - 1]))))
    return buf_put(b, s);
  int ok = buf_put(b, "\"");
  for (const char *p = s; ok && *p; p++) {
    char c[3] = {*p, 0, 0};
    if (*p == '"') c[1] = '"';
    ok = buf_put(b, c);
  }
  return ok && buf_put(b, "\"");
}

static PetscErrorCode join_run(const SbPlan *plan, int r, const char *rundir, Buf *b, char **header,
                               const char **first) {
  PetscFunctionBegin;
  char path[4200];
  snprintf(path, sizeof path, "%s/stats.csv", rundir);
  SB_USER_CHECK(!access(path, R_OK), "%s: cannot read stats.csv", rundir);
  SbCsv *csv;
  PetscCall(sb_csv_read(path, 1, &csv));
  Buf h = {0};
  int ok = 1;
  for (int c = 0; ok && c < csv->ncol; c++)
    ok = (c == 0 || buf_put(&h, ",")) && buf_field(&h, csv->header[c]);
  int idc = sb_csv_column(csv, "id"), mismatch = 0;
  if (ok && idc >= 0 && !*header) {
    *header = h.s;
    *first = plan->id[r];
    h.s = NULL;
    ok = buf_put(b, *header) && buf_put(b, "\n");
  } else if (ok && idc >= 0)
    mismatch = strcmp(*header, h.s) != 0;
  for (int c = 0; ok && idc >= 0 && !mismatch && c < csv->ncol; c++)
    ok = (c == 0 || buf_put(b, ",")) &&
         buf_field(b, c == idc ? plan->id[r] : sb_csv_cell(csv, csv->nrow - 1, c));
  if (ok && idc >= 0 && !mismatch) ok = buf_put(b, "\n");
  free(h.s);
  int hl = csv->header_line;
  PetscCall(sb_csv_destroy(&csv));
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  SB_USER_CHECK(idc >= 0, "%s:%d: no column 'id'; a run's stats.csv starts with id", path, hl);
  SB_USER_CHECK(!mismatch,
                "%s:%d: the columns differ from those of run '%s'; write every run's stats.csv "
                "with the same spraybed",
                path, hl, *first);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_campaign_join(const SbPlan *plan, const char *dir, const char *out,
                                SbJoinResult *res) {
  PetscFunctionBegin;
  Buf b = {0};
  char *header = NULL, rundir[4096], tmp[4096], path[4200];
  const char *first = NULL;
  PetscErrorCode ierr = 0;
  memset(res, 0, sizeof *res);
  for (int r = 0; !ierr && r < plan->nrow; r++) {
    sb_campaign_run_dir(dir, plan->id[r], rundir, sizeof rundir);
    if (sb_campaign_run_state(rundir) != SB_RUN_FINISHED) continue;
    snprintf(path, sizeof path, "%s/stats.csv", rundir);
    if (access(path, F_OK)) ierr = sb_stats_write_run_csv(rundir); /* from the track files */
    if (!ierr) ierr = join_run(plan, r, rundir, &b, &header, &first);
    if (!ierr)
      res->nrows++;
    else if (ierr != PETSC_ERR_MEM) { /* left out, reported; the others are joined */
      if (!res->nbad++)
        snprintf(res->first_bad, sizeof res->first_bad, "run '%s': %s", plan->id[r],
                 sb_error_message());
      sb_error_clear();
      ierr = 0;
    }
  }
  free(header);
  if (ierr) free(b.s);
  PetscCall(ierr);
  if (!b.len) { /* nothing finished yet: no table */
    free(b.s);
    PetscFunctionReturn(0);
  }
  snprintf(tmp, sizeof tmp, "%s.tmp", out);
  FILE *f = fopen(tmp, "w");
  int ok = f && fwrite(b.s, 1, b.len, f) == b.len;
  if (f) ok = !fflush(f) && !fsync(fileno(f)) && ok, ok = !fclose(f) && ok;
  free(b.s);
  if (!ok) remove(tmp);
  SB_USER_CHECK(ok, "%s: cannot write the joined table; check the directory and free space", tmp);
  SB_USER_CHECK(!rename(tmp, out), "%s: cannot rename to %s", tmp, out);
  PetscFunctionReturn(0);
}
