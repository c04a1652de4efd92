/* Errors.
 *
 * Every fallible function returns PetscErrorCode and wraps its calls in PetscCall().
 * Conditions a user can cause (bad case file, bad option, bad table) are raised with
 * SB_USER_CHECK / sb_user_error and the code PETSC_ERR_USER_INPUT; their message is
 * one line "FILE:LINE: what is wrong; what to do" (or "what; what to do" when no file
 * is involved).  main() prints it as "spraybed: error: <message>" and exits 2.  Any
 * other error is an internal failure: one line naming the function, exit 1.
 */
#pragma once
#include <petscsys.h>

#define SB_ERR_USER PETSC_ERR_USER_INPUT

/* A user error: the condition is false -> fail with the formatted one-line message. */
#define SB_USER_CHECK(cond, ...) PetscCheck(cond, PETSC_COMM_SELF, SB_ERR_USER, __VA_ARGS__)
#define SB_USER_ERROR(...)       SETERRQ(PETSC_COMM_SELF, SB_ERR_USER, __VA_ARGS__)
/* A failure that every rank of a collective operation knows of (its status agreed over the
 * ranks), said once: rank 0 fails with code, the other ranks with the same message as a
 * user error, which only rank 0 prints. */
#define SB_AGREED_CHECK(cond, rank, code, ...)                                                     \
  do {                                                                                             \
    if (!(cond)) {                                                                                 \
      if ((rank) == 0) SETERRQ(PETSC_COMM_SELF, code, __VA_ARGS__);                                \
      SB_USER_ERROR(__VA_ARGS__);                                                                  \
    }                                                                                              \
  } while (0)

/* Install the error handler that records the first message instead of printing a
 * traceback.  Call once after PetscInitialize. */
PetscErrorCode sb_error_install(void);
/* The message recorded for the last error (empty if none). */
const char *sb_error_message(void);
/* Print the recorded error on stderr in the program's format and return the exit
 * status for it: 0 (ierr == 0), 2 (user error) or 1 (internal failure). */
int sb_error_report(PetscErrorCode ierr);
/* Forget a recorded error (tests that expect a failure call this). */
void sb_error_clear(void);
/* A closed standard output (the reader of a pipe left: `spraybed export DIR | head -1`).
 * sb_error_pipe_quiet ignores SIGPIPE (replacing PETSc's handler, which would print a
 * "Caught signal number 13 Broken Pipe" block and abort MPI), so writes fail with EPIPE
 * instead; sb_error_stdout_closed then tells (1) that the standard output is a pipe or
 * socket nobody reads any more.  main() ends such a command quietly with status 0: the
 * reader took what it wanted. */
void sb_error_pipe_quiet(void);
int sb_error_stdout_closed(void);
