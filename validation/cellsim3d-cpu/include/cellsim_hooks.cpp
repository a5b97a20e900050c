// The probes of cellsim_hooks.h: read-only copies of CellSim3D's arrays into files. Compiled by
// build.sh as a unit of its own, so that changing what they write recompiles this file only.
#include <hip/hip_runtime.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cellsim_hooks.h"

namespace cellsim_hooks {
namespace {

bool wants_step(int step) {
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

FILE* open_once(const char* path, bool& first, const char* create, const char* append) {
    FILE* f = std::fopen(path, first ? create : append);
    first = false;
    if (f == nullptr) {
        std::perror(path);
        std::exit(3);
    }
    return f;
}

}  // namespace

void maybe_stop(int step) {
    const char* stop = std::getenv("CELLSIM3D_STOP_AFTER");
    if (stop && std::atoi(stop) == step) {
        std::fflush(nullptr);
        std::_Exit(0);
    }
}

void nodes(int step, int n_cells, const Arrays& a) {
    const char* path = std::getenv("CELLSIM3D_DUMP");
    if (path == nullptr || !wants_step(step)) return;
    (void)hipDeviceSynchronize();
    static bool first = true;
    FILE* f = open_once(path, first, "wb", "ab");
    const std::int32_t head[3] = {0x43533344, step, n_cells};
    std::fwrite(head, sizeof head, 1, f);
    const float* const arr[18] = {a.x,   a.y,   a.z,   a.vx,  a.vy,  a.vz,  a.fcx, a.fcy, a.fcz,
                                  a.fdx, a.fdy, a.fdz, a.fex, a.fey, a.fez, a.ffx, a.ffy, a.ffz};
    float buf[18];
    for (int c = 0; c < n_cells; ++c)
        for (int i = 0; i < 180; ++i) {
            const std::size_t k = static_cast<std::size_t>(c) * 192 + i;
            for (int q = 0; q < 18; ++q) buf[q] = arr[q][k];
            std::fwrite(buf, sizeof(float), 18, f);
        }
    for (int c = 0; c < n_cells; ++c) {
        const float cell[5] = {a.cmx[c], a.cmy[c], a.cmz[c], a.volume[c], a.pressure[c]};
        std::fwrite(cell, sizeof cell, 1, f);
    }
    std::fclose(f);
}

void cells(int step, int n_cells, const float* cmx, const float* cmy, const float* cmz,
           const float* volume, const float* pressure, const int* cell_index, int divisions,
           const int* mothers) {
    const char* path = std::getenv("CELLSIM3D_CELLS");
    if (path == nullptr) return;
    const char* every_s = std::getenv("CELLSIM3D_CELLS_EVERY");
    const int every = every_s ? std::atoi(every_s) : 1;
    const bool regular = every > 0 && step % every == 0;
    if (!regular && divisions <= 0) return;
    (void)hipDeviceSynchronize();
    static bool first = true;
    FILE* f = open_once(path, first, "w", "a");
    auto line = [&](char kind, int c) {
        std::fprintf(f, "%d %d %c %d %.9g %.9g %.9g %.9g %.9g\n", step, n_cells, kind,
                     cell_index[c], cmx[c], cmy[c], cmz[c], volume[c], pressure[c]);
    };
    if (divisions > 0) {
        for (int k = 0; k < divisions; ++k) line('d', mothers[k]);
        for (int c = n_cells - divisions; c < n_cells; ++c) line('b', c);
    }
    if (regular)
        for (int c = 0; c < n_cells; ++c) line('c', c);
    std::fclose(f);
}

}  // namespace cellsim_hooks
