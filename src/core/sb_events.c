#include "core/sb_events.h"

PetscLogEvent sb_event[SB_EV_N];

static const char *names[SB_EV_N] = {
    "sb:GasStep",      "sb:GasMomentum", "sb:GasPSetup", "sb:GasPSolve", "sb:GasCorrect",
    "sb:GasScalars",   "sb:DemRun",      "sb:DemPairs",  "sb:DemWalls",  "sb:DemLists",
    "sb:DemIntegrate", "sb:DemHalo",     "sb:VoidFrac",  "sb:Exchange",  "sb:Drag",
    "sb:Spray",        "sb:Films",       "sb:Track"};

static PetscClassId sb_classid;
static PetscBool registered;

PetscErrorCode sb_events_register(void) {
  PetscFunctionBegin;
  if (registered) PetscFunctionReturn(0);
  PetscCall(PetscClassIdRegister("spraybed", &sb_classid));
  for (int e = 0; e < SB_EV_N; e++)
    PetscCall(PetscLogEventRegister(names[e], sb_classid, &sb_event[e]));
  registered = PETSC_TRUE;
  PetscFunctionReturn(0);
}

const char *sb_event_name(SbEvent e) {
  return e < SB_EV_N ? names[e] : "?";
}

double sb_events_time(SbEvent e) {
  PetscBool on = PETSC_FALSE;
  PetscEventPerfInfo info;
  if (!registered || e >= SB_EV_N || PetscLogIsActive(&on) || !on) return 0;
  if (PetscLogEventGetPerfInfo(PETSC_DETERMINE, sb_event[e], &info)) return 0;
  return info.time;
}
