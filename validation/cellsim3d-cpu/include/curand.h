// The host part of the curand-compatible layer: the generator handle CellSim3D uses to draw the
// per-node seeds (curandCreateGenerator, curandSetPseudoRandomGeneratorSeed, curandGenerate)
// backed by the C++ standard library's MT19937. Same names and calling conventions as cuRAND's
// documented host API; the numbers differ from cuRAND's MT19937 (its seeding differs).
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>

#include "curand_kernel.h"

enum curandStatus_t { CURAND_STATUS_SUCCESS = 0, CURAND_STATUS_NOT_INITIALIZED = 100 };
using curandStatus = curandStatus_t;

enum curandRngType_t {
    CURAND_RNG_PSEUDO_DEFAULT = 100,
    CURAND_RNG_PSEUDO_XORWOW = 101,
    CURAND_RNG_PSEUDO_MT19937 = 141,
};

struct cellsim_curand_generator {
    std::mt19937 engine;
};
using curandGenerator_t = cellsim_curand_generator*;

inline curandStatus_t curandCreateGenerator(curandGenerator_t* gen, curandRngType_t) {
    *gen = new cellsim_curand_generator{std::mt19937(5489u)};
    return CURAND_STATUS_SUCCESS;
}

inline curandStatus_t curandDestroyGenerator(curandGenerator_t gen) {
    delete gen;
    return CURAND_STATUS_SUCCESS;
}

inline curandStatus_t curandSetPseudoRandomGeneratorSeed(curandGenerator_t gen,
                                                        unsigned long long seed) {
    if (gen == nullptr) return CURAND_STATUS_NOT_INITIALIZED;
    std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
    gen->engine.seed(seq);
    return CURAND_STATUS_SUCCESS;
}

// n 32-bit words into `out` (device memory is host memory on the CPU runtime).
inline curandStatus_t curandGenerate(curandGenerator_t gen, unsigned int* out, std::size_t n) {
    if (gen == nullptr) return CURAND_STATUS_NOT_INITIALIZED;
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<unsigned int>(gen->engine());
    return CURAND_STATUS_SUCCESS;
}
