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

PetscErrorCode sb_events_start(void) {
  PetscBool on = PETSC_FALSE;
  PetscFunctionBegin;
  PetscCall(sb_events_register());
  PetscCall(PetscLogIsActive(&on));
  if (!on) PetscCall(PetscLogDefaultBegin());
  PetscFunctionReturn(0);
}

void sb_events_snapshot(double t[SB_EV_N]) {
  for (int e = 0; e < SB_EV_N; e++)
    t[e] = sb_events_time((SbEvent)e);
}

void sb_events_json(FILE *f, const double t0[SB_EV_N], double steps) {
  double t[SB_EV_N];
  sb_events_snapshot(t);
  fprintf(f, "\"phases_per_step_s\": {");
  for (int e = 0; e < SB_EV_N; e++)
    fprintf(f, "%s\"%s\": %.6g", e ? ", " : "", names[e] + 3,
            (t[e] - t0[e]) / (steps > 0 ? steps : 1));
  fprintf(f, "}");
}
