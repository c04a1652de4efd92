#include "io/sb_h5files.h"
#include <stdlib.h>

enum { SB_H5_LOST_MAX = 64 };
static hid_t sb_h5_lost_ids[SB_H5_LOST_MAX];
static int sb_h5_nlost;

void sb_h5_lost(hid_t file) {
  for (int i = 0; i < sb_h5_nlost; i++)
    if (sb_h5_lost_ids[i] == file) return;
  if (sb_h5_nlost < SB_H5_LOST_MAX) sb_h5_lost_ids[sb_h5_nlost++] = file;
}

static int sb_h5_is_lost(hid_t file) {
  for (int i = 0; i < sb_h5_nlost; i++)
    if (sb_h5_lost_ids[i] == file) return 1;
  return 0;
}

int sb_h5_close_all(void) {
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  ssize_t n = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE);
  if (n <= 0) return n < 0 ? sb_h5_nlost : 0; /* cannot count: assume the lost stay open */
  hid_t *ids = malloc((size_t)n * sizeof *ids);
  if (!ids) return (int)n;
  n = H5Fget_obj_ids(H5F_OBJ_ALL, H5F_OBJ_FILE, (size_t)n, ids);
  int open = 0;
  for (ssize_t i = 0; i < n; i++)
    if (sb_h5_is_lost(ids[i]) || H5Fclose(ids[i]) < 0) open++;
  free(ids);
  return open; /* the lost files are among the open ones */
}
