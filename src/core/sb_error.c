#include "core/sb_error.h"
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static char sb_err_msg[2048];
static char sb_err_where[512];
static PetscErrorCode sb_err_code;

static PetscErrorCode sb_error_handler(MPI_Comm comm, int line, const char *fun, const char *file,
                                       PetscErrorCode n, PetscErrorType p, const char *mess,
                                       void *ctx) {
  if (p == PETSC_ERROR_INITIAL) {
    snprintf(sb_err_msg, sizeof sb_err_msg, "%s", mess ? mess : "");
    /* PETSc's allocators (PetscMallocAlign, PetscReallocAlign, PetscTrMalloc...): the
     * code of this PETSc build is not always PETSC_ERR_MEM (3.18: 4865) */
    if (fun && (!strncmp(fun, "PetscMalloc", 11) || !strncmp(fun, "PetscRealloc", 12) ||
                !strncmp(fun, "PetscTrMalloc", 13) || !strncmp(fun, "PetscTrRealloc", 14)))
      n = PETSC_ERR_MEM;
    sb_err_code = n;
    if (n == PETSC_ERR_MEM)
      /* the machine's limit, not a bug: what to reduce (docs/cluster.md, "Memory") */
      snprintf(sb_err_msg, sizeof sb_err_msg,
               "out of memory (an allocation in %s() failed%s%s): the case needs more memory "
               "than this process may use (ulimit -v, the node's memory); make it smaller "
               "(bed.mass, a coarser gas.cell_size), or run it on more ranks or on a node with "
               "more memory (about 60 MB a rank plus 2 kB a parcel, docs/cluster.md)",
               fun ? fun : "?", mess && *mess && strcmp(mess, "out of memory") ? ": " : "",
               mess && *mess && strcmp(mess, "out of memory") ? mess : "");
    snprintf(sb_err_where, sizeof sb_err_where, "%s() at %s:%d", fun ? fun : "?", file ? file : "?",
             line);
  }
  return n;
}

PetscErrorCode sb_error_install(void) {
  PetscFunctionBegin;
  PetscCall(PetscPushErrorHandler(sb_error_handler, NULL));
  PetscFunctionReturn(0);
}

const char *sb_error_message(void) {
  return sb_err_msg;
}

void sb_error_clear(void) {
  sb_err_msg[0] = 0;
  sb_err_where[0] = 0;
  sb_err_code = 0;
}

int sb_error_report(PetscErrorCode ierr) {
  if (!ierr) return 0;
  if (ierr == SB_ERR_USER || sb_err_code == SB_ERR_USER) {
    /* A user error is the same on every rank (inputs are read everywhere): say it once. */
    int init = 0, rank = 0;
    MPI_Initialized(&init);
    if (init) MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) fprintf(stderr, "spraybed: error: %s\n", sb_err_msg);
    return 2;
  }
  if (ierr == PETSC_ERR_MEM || sb_err_code == PETSC_ERR_MEM || ierr == PETSC_ERR_FILE_WRITE ||
      sb_err_code == PETSC_ERR_FILE_WRITE) {
    /* the environment (disk full, no permission, out of memory), not a bug: one line, on
     * the rank it hit */
    fprintf(stderr, "spraybed: error: %s\n", sb_err_msg);
    return 2;
  }
  const char *what = NULL;
  PetscErrorMessage(ierr, &what, NULL);
  fprintf(stderr, "spraybed: internal error: %s%s%s (in %s); please report it\n",
          what ? what : "unknown", sb_err_msg[0] ? ": " : "", sb_err_msg,
          sb_err_where[0] ? sb_err_where : "?");
  return 1;
}

void sb_error_pipe_quiet(void) {
  signal(SIGPIPE, SIG_IGN);
}

int sb_error_stdout_closed(void) {
  struct pollfd p = {.fd = STDOUT_FILENO, .events = POLLOUT};
  /* the write end of a pipe without readers polls POLLERR; a socket closed by its peer
   * POLLERR or POLLHUP */
  return poll(&p, 1, 0) == 1 && (p.revents & (POLLERR | POLLHUP));
}
