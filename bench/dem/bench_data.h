/* What both DEM benchmark drivers share: the Table 4 contact parameters of the bench bed,
 * the process CPU clock, and the bed in LAMMPS data format (written by bench_dem). */
#pragma once
#include "dem/sb_dem.h"
#include <petscsys.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double cpu_time(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static SbDemParams params(void) {
  SbDemOptions o;
  memset(&o, 0, sizeof o);
  o.timestep = 1e-4;
  o.skin = 1e-3;
  o.gravity = 9.81;
  o.sort_interval = 20;
  o.pp = (SbMaterial){1e6, 0.22, 0.051, 0.3, 0.083};
  o.pw = (SbMaterial){2e6, 0.22, 0.051, 0.3, 0.028};
  return sb_dem_params_from_options(&o);
}

static PetscErrorCode read_data(SbDem dem, const char *path) {
  FILE *f = fopen(path, "r");
  char line[512];
  int n = 0, section = 0;
  PetscFunctionBegin;
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot read %s", path);
  while (fgets(line, sizeof line, f)) {
    if (strstr(line, " atoms")) n = atoi(line);
    if (!strncmp(line, "Atoms", 5)) section = 1;
    if (!strncmp(line, "Velocities", 10)) section = 2;
    int id, type;
    double a[6];
    if (section == 1 && sscanf(line, "%d %d %lf %lf %lf %lf %lf", &id, &type, &a[0], &a[1], &a[2],
                               &a[3], &a[4]) == 7)
      PetscCall(sb_dem_add(dem, &a[2], 0.5 * a[0], a[1], NULL));
    if (section == 2 && sscanf(line, "%d %lf %lf %lf %lf %lf %lf", &id, &a[0], &a[1], &a[2], &a[3],
                               &a[4], &a[5]) == 7) {
      SbParticles *p = sb_dem_particles(dem);
      for (int k = 0; k < 3; k++) {
        p->v[3 * (id - 1) + k] = a[k];
        p->omega[3 * (id - 1) + k] = a[3 + k];
      }
    }
  }
  fclose(f);
  PetscCheck(sb_dem_particles(dem)->n_owned == n, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: %d atoms announced, %d read", path, n, sb_dem_particles(dem)->n_owned);
  sb_dem_refresh(dem);
  PetscFunctionReturn(0);
}
