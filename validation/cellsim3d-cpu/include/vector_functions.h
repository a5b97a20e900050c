// make_float3 and friends come with the HIP CPU runtime's vector types.
#pragma once
#include "cuda.h"
