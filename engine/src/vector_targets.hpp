#pragma once
// The vector paths' compile targets (docs/engine.md, "Vector paths"), in one place: a loop body
// is compiled once per path by SPINSHEAR_FOR_EACH_VECTOR_PATH(DEFINE), which expands
// DEFINE(suffix, target) for baseline (x86-64-v2: the build's own flags), avx2 (x86-64-v3) and
// avx512 (x86-64-v4, 512-bit vectors). The engine is built with -ffp-contract=off, so no path
// fuses a multiply and an add: every path rounds every operation as the baseline does.
#if defined(__x86_64__)
#define SPINSHEAR_FOR_EACH_VECTOR_PATH(DEFINE)                 \
  DEFINE(baseline, )                                           \
  DEFINE(avx2, [[gnu::target("arch=x86-64-v3,tune=skylake")]]) \
  DEFINE(avx512, [[gnu::target("arch=x86-64-v4,tune=skylake-avx512,prefer-vector-width=512")]])
#else
#define SPINSHEAR_FOR_EACH_VECTOR_PATH(DEFINE) DEFINE(baseline, )
#endif
