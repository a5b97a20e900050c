// Read-only probes that build.sh inserts into CellSim3D's main loop (the scratch copy only), so
// that cellsim can compare its numbers with CellSim3D's at full single precision. They copy
// arrays out and write them to files named by environment variables; they change nothing, and
// without the variables they do nothing.
//
//   CELLSIM3D_DUMP=FILE         node records (positions, velocities, the stored conservative,
//                               dissipative, contact and friction forces) and cell records
//   CELLSIM3D_DUMP_STEPS=LIST   which steps get node records: "0" (after the initial force
//                               evaluation), "0,1,100", "all", or "every:N"; default "0"
//   CELLSIM3D_CELLS=FILE        one text line per cell every CELLSIM3D_CELLS_EVERY steps (default
//                               1) after the division phase of the step, and at every step whose
//                               divisions changed the number of cells:
//                               step n_cells cell cm_x cm_y cm_z volume pressure
//   CELLSIM3D_STOP_AFTER=STEP   exit (status 0) once that step's records are written
//
// Node record (little-endian): int32 magic 0x43533344, int32 step, int32 n_cells, then for each
// cell and each of its 180 nodes 18 float32: x y z, vx vy vz, Fc xyz, Fd xyz, Fcontact xyz,
// Ffriction xyz; then per cell 5 float32: cm xyz, volume, pressure.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace cellsim_hooks {

inline bool wants_step(int step) {
    const char* list = std::getenv("CELLSIM3D_DUMP_STEPS");
    std::string s = list ? list : "0";
    if (s == "all") return true;
    if (s.rfind("every:", 0) == 0) {
        const int n = std::atoi(s.c_str() + 6);
        return n > 0 && step % n == 0;
    }
    std::size_t pos = 0;
    while (pos <= s.size()) {
        std::size_t end = s.find(',', pos);
        if (end == std::string::npos) end = s.size();
        if (end > pos && std::atoi(s.substr(pos, end - pos).c_str()) == step) return true;
        pos = end + 1;
    }
    return false;
}

inline void maybe_stop(int step) {
    const char* stop = std::getenv("CELLSIM3D_STOP_AFTER");
    if (stop && std::atoi(stop) == step) {
        std::fflush(nullptr);
        std::_Exit(0);
    }
}

struct Arrays {
    const float *x, *y, *z, *vx, *vy, *vz;
    const float *fcx, *fcy, *fcz, *fdx, *fdy, *fdz;
    const float *fex, *fey, *fez, *ffx, *ffy, *ffz;
    const float *cmx, *cmy, *cmz, *volume, *pressure;
};

inline void nodes(int step, int n_cells, const Arrays& a) {
    const char* path = std::getenv("CELLSIM3D_DUMP");
    if (path == nullptr || !wants_step(step)) return;
    (void)hipDeviceSynchronize();
    static bool first = true;
    FILE* f = std::fopen(path, first ? "wb" : "ab");
    first = false;
    if (f == nullptr) {
        std::perror(path);
        std::exit(3);
    }
    const std::int32_t head[3] = {0x43533344, step, n_cells};
    std::fwrite(head, sizeof head, 1, f);
    const float* const arr[18] = {a.x,   a.y,   a.z,   a.vx,  a.vy,  a.vz,  a.fcx, a.fcy, a.fcz,
                                  a.fdx, a.fdy, a.fdz, a.fex, a.fey, a.fez, a.ffx, a.ffy, a.ffz};
    std::vector<float> buf(18);
    for (int c = 0; c < n_cells; ++c)
        for (int i = 0; i < 180; ++i) {
            const std::size_t k = static_cast<std::size_t>(c) * 192 + i;
            for (int q = 0; q < 18; ++q) buf[q] = arr[q][k];
            std::fwrite(buf.data(), sizeof(float), 18, f);
        }
    for (int c = 0; c < n_cells; ++c) {
        const float cell[5] = {a.cmx[c], a.cmy[c], a.cmz[c], a.volume[c], a.pressure[c]};
        std::fwrite(cell, sizeof cell, 1, f);
    }
    std::fclose(f);
}

inline void cells(int step, int n_cells, const float* cmx, const float* cmy, const float* cmz,
                  const float* volume, const float* pressure) {
    const char* path = std::getenv("CELLSIM3D_CELLS");
    if (path == nullptr) return;
    static int last_n = -1;
    const char* every_s = std::getenv("CELLSIM3D_CELLS_EVERY");
    const int every = every_s ? std::atoi(every_s) : 1;
    if (n_cells == last_n && !(every > 0 && step % every == 0)) return;
    (void)hipDeviceSynchronize();
    static bool first = true;
    FILE* f = std::fopen(path, first ? "w" : "a");
    first = false;
    if (f == nullptr) {
        std::perror(path);
        std::exit(3);
    }
    for (int c = 0; c < n_cells; ++c)
        std::fprintf(f, "%d %d %d %.9g %.9g %.9g %.9g %.9g\n", step, n_cells, c, cmx[c], cmy[c],
                     cmz[c], volume[c], pressure[c]);
    std::fclose(f);
    last_n = n_cells;
}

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
#define CELLSIM_HOOK_CELLS(step)                                                                \
    do {                                                                                        \
        cellsim_hooks::cells((step), No_of_C180s, d_CMx, d_CMy, d_CMz, d_volume, d_pressList);  \
        cellsim_hooks::maybe_stop(step);                                                        \
    } while (0)
