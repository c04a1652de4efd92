#define _XOPEN_SOURCE 700
/* spraybed: the command-line program.  main() only initialises PETSc/MPI, dispatches
 * to a subcommand of the table in commands.c and turns its error into an exit status
 * (0 success, 2 user error, 1 internal failure). */
#include "cli/sb_cli.h"
#include "core/sb_error.h"
#include "io/sb_h5files.h"
#include "sb_version.h"
#include <errno.h>
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void sb_usage(FILE *f) {
  fprintf(f, "usage: spraybed COMMAND [options]\n\n"
             "CFD-DEM simulation of fluidized bed spray granulation and the product-property\n"
             "workflow of lab-to-pilot scale-up.\n\ncommands:\n");
  for (int i = 0; i < sb_ncommands; i++)
    fprintf(f, "  %-10s %s\n", sb_commands[i].name, sb_commands[i].summary);
  fprintf(f, "  %-10s %s\n\n", "help", "help COMMAND prints the options of a command");
  fprintf(f,
          "Options common to all: --help.  PETSc options go in PETSC_OPTIONS or --petsc \"...\".\n"
          "Exit status: 0 success, 2 user error (one line), 1 internal failure.  A closed\n"
          "standard output (`| head`) ends a command quietly with status 0.\n");
}

static int sb_remove_entry(const char *p, const struct stat *sb, int flag, struct FTW *ftw) {
  return remove(p);
}

static const SbCommand *sb_find(const char *name) {
  for (int i = 0; i < sb_ncommands; i++)
    if (!strcmp(sb_commands[i].name, name)) return &sb_commands[i];
  return NULL;
}

static PetscErrorCode sb_main(int argc, char **argv) {
  PetscFunctionBegin;
  if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
    sb_usage(stdout);
    PetscFunctionReturn(0);
  }
  if (!strcmp(argv[1], "--version")) {
    printf("spraybed %s\n", SB_VERSION);
    PetscFunctionReturn(0);
  }
  if (!strcmp(argv[1], "help")) {
    if (argc < 3) {
      sb_usage(stdout);
      PetscFunctionReturn(0);
    }
    const SbCommand *c = sb_find(argv[2]);
    SB_USER_CHECK(c, "no command '%s'; 'spraybed --help' lists them", argv[2]);
    printf("%s", c->usage);
    PetscFunctionReturn(0);
  }
  const SbCommand *c = sb_find(argv[1]);
  SB_USER_CHECK(c, "no command '%s'; 'spraybed --help' lists them", argv[1]);
  for (int i = 2; i < argc; i++)
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      printf("%s", c->usage);
      PetscFunctionReturn(0);
    }
  PetscCall(c->fn(argc - 1, argv + 1));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv) {
  /* PETSc sees no command-line arguments: ours are double-dash options.  PETSc's
   * own come from PETSC_OPTIONS or from --petsc "..." (inserted here). */
  /* Started without mpirun, Open MPI need not look for a runtime to join: this makes a
   * serial start (check, props, ...) several times faster.  Such a singleton also gets a
   * session directory of its own: concurrent singletons sharing one race in Open MPI's
   * clean-up (MPI_Init then fails at random when several runs start at once, as in a
   * campaign).  No effect under mpirun. */
  char session[PETSC_MAX_PATH_LEN] = "";
  if (!getenv("OMPI_COMM_WORLD_SIZE")) {
    setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
    const char *base = getenv("OMPI_MCA_orte_tmpdir_base");
    if (!base) base = getenv("TMPDIR");
    snprintf(session, sizeof session, "%s/spraybed-mpi-XXXXXX", base && *base ? base : "/tmp");
    if (mkdtemp(session))
      setenv("OMPI_MCA_orte_tmpdir_base", session, 1);
    else
      session[0] = 0;
  }
  PetscErrorCode ierr = PetscInitializeNoArguments();
  if (ierr) {
    fprintf(stderr, "spraybed: internal error: PETSc/MPI initialisation failed\n");
    return 1;
  }
  sb_error_install();
  sb_error_pipe_quiet(); /* after PETSc's signal handlers: a closed pipe is no crash */
  /* Results are printed once: ranks other than 0 write no standard output. */
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank > 0 && !freopen("/dev/null", "w", stdout)) return 1;
  for (int i = 1; i + 1 < argc; i++)
    if (!strcmp(argv[i], "--petsc")) {
      ierr = PetscOptionsInsertString(NULL, argv[i + 1]);
      if (ierr) break;
      memmove(&argv[i], &argv[i + 2], sizeof(char *) * (size_t)(argc - i - 1));
      argc -= 2;
      i--;
    }
  if (!ierr) ierr = sb_main(argc, argv);
  int out_bad = fflush(stdout) || ferror(stdout);
  int status;
  if (out_bad && sb_error_stdout_closed()) {
    /* the reader of the pipe left (`| head`): what it read is what it wanted; the command
     * stopped at its next write check or ran to its end: no message, status 0 */
    status = 0;
    out_bad = 0;
  } else
    status = sb_error_report(ierr);
  if (out_bad && !status) {
    /* results that did not reach their file are a failure, whatever the command */
    fprintf(stderr, "spraybed: error: standard output: write failed (%s); check the disk space\n",
            strerror(errno));
    status = 2;
  }
  if (ierr && sb_h5_close_all() > 0) {
    /* a file that cannot be flushed (disk full): HDF5 would crash finalising it */
    fflush(stderr);
    if (session[0]) nftw(session, sb_remove_entry, 16, FTW_DEPTH | FTW_PHYS);
    _exit(status);
  }
  PetscFinalize();
  if (session[0]) nftw(session, sb_remove_entry, 16, FTW_DEPTH | FTW_PHYS);
  return status;
}
