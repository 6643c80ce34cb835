// Denormal floats flushed to zero (FTZ) and read as zero (DAZ) on a render thread for as long as
// the guard lives, as Embree advises: an operation on a denormal costs a hundred cycles on x86,
// and nothing the renderer computes needs them. The margins of the float reject hold with
// them flushed (a flushed product only ever makes a ray look more nearly along the axis, which
// keeps it), and the double kernel never comes near double denormals. Restores the thread's
// mode on exit; a no-op where the CPU has no MXCSR.
#pragma once

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace de {

class FlushDenormals {
 public:
#if defined(__SSE__)
  FlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFlushToZero | kDenormalsAreZero); }
  ~FlushDenormals() { _mm_setcsr(saved_); }
#else
  FlushDenormals() = default;
#endif
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
#if defined(__SSE__)
  static constexpr unsigned kFlushToZero = 0x8000, kDenormalsAreZero = 0x0040;  // MXCSR bits 15 and 6
  unsigned saved_;
#endif
};

}  // namespace de
