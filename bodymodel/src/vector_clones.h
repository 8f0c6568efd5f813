#pragma once
// HUMANFIT_VECTOR_CLONES before a function compiles it three times, for x86-64-v4
// (AVX-512), x86-64-v3 (AVX2 + FMA) and baseline x86-64, and picks the best the CPU has
// when the library loads (flatten inlines every call in it, so templates called from
// the function get the same instruction set): the hot loops of the forward pass get wide SIMD while the binary
// stays portable. Results are deterministic for a given CPU (the clones may contract
// multiply-adds differently, a rounding-level difference). GCC only: clang refuses
// target_clones with flatten, and its builds (fuzz/, scripts/fuzz.sh) get the baseline.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define HUMANFIT_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"), flatten))
#else
#define HUMANFIT_VECTOR_CLONES
#endif
