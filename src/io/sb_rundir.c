#define _XOPEN_SOURCE 700
#include "io/sb_rundir.h"
#include "core/sb_error.h"
#include "core/sb_json.h"
#include "sb_version.h"
#include <errno.h>
#include <fcntl.h>
#include <dirent.h>
#include <ftw.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

struct SbRunDir_ {
  char path[PETSC_MAX_PATH_LEN];
  char buf[8][PETSC_MAX_PATH_LEN + 64];
  int next;
  int rank;
  char start[32], case_path[PETSC_MAX_PATH_LEN];
  char *cmdline;
  int reopened; /* a restart: case.cfg is the original's */
  int locked;   /* rank 0 holds DIR/.spraybed.lock */
};

/* The marker in run.json by which --force recognises a directory spraybed wrote. */
#define SB_RUNDIR_MARKER "\"marker\": \"spraybed run directory\""

/* Whether dir/run.json is one spraybed wrote (holds the marker). */
static int sb_rundir_is_ours(const char *dir) {
  char rj[PETSC_MAX_PATH_LEN + 16], buf[65536];
  snprintf(rj, sizeof rj, "%s/run.json", dir);
  FILE *f = fopen(rj, "r");
  if (!f) return 0;
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  buf[n] = 0;
  return strstr(buf, SB_RUNDIR_MARKER) != NULL && strstr(buf, "\"program\": \"spraybed\"");
}

/* The lock of a run directory: DIR/.spraybed.lock, created exclusively, naming the
 * process ("PID HOST").  0: taken; else msg says who holds it.  A lock whose process is
 * gone (same host) is stale and taken over. */
static int sb_rundir_lock(const char *dir, char *msg, size_t len) {
  char path[PETSC_MAX_PATH_LEN + 32], host[256] = "?";
  snprintf(path, sizeof path, "%s/.spraybed.lock", dir);
  gethostname(host, sizeof host - 1);
  for (int tries = 0; tries < 2; tries++) {
    int fd = open(path, O_WRONLY | O_CREAT | O_EXCL, 0666);
    if (fd >= 0) {
      char txt[400];
      int l = snprintf(txt, sizeof txt, "%ld %s\n", (long)getpid(), host);
      ssize_t w = write(fd, txt, (size_t)l);
      close(fd);
      (void)w;
      return 0;
    }
    if (errno != EEXIST) return 0; /* cannot lock (read-only?): the writes will say */
    long pid = 0;
    char who[256] = "";
    FILE *f = fopen(path, "r");
    if (f) {
      if (fscanf(f, "%ld %255s", &pid, who) < 1) pid = 0;
      fclose(f);
    }
    int alive = pid > 0 && (kill((pid_t)pid, 0) == 0 || errno == EPERM);
    if (pid > 0 && !strcmp(who, host) && !alive) {
      unlink(path); /* stale: its process is gone */
      continue;
    }
    snprintf(msg, len,
             "%s is in use by spraybed process %ld on %s (%s); wait for that run to end or stop "
             "it (remove the lock file only if no run writes there)",
             dir, pid, who[0] ? who : "?", path);
    return 1;
  }
  return 0;
}

static void sb_rundir_unlock(SbRunDir rd) {
  if (!rd->locked) return;
  char path[PETSC_MAX_PATH_LEN + 32];
  snprintf(path, sizeof path, "%s/.spraybed.lock", rd->path);
  unlink(path);
  rd->locked = 0;
}

static void sb_now(char *buf, size_t n) {
  time_t t = time(NULL);
  struct tm tm;
  gmtime_r(&t, &tm);
  strftime(buf, n, "%Y-%m-%dT%H:%M:%SZ", &tm);
}

static int sb_rm_entry(const char *p, const struct stat *sb, int flag, struct FTW *ftw) {
  (void)sb;
  (void)flag;
  if (ftw->level == 0) return 0;
  return remove(p);
}

static int sb_dir_empty(const char *path) {
  int empty = 1;
  struct stat st;
  if (stat(path, &st)) return 1;
  DIR *d = opendir(path);
  if (!d) return 0;
  struct dirent *e;
  while ((e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
      empty = 0;
      break;
    }
  closedir(d);
  return empty;
}

/* mkdir -p */
static int sb_mkdir_p(const char *dir) {
  char tmp[PETSC_MAX_PATH_LEN];
  snprintf(tmp, sizeof tmp, "%s", dir);
  for (char *p = tmp + 1; *p; p++)
    if (*p == '/') {
      *p = 0;
      if (mkdir(tmp, 0777) && errno != EEXIST) return -1;
      *p = '/';
    }
  return mkdir(tmp, 0777);
}

PetscErrorCode sb_rundir_create(const char *dir, PetscBool force, SbRunDir *rd) {
  PetscFunctionBegin;
  SB_USER_CHECK(dir && *dir, "no run directory given; use -o DIR");
  PetscCall(PetscNew(rd));
  snprintf((*rd)->path, sizeof(*rd)->path, "%s", dir);
  MPI_Comm_rank(PETSC_COMM_WORLD, &(*rd)->rank);
  int bad = 0;
  char msg[PETSC_MAX_PATH_LEN + 400] = "";
  if ((*rd)->rank == 0) {
    struct stat st;
    if (!stat(dir, &st)) {
      if (!S_ISDIR(st.st_mode)) {
        bad = 1;
        snprintf(msg, sizeof msg, "%s exists and is not a directory; choose another -o", dir);
      } else if (!sb_dir_empty(dir) && force && sb_rundir_is_ours(dir) &&
                 sb_rundir_lock(dir, msg, sizeof msg)) {
        bad = 1; /* another run writes there */
      } else if (!sb_dir_empty(dir)) {
        char rj[PETSC_MAX_PATH_LEN + 16];
        snprintf(rj, sizeof rj, "%s/run.json", dir);
        if (!force) {
          bad = 1;
          snprintf(msg, sizeof msg,
                   "%s already holds files; choose another -o or add --force to replace the run",
                   dir);
        } else if (!sb_rundir_is_ours(dir)) {
          bad = 1;
          snprintf(msg, sizeof msg,
                   "%s is not a spraybed run directory (%s); --force will not delete it", dir,
                   access(rj, F_OK) ? "no run.json" : "its run.json was not written by spraybed");
        } else if (nftw(dir, sb_rm_entry, 16, FTW_DEPTH | FTW_PHYS)) {
          bad = 1;
          snprintf(msg, sizeof msg, "%s: cannot remove the old run (%s)", dir, strerror(errno));
        }
      }
    } else if (sb_mkdir_p(dir)) {
      bad = 1;
      snprintf(msg, sizeof msg,
               "cannot create run directory %s (%s); check the path and permissions", dir,
               strerror(errno));
    }
    if (!bad && sb_rundir_lock(dir, msg, sizeof msg)) bad = 1;
    if (!bad) (*rd)->locked = 1;
    if (!bad) {
      char probe[PETSC_MAX_PATH_LEN + 16];
      snprintf(probe, sizeof probe, "%s/.write-test", dir);
      FILE *f = fopen(probe, "w");
      if (!f) {
        bad = 1;
        snprintf(msg, sizeof msg, "run directory %s is not writable (%s)", dir, strerror(errno));
      } else {
        fclose(f);
        remove(probe);
      }
    }
  }
  MPI_Bcast(&bad, 1, MPI_INT, 0, PETSC_COMM_WORLD);
  MPI_Bcast(msg, sizeof msg, MPI_CHAR, 0, PETSC_COMM_WORLD);
  if (bad) {
    sb_rundir_unlock(*rd);
    PetscCall(PetscFree(*rd));
  }
  SB_USER_CHECK(!bad, "%s", msg);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_rundir_reopen(const char *dir, SbRunDir *rd) {
  char rj[PETSC_MAX_PATH_LEN + 16];
  PetscFunctionBegin;
  SB_USER_CHECK(dir && *dir, "no run directory given");
  snprintf(rj, sizeof rj, "%s/run.json", dir);
  SB_USER_CHECK(!access(rj, R_OK), "%s is not a spraybed run directory (no run.json)", dir);
  PetscCall(PetscNew(rd));
  snprintf((*rd)->path, sizeof(*rd)->path, "%s", dir);
  MPI_Comm_rank(PETSC_COMM_WORLD, &(*rd)->rank);
  (*rd)->reopened = 1;
  int bad = 0;
  char msg[PETSC_MAX_PATH_LEN + 400] = "";
  if ((*rd)->rank == 0) {
    bad = sb_rundir_lock(dir, msg, sizeof msg);
    (*rd)->locked = !bad;
  }
  MPI_Bcast(&bad, 1, MPI_INT, 0, PETSC_COMM_WORLD);
  MPI_Bcast(msg, sizeof msg, MPI_CHAR, 0, PETSC_COMM_WORLD);
  if (bad) PetscCall(PetscFree(*rd));
  SB_USER_CHECK(!bad, "%s", msg);
  PetscFunctionReturn(0);
}

const char *sb_rundir_file(SbRunDir rd, const char *name) {
  char *b = rd->buf[rd->next];
  rd->next = (rd->next + 1) % 8;
  size_t lp = strlen(rd->path), ln = strlen(name);
  if (lp + ln + 2 > sizeof rd->buf[0]) ln = sizeof rd->buf[0] - lp - 2;
  memcpy(b, rd->path, lp);
  b[lp] = '/';
  memcpy(b + lp + 1, name, ln);
  b[lp + 1 + ln] = 0;
  return b;
}

const char *sb_rundir_path(SbRunDir rd) {
  return rd->path;
}

PetscErrorCode sb_file_write_atomic(const char *path, const char *text, size_t len) {
  char tmp[PETSC_MAX_PATH_LEN + 16];
  PetscFunctionBegin;
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
  SB_USER_CHECK(fd >= 0, "cannot write %s (%s); check space and permissions", tmp, strerror(errno));
  size_t off = 0;
  while (off < len) {
    ssize_t w = write(fd, text + off, len - off);
    if (w < 0) {
      int e = errno;
      close(fd);
      unlink(tmp);
      SB_USER_ERROR("writing %s failed (%s); free disk space and run again", path, strerror(e));
    }
    off += (size_t)w;
  }
  if (fsync(fd) || close(fd)) {
    int e = errno;
    unlink(tmp);
    SB_USER_ERROR("writing %s failed (%s); free disk space and run again", path, strerror(e));
  }
  SB_USER_CHECK(!rename(tmp, path), "cannot rename %s to %s (%s)", tmp, path, strerror(errno));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_rundir_write_json(SbRunDir rd, const char *status, const char *reason) {
  char *text = NULL;
  size_t len = 0;
  PetscFunctionBegin;
  if (rd->rank) PetscFunctionReturn(0);
  FILE *f = open_memstream(&text, &len);
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_MEM, "open_memstream failed");
  SbJson j;
  char now[32];
  sb_now(now, sizeof now);
  int size;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  PetscCall(sb_json_create(f, &j));
  sb_json_begin_object(j, NULL);
  sb_json_string(j, "program", "spraybed");
  sb_json_string(j, "marker", "spraybed run directory"); /* what --force recognises */
  sb_json_string(j, "version", SB_VERSION);
  sb_json_string(j, "case", rd->case_path);
  sb_json_string(j, "command_line", rd->cmdline ? rd->cmdline : "");
  sb_json_int(j, "ranks", size);
  sb_json_string(j, "start", rd->start);
  if (strcmp(status, "running"))
    sb_json_string(j, "end", now);
  else
    sb_json_null(j, "end");
  sb_json_string(j, "updated", now);
  sb_json_string(j, "status", status);
  if (reason) sb_json_string(j, "reason", reason);
  sb_json_string(j, "resolved_case", "resolved.cfg");
  sb_json_end_object(j);
  PetscCall(sb_json_destroy(&j));
  fclose(f);
  const char *path = sb_rundir_file(rd, "run.json");
  PetscErrorCode ierr = sb_file_write_atomic(path, text, len);
  if (ierr) {
    /* A full disk: no block for the new file.  run.json is small; rewritten in place it
     * fits the block it already has (not atomic, but better than a stale "running"). */
    int fd = open(path, O_WRONLY);
    int bad = fd < 0;
    if (!bad) bad = pwrite(fd, text, len, 0) != (ssize_t)len || ftruncate(fd, (off_t)len);
    if (!bad) bad = fsync(fd) != 0;
    if (fd >= 0 && close(fd)) bad = 1;
    if (!bad) ierr = 0;
  }
  free(text);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_copy_file(const char *from, const char *to) {
  PetscFunctionBegin;
  FILE *f = fopen(from, "rb");
  SB_USER_CHECK(f, "cannot read %s", from);
  char *text = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&text, &len);
  char buf[8192];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, f)) > 0)
    fwrite(buf, 1, n, m);
  fclose(f);
  fclose(m);
  PetscErrorCode ierr = sb_file_write_atomic(to, text, len);
  free(text);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_rundir_start(SbRunDir rd, SbCase c, int argc, char **argv) {
  PetscFunctionBegin;
  sb_now(rd->start, sizeof rd->start);
  snprintf(rd->case_path, sizeof rd->case_path, "%s", sb_case_path(c));
  size_t len = 16;
  for (int i = 0; i < argc; i++)
    len += strlen(argv[i]) + 3;
  PetscCall(PetscMalloc1(len, &rd->cmdline));
  rd->cmdline[0] = 0;
  strcat(rd->cmdline, "spraybed");
  for (int i = 0; i < argc; i++) {
    strcat(rd->cmdline, " ");
    strcat(rd->cmdline, argv[i]);
  }
  if (!rd->rank) {
    if (!rd->reopened && !access(sb_case_path(c), R_OK))
      PetscCall(sb_copy_file(sb_case_path(c), sb_rundir_file(rd, "case.cfg")));
    char *text = NULL;
    size_t tl = 0;
    FILE *m = open_memstream(&text, &tl);
    PetscCall(sb_case_write_resolved(c, m));
    fclose(m);
    PetscErrorCode ierr = sb_file_write_atomic(sb_rundir_file(rd, "resolved.cfg"), text, tl);
    free(text);
    PetscCall(ierr);
  }
  PetscCall(sb_rundir_write_json(rd, "running", NULL));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_rundir_finish(SbRunDir rd, const char *status, const char *reason) {
  PetscFunctionBegin;
  PetscCall(sb_rundir_write_json(rd, status, reason));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_rundir_destroy(SbRunDir *rd) {
  PetscFunctionBegin;
  if (!*rd) PetscFunctionReturn(0);
  sb_rundir_unlock(*rd);
  PetscCall(PetscFree((*rd)->cmdline));
  PetscCall(PetscFree(*rd));
  PetscFunctionReturn(0);
}
