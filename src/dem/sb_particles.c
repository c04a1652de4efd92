/* The particle store's field table (dem/sb_particles.h). */
#include "dem/sb_particles.h"
#include <stdlib.h>
#include <string.h>

static size_t type_size(SbFieldType t, size_t size) {
  switch (t) {
  case SB_FIELD_DOUBLE:
    return sizeof(double);
  case SB_FIELD_INT:
    return sizeof(int);
  case SB_FIELD_INT64:
    return sizeof(int64_t);
  case SB_FIELD_STRUCT:
    return size;
  }
  return 0;
}

static void bind_sync(SbParticles *p, const SbFieldEntry *e) {
  if (e->bind) memcpy((char *)p + e->bind, &e->data, sizeof(void *));
}

static void fill_default(const SbFieldEntry *e, int lo, int hi) {
  for (int i = lo; i < hi; i++)
    for (int k = 0; k < e->width; k++)
      memcpy((char *)e->data + (size_t)i * e->bytes + (size_t)k * e->size, e->init, e->size);
}

SbField sb_particles_lookup(const SbParticles *p, const char *name) {
  for (int k = 0; k < p->nfield; k++)
    if (!strcmp(p->field[k].name, name)) return k;
  return -1;
}

double *sb_particles_doubles(const SbParticles *p, const char *name) {
  SbField h = sb_particles_lookup(p, name);
  return h >= 0 && p->field[h].type == SB_FIELD_DOUBLE ? p->field[h].data : NULL;
}

PetscErrorCode sb_particles_register_bound(SbParticles *p, const SbFieldSpec *s, size_t offset,
                                           SbField *h) {
  PetscFunctionBegin;
  PetscCheck(s->name && s->name[0], PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "a field needs a name");
  const size_t size = type_size(s->type, s->size);
  PetscCheck(size > 0 && size <= SB_FIELD_INIT_MAX && s->width >= 1, PETSC_COMM_SELF,
             PETSC_ERR_ARG_OUTOFRANGE, "particle field %s: element of %zu bytes, width %d", s->name,
             size, s->width);
  SbField k = sb_particles_lookup(p, s->name);
  if (k >= 0) {
    const SbFieldEntry *e = &p->field[k];
    PetscCheck(
        e->type == s->type && e->size == size && e->width == s->width && e->flags == s->flags,
        PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
        "particle field %s registered twice, differently (type %d, %zu bytes x %d, flags "
        "%u; now type %d, %zu bytes x %d, flags %u)",
        s->name, (int)e->type, e->size, e->width, e->flags, (int)s->type, size, s->width, s->flags);
    *h = k;
    PetscFunctionReturn(0);
  }
  PetscCheck(p->nfield < SB_FIELD_MAX, PETSC_COMM_SELF, PETSC_ERR_SUP,
             "more than %d particle fields (raise SB_FIELD_MAX)", SB_FIELD_MAX);
  PetscCheck(strlen(s->name) < sizeof p->field[0].name, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "particle field name %s is too long", s->name);
  PetscCheck(!(s->flags & SB_FIELD_SNAPSHOT) || (s->type == SB_FIELD_DOUBLE && s->width == 1),
             PETSC_COMM_SELF, PETSC_ERR_SUP,
             "particle field %s: snapshots hold scalars of doubles only", s->name);
  PetscCheck(!(s->flags & SB_FIELD_CHECKPOINT) || s->type != SB_FIELD_STRUCT ||
                 (s->write && s->read),
             PETSC_COMM_SELF, PETSC_ERR_ARG_NULL,
             "particle field %s: a checkpointed struct needs its write and read", s->name);
  SbFieldEntry *e = &p->field[p->nfield];
  memset(e, 0, sizeof *e);
  snprintf(e->name, sizeof e->name, "%s", s->name);
  snprintf(e->unit, sizeof e->unit, "%s", s->unit ? s->unit : "1");
  snprintf(e->description, sizeof e->description, "%s", s->description ? s->description : "");
  e->type = s->type;
  e->size = size;
  e->width = s->width;
  e->bytes = size * (size_t)s->width;
  e->flags = s->flags;
  if (s->init) memcpy(e->init, s->init, size);
  e->write = s->write;
  e->read = s->read;
  e->bind = offset;
  /* room for the store's entries; those that exist take the initial value */
  e->data = malloc(p->cap > 0 ? (size_t)p->cap * e->bytes : e->bytes);
  PetscCheck(e->data, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  fill_default(e, 0, p->n_owned + p->n_halo);
  bind_sync(p, e);
  *h = p->nfield++;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_particles_register(SbParticles *p, const SbFieldSpec *s, SbField *h) {
  PetscFunctionBegin;
  PetscCall(sb_particles_register_bound(p, s, 0, h));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_particles_reserve(SbParticles *p, int cap) {
  PetscFunctionBegin;
  if (cap <= p->cap) PetscFunctionReturn(0);
  for (int k = 0; k < p->nfield; k++) {
    SbFieldEntry *e = &p->field[k];
    void *q = realloc(e->data, (size_t)cap * e->bytes);
    PetscCheck(q, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    e->data = q;
    bind_sync(p, e);
  }
  p->cap = cap;
  PetscFunctionReturn(0);
}

void sb_particles_free(SbParticles *p) {
  for (int k = 0; k < p->nfield; k++) {
    free(p->field[k].data);
    p->field[k].data = NULL;
    bind_sync(p, &p->field[k]);
  }
  p->nfield = 0;
  p->cap = p->n_owned = p->n_halo = 0;
}

void sb_particles_field_default(SbParticles *p, SbField h, int lo, int hi) {
  fill_default(&p->field[h], lo, hi);
}

void sb_particles_set_default(SbParticles *p, int i) {
  for (int k = 0; k < p->nfield; k++)
    fill_default(&p->field[k], i, i + 1);
}

PetscErrorCode sb_particles_permute(SbParticles *p, const int *perm, int n) {
  size_t es = 1;
  PetscFunctionBegin;
  if (n <= 0) PetscFunctionReturn(0);
  for (int k = 0; k < p->nfield; k++)
    es = PetscMax(es, p->field[k].bytes);
  char *tmp = malloc((size_t)n * es);
  PetscCheck(tmp, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  for (int k = 0; k < p->nfield; k++) {
    const size_t b = p->field[k].bytes;
    char *c = p->field[k].data;
    for (int i = 0; i < n; i++)
      memcpy(tmp + (size_t)i * b, c + (size_t)perm[i] * b, b);
    memcpy(c, tmp, (size_t)n * b);
  }
  free(tmp);
  PetscFunctionReturn(0);
}

void sb_particles_move(SbParticles *p, int to, int from) {
  if (to == from) return;
  for (int k = 0; k < p->nfield; k++) {
    const size_t b = p->field[k].bytes;
    char *c = p->field[k].data;
    memcpy(c + (size_t)to * b, c + (size_t)from * b, b);
  }
}

size_t sb_particles_entry_bytes(const SbParticles *p) {
  size_t s = 0;
  for (int k = 0; k < p->nfield; k++)
    if (p->field[k].flags & SB_FIELD_MOVE) s += p->field[k].bytes;
  return s;
}

void sb_particles_pack(const SbParticles *p, int i, void *buf) {
  char *o = buf;
  for (int k = 0; k < p->nfield; k++) {
    const SbFieldEntry *e = &p->field[k];
    if (!(e->flags & SB_FIELD_MOVE)) continue;
    memcpy(o, (const char *)e->data + (size_t)i * e->bytes, e->bytes);
    o += e->bytes;
  }
}

void sb_particles_unpack(SbParticles *p, int i, const void *buf) {
  const char *o = buf;
  for (int k = 0; k < p->nfield; k++) {
    const SbFieldEntry *e = &p->field[k];
    if (!(e->flags & SB_FIELD_MOVE)) {
      fill_default(e, i, i + 1);
      continue;
    }
    memcpy((char *)e->data + (size_t)i * e->bytes, o, e->bytes);
    o += e->bytes;
  }
}
