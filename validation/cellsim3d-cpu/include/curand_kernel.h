// A curand-compatible random layer for running CellSim3D on a CPU: the names and calling
// conventions of cuRAND's documented device API that CellSim3D uses (curandState, curand_init,
// curand, curand_uniform, curand_normal), implemented from the public description of the
// XORWOW generator (G. Marsaglia, "Xorshift RNGs", J. Stat. Softw. 8(14), 2003: a 160-bit
// xorshift combined with a Weyl sequence of increment 362437).
//
// It is cellsim's own code and does NOT reproduce cuRAND's streams bit for bit:
// - curand_init fills the five xorshift words and the Weyl counter from the 64-bit seed and the
//   subsequence number through SplitMix64 (cuRAND uses its own scrambling), and a subsequence is
//   a separately seeded stream, not a jump of 2^67 draws along one sequence as in cuRAND;
// - the offset argument advances the stream by that many 32-bit draws, as in cuRAND;
// - curand_uniform maps a 32-bit word u to (u + 0.5) * 2^-32 in single precision, a float in
//   (0, 1] as cuRAND documents; curand_normal is the Box–Muller transform of two such numbers
//   and returns the second of each pair on the next call, as cuRAND documents.
// The statistics (moments, independence of streams) are tested by tests/run.sh.
#pragma once

#include <cmath>
#include <cstdint>

#ifndef __host__
#define __host__
#endif
#ifndef __device__
#define __device__
#endif

struct curandStateXORWOW {
    std::uint32_t d;      // Weyl counter
    std::uint32_t v[5];   // xorshift words x, y, z, w, v (never all zero)
    int boxmuller_flag;   // 1 when boxmuller_extra holds an unused normal number
    float boxmuller_extra;
};
using curandState_t = curandStateXORWOW;
using curandState = curandStateXORWOW;

namespace cellsim_curand {

inline std::uint64_t splitmix64(std::uint64_t& s) {
    s += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

}  // namespace cellsim_curand

// One 32-bit draw: Marsaglia's xorwow step (shifts 2, 1, 4) plus the Weyl sequence.
__host__ __device__ inline unsigned int curand(curandStateXORWOW* s) {
    std::uint32_t t = s->v[0] ^ (s->v[0] >> 2);
    s->v[0] = s->v[1];
    s->v[1] = s->v[2];
    s->v[2] = s->v[3];
    s->v[3] = s->v[4];
    s->v[4] = (s->v[4] ^ (s->v[4] << 4)) ^ (t ^ (t << 1));
    s->d += 362437u;
    return s->v[4] + s->d;
}

__host__ __device__ inline void curand_init(unsigned long long seed,
                                            unsigned long long subsequence,
                                            unsigned long long offset,
                                            curandStateXORWOW* s) {
    std::uint64_t m = seed ^ (0xD1B54A32D192ED03ull * (subsequence + 1));
    std::uint64_t a = cellsim_curand::splitmix64(m);
    std::uint64_t b = cellsim_curand::splitmix64(m);
    std::uint64_t c = cellsim_curand::splitmix64(m);
    s->v[0] = static_cast<std::uint32_t>(a);
    s->v[1] = static_cast<std::uint32_t>(a >> 32);
    s->v[2] = static_cast<std::uint32_t>(b);
    s->v[3] = static_cast<std::uint32_t>(b >> 32);
    s->v[4] = static_cast<std::uint32_t>(c);
    s->d = static_cast<std::uint32_t>(c >> 32);
    if ((s->v[0] | s->v[1] | s->v[2] | s->v[3] | s->v[4]) == 0) s->v[0] = 0x6C078965u;
    s->boxmuller_flag = 0;
    s->boxmuller_extra = 0.0f;
    for (unsigned long long k = 0; k < offset; ++k) (void)curand(s);
}

// A float in (0, 1]: (u + 0.5) 2^-32, rounded to single precision.
__host__ __device__ inline float curand_uniform(curandStateXORWOW* s) {
    const float inv = 2.3283064365386963e-10f;  // 2^-32
    return static_cast<float>(curand(s)) * inv + inv * 0.5f;
}

// A standard normal float: Box–Muller on two uniforms, the second kept for the next call.
__host__ __device__ inline float curand_normal(curandStateXORWOW* s) {
    if (s->boxmuller_flag) {
        s->boxmuller_flag = 0;
        return s->boxmuller_extra;
    }
    const float u1 = curand_uniform(s);
    const float u2 = curand_uniform(s);
    const float r = std::sqrt(-2.0f * std::log(u1));
    const float phi = 6.2831853071795864f * u2;
    s->boxmuller_extra = r * std::cos(phi);
    s->boxmuller_flag = 1;
    return r * std::sin(phi);
}
