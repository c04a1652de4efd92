/* HDF5 files left open when a command fails.
 *
 * A command that stops on an error returns through the PetscCall chain without closing
 * the files it was writing.  Normally HDF5 closes them at MPI_Finalize; but a file whose
 * write failed (disk full, file size limit) cannot be flushed, and HDF5 1.10 then crashes
 * (H5Fclose and the library's clean-up at MPI_Finalize both crash in HDF5 1.10).  A
 * writer whose write failed marks its file lost; the entry point closes the other open
 * files and, when a lost one remains, leaves without finalising HDF5 (what was written
 * before, and run.json's "failed", are on disk).
 */
#pragma once
#include <hdf5.h>

/* A write to `file` failed: it must never be flushed or closed again. */
void sb_h5_lost(hid_t file);
/* Close every HDF5 file this process still has open but the lost ones; return how many
 * stay open (lost or failing to close). */
int sb_h5_close_all(void);
