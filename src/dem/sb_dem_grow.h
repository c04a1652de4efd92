/* Resize an array of the particle store or the decomposition to n entries (at least one,
 * so that a NULL result always means out of memory); a PetscErrorCode function's error. */
#pragma once
#include <petscsys.h>
#include <stdlib.h>

#define SB_DEM_GROW(ptr, n)                                                                        \
  do {                                                                                             \
    void *q_ = realloc((ptr), (size_t)((n) > 0 ? (n) : 1) * sizeof *(ptr));                        \
    PetscCheck(q_, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");                               \
    (ptr) = q_;                                                                                    \
  } while (0)
