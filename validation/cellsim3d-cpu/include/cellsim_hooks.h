// Read-only probes that build.sh inserts into CellSim3D's main loop (the scratch copy only), so
// that cellsim can compare its numbers with CellSim3D's at full single precision. They copy
// arrays out and write them to files named by environment variables; they change nothing, and
// without the variables they do nothing.
//
//   CELLSIM3D_DUMP=FILE         node records (positions, velocities, the stored conservative,
//                               dissipative, contact and friction forces) and cell records
//   CELLSIM3D_DUMP_STEPS=LIST   which steps get node records: "0" (after the initial force
//                               evaluation), "0,1,100", "all", or "every:N"; default "0"
//   CELLSIM3D_CELLS=FILE        after the division phase of a step, one text line per cell
//                               every CELLSIM3D_CELLS_EVERY steps (default 1), and at a step
//                               with divisions one line per mother and per new cell:
//                               step n_cells kind id cm_x cm_y cm_z volume pressure
//                               kind c: a cell; d: a mother (centre and volume before it
//                               divided); b: a new cell (its slot's stale centre and volume);
//                               id is CellSim3D's CellINdex (a mother's first daughter keeps it)
//   CELLSIM3D_STOP_AFTER=STEP   exit (status 0) once that step's records are written
//
// Node record (little-endian): int32 magic 0x43533344, int32 step, int32 n_cells, then for each
// cell and each of its 180 nodes 18 float32: x y z, vx vy vz, Fc xyz, Fd xyz, Fcontact xyz,
// Ffriction xyz; then per cell 5 float32: cm xyz, volume, pressure.
#pragma once


namespace cellsim_hooks {

struct Arrays {
    const float *x, *y, *z, *vx, *vy, *vz;
    const float *fcx, *fcy, *fcz, *fdx, *fdy, *fdz;
    const float *fex, *fey, *fez, *ffx, *ffy, *ffz;
    const float *cmx, *cmy, *cmz, *volume, *pressure;
};

// Exits (status 0) when CELLSIM3D_STOP_AFTER names this step.
void maybe_stop(int step);
// Writes a node record when CELLSIM3D_DUMP is set and CELLSIM3D_DUMP_STEPS names this step.
void nodes(int step, int n_cells, const Arrays& a);
// Writes cell lines when CELLSIM3D_CELLS is set.
void cells(int step, int n_cells, const float* cmx, const float* cmy, const float* cmz,
           const float* volume, const float* pressure, const int* cell_index, int divisions,
           const int* mothers);

}  // namespace cellsim_hooks

// The probes as build.sh inserts them, in terms of CellSim3D's global array names.
#define CELLSIM_HOOK_ARRAYS                                                                     \
    cellsim_hooks::Arrays {                                                                     \
        d_X, d_Y, d_Z, d_velListX, d_velListY, d_velListZ, d_fConList.x, d_fConList.y,          \
            d_fConList.z, d_fDisList.x, d_fDisList.y, d_fDisList.z, d_ExtForces.x,              \
            d_ExtForces.y, d_ExtForces.z, d_ConFricForces.x, d_ConFricForces.y,                 \
            d_ConFricForces.z, d_CMx, d_CMy, d_CMz, d_volume, d_pressList                       \
    }
#define CELLSIM_HOOK_NODES(step)                                                                \
    do {                                                                                        \
        cellsim_hooks::nodes((step), No_of_C180s, CELLSIM_HOOK_ARRAYS);                         \
    } while (0)
// num_cell_div is refreshed by the division phase of each step (0 in a step without one).
#define CELLSIM_HOOK_CELLS(step)                                                                \
    do {                                                                                        \
        cellsim_hooks::cells((step), No_of_C180s, d_CMx, d_CMy, d_CMz, d_volume, d_pressList,   \
                             d_CellINdex, (step) <= Time_steps ? num_cell_div : 0,              \
                             d_cell_div_inds);                                                  \
        cellsim_hooks::maybe_stop(step);                                                        \
    } while (0)
