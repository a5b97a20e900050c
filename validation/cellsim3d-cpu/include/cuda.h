// The CUDA runtime names CellSim3D uses, mapped onto the HIP CPU runtime (ROCm/HIP-CPU), so that
// its sources compile with a host C++17 compiler and run on the CPU. Part of cellsim's
// validation harness; no CUDA or cuRAND code is used or needed.
#pragma once

#include <hip/hip_runtime.h>

#include <cstdio>
#include <cstdlib>

using cudaError_t = hipError_t;
using cudaError = hipError_t;
using cudaDeviceProp = hipDeviceProp_t;
using cudaMemcpyKind = hipMemcpyKind;

#define cudaSuccess hipSuccess
#define cudaMemcpyHostToDevice hipMemcpyHostToDevice
#define cudaMemcpyDeviceToHost hipMemcpyDeviceToHost
#define cudaMemcpyDeviceToDevice hipMemcpyDeviceToDevice
#define cudaMemcpyHostToHost hipMemcpyHostToHost
#define cudaMemcpyDefault hipMemcpyDefault

#define cudaMalloc hipMalloc
#define cudaFree hipFree
#define cudaMemcpy hipMemcpy
#define cudaMemset hipMemset
#define cudaMemGetInfo hipMemGetInfo
#define cudaGetLastError hipGetLastError
#define cudaPeekAtLastError hipPeekAtLastError
#define cudaGetErrorString hipGetErrorString
#define cudaSetDevice hipSetDevice
#define cudaGetDevice hipGetDevice
#define cudaGetDeviceCount hipGetDeviceCount
#define cudaGetDeviceProperties hipGetDeviceProperties
#define cudaDeviceSynchronize hipDeviceSynchronize
#define cudaThreadSynchronize hipDeviceSynchronize

// A device-side trap (inline PTX in the original) becomes an abort with a message.
#define CELLSIM_CPU_TRAP()                                                                    \
    do {                                                                                      \
        std::fprintf(stderr, "device trap at %s:%d\n", __FILE__, __LINE__);                   \
        std::abort();                                                                         \
    } while (0)

// nvcc makes the C math functions visible in every translation unit.
#include <cmath>
#include <math.h>
using std::isfinite;
using std::isinf;
using std::isnan;

// CUDA's global min and max for arithmetic arguments of one type.
template <class T>
inline T max(T a, T b) {
    return a < b ? b : a;
}
template <class T>
inline T min(T a, T b) {
    return b < a ? b : a;
}

// Every kernel launch, synchronously: HIP-CPU's launch, then a wait for the device. A GPU runs
// the kernels of one stream in order; on HIP-CPU's asynchronous runtime a kernel was seen to
// read forces the kernel launched before it had not yet written (one step in a few hundred:
// the dissipative kick with the previous step's dissipative force), so the CPU build waits for
// each kernel before launching the next. The launch is one statement, usable wherever the
// original statement stood.
#define CELLSIM_LAUNCH(...)                                                                    \
    do {                                                                                       \
        hipLaunchKernelGGL(__VA_ARGS__);                                                       \
        (void)hipDeviceSynchronize();                                                          \
    } while (0)
