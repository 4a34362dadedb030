#include "matcher/kernels.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>

// Each kernel body is an always-inlined function, instantiated three times: inside an AVX-512, an
// AVX2+FMA and a baseline function; the CPU's features pick one at run time. (GCC's target_clones("arch=haswell")
// would dispatch on the CPU model, i.e. never on AMD.)
#if defined(__x86_64__) && defined(__GNUC__)
#define SP_AVX2 __attribute__((target("avx2,fma")))
#define SP_AVX512 __attribute__((target("avx512f,avx512vl,avx2,fma")))
#define SP_HAVE_DISPATCH 1
#else
#define SP_AVX2
#define SP_AVX512
#define SP_HAVE_DISPATCH 0
#endif
#define SP_BODY __attribute__((always_inline)) inline

namespace sp::kernels {

namespace {

// Cephes-style expf: 2^k * p(r) with r = x - k ln 2, branch free so that `omp simd` loops vectorise.
// Always inlined, so that every clone of the callers vectorises it with its own instruction set.
__attribute__((always_inline)) inline float fast_exp(float x) {
  constexpr float kLog2e = 1.44269504088896341f, kLn2Hi = 0.693359375f, kLn2Lo = -2.12194440e-4f;
  constexpr float kMin = -87.3f, kMax = 88.3f;
  constexpr float kRound = 12582912.f;  // 1.5 * 2^23: adding and subtracting it rounds to the nearest integer
  x = x < kMin ? kMin : x;
  x = x > kMax ? kMax : x;
  const float fk = (x * kLog2e + kRound) - kRound;
  const float r = x - fk * kLn2Hi - fk * kLn2Lo;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  p = p * r * r + r + 1.0f;
  return p * std::bit_cast<float>((std::int32_t(fk) + 127) << 23);
}

SP_BODY void exp_body(float* x, int n) {
#pragma omp simd
  for (int i = 0; i < n; ++i) x[i] = fast_exp(x[i]);
}

// 2^x for x in [-126, 126] (clamped below, not above: callers bound x): 2^k * p(f), f = x - round(x) in
// [-0.5, 0.5], p a degree-5 minimax polynomial of 2^f (relative error 1.9e-7 in float, about 2 ulp). The
// rounding's magic number leaves k + 127 in the float's low bits, which the shift moves into the exponent.
__attribute__((always_inline)) inline float fast_exp2(float x) {
  constexpr float kRound = 12582912.f + 127.f;  // 1.5 * 2^23: rounds to an integer; 127: the exponent's bias
  x = x < -126.f ? -126.f : x;
  const float t = x + kRound;
  const float f = x - (t - kRound);
  float p = 1.326473313383758e-3f;
  p = p * f + 9.671513922512531e-3f;
  p = p * f + 5.550733581185341e-2f;
  p = p * f + 2.402224242687225e-1f;
  p = p * f + 6.931470036506653e-1f;
  p = p * f + 1.f;
  return p * std::bit_cast<float>(std::bit_cast<std::int32_t>(t) << 23);
}

// A bound of the base-2 logits below which the softmax needs no maximum: with |logit| <= 60 the
// exponentials lie in 2^-60 ... 2^60 and their sums over any m < 2^60 stay normal floats, as precise as
// after subtracting the maximum.
constexpr float kNoMaxBound = 60.f;

// Passes over the keys a query: logits and their maximum, exp and sum, then one weighted sum a channel.
// The logits are in base 2 (q scaled by scale * log2 e), so that the exponentials are fast_exp2. Where
// |q_i| * max_j |k_j| (Cauchy-Schwarz) bounds every logit by kNoMaxBound, the fused width-4 path skips the
// maximum's pass: the logits, exponentials and value sums are then one pass.
// D > 0 fixes the head width at compile time (the inner channel loops unroll); D == 0 reads it from d.
template <int D>
SP_BODY void attention_body(const float* q, int q_stride, const float* kt, const float* vt, int d, int n, int m,
                            float scale, float* out, int out_stride, float* s) {
  constexpr float kLog2e = 1.44269504088896341f;
  const int w = D > 0 ? D : d;
  float key_norm2 = 0.f;  // max_j |k_j|^2, for the bound of the fused width-4 pass
  if constexpr (D == 4)
    for (int j = 0; j < m; ++j) {
      float k2 = 0.f;
      for (int c = 0; c < w; ++c) k2 += kt[std::ptrdiff_t(c) * m + j] * kt[std::ptrdiff_t(c) * m + j];
      key_norm2 = k2 > key_norm2 ? k2 : key_norm2;
    }
  for (int i = 0; i < n; ++i) {
    const float* qi = q + std::ptrdiff_t(i) * q_stride;
    float qs[kMaxHeadWidth];  // the loader refuses wider heads (ModelDims::from_metadata)
    float q_norm2 = 0.f;
    for (int c = 0; c < w; ++c) {
      qs[c] = qi[c] * scale * kLog2e;
      q_norm2 += qs[c] * qs[c];
    }
    float* o = out + std::ptrdiff_t(i) * out_stride;
    if constexpr (D == 4) {
      // exp, its sum and the four value sums in one pass (the common head width D' / h = 32 / 8)
      const float *k0 = kt, *k1 = kt + m, *k2 = kt + 2 * std::ptrdiff_t(m), *k3 = kt + 3 * std::ptrdiff_t(m);
      const float *v0 = vt, *v1 = vt + m, *v2 = vt + 2 * std::ptrdiff_t(m), *v3 = vt + 3 * std::ptrdiff_t(m);
      float sum = 0.f, a0 = 0.f, a1 = 0.f, a2 = 0.f, a3 = 0.f;
      if (q_norm2 * key_norm2 <= kNoMaxBound * kNoMaxBound) {
#pragma omp simd reduction(+ : sum, a0, a1, a2, a3)
        for (int j = 0; j < m; ++j) {
          const float e = fast_exp2(qs[0] * k0[j] + qs[1] * k1[j] + qs[2] * k2[j] + qs[3] * k3[j]);
          sum += e;
          a0 += e * v0[j];
          a1 += e * v1[j];
          a2 += e * v2[j];
          a3 += e * v3[j];
        }
      } else {
        float mx = -3.4e38f;
#pragma omp simd reduction(max : mx)
        for (int j = 0; j < m; ++j) {
          const float acc = qs[0] * k0[j] + qs[1] * k1[j] + qs[2] * k2[j] + qs[3] * k3[j];
          s[j] = acc;
          mx = acc > mx ? acc : mx;
        }
#pragma omp simd reduction(+ : sum, a0, a1, a2, a3)
        for (int j = 0; j < m; ++j) {
          const float e = fast_exp2(s[j] - mx);
          sum += e;
          a0 += e * v0[j];
          a1 += e * v1[j];
          a2 += e * v2[j];
          a3 += e * v3[j];
        }
      }
      const float inv = 1.f / sum;
      o[0] = a0 * inv, o[1] = a1 * inv, o[2] = a2 * inv, o[3] = a3 * inv;
    } else {
      // The logits are stored either way here, so their maximum costs next to nothing: always subtracted.
      float mx = -3.4e38f;
#pragma omp simd reduction(max : mx)
      for (int j = 0; j < m; ++j) {
        float acc = 0.f;
        for (int c = 0; c < w; ++c) acc += qs[c] * kt[std::ptrdiff_t(c) * m + j];
        s[j] = acc;
        mx = acc > mx ? acc : mx;
      }
      float sum = 0.f;
#pragma omp simd reduction(+ : sum)
      for (int j = 0; j < m; ++j) {
        const float e = fast_exp2(s[j] - mx);
        s[j] = e;
        sum += e;
      }
      const float inv = 1.f / sum;
      for (int c = 0; c < w; ++c) {
        const float* v = vt + std::ptrdiff_t(c) * m;
        float acc = 0.f;
#pragma omp simd reduction(+ : acc)
        for (int j = 0; j < m; ++j) acc += s[j] * v[j];
        o[c] = acc * inv;
      }
    }
  }
}

SP_BODY void linear_body(const float* W, int rows, int cols, const float* b, const float* X, int n, float* Y) {
  constexpr int kBlock = 4;
  alignas(64) float acc[kBlock][kLinearMaxRows];
  for (int i0 = 0; i0 < n; i0 += kBlock) {
    const int nb = std::min(kBlock, n - i0);
    for (int t = 0; t < kBlock; ++t)
#pragma omp simd
      for (int r = 0; r < rows; ++r) acc[t][r] = b[r];
    const float* x[kBlock];
    for (int t = 0; t < kBlock; ++t) x[t] = X + std::ptrdiff_t(i0 + std::min(t, nb - 1)) * cols;
    for (int k = 0; k < cols; ++k) {
      const float* w = W + std::ptrdiff_t(k) * rows;
      const float x0 = x[0][k], x1 = x[1][k], x2 = x[2][k], x3 = x[3][k];
#pragma omp simd
      for (int r = 0; r < rows; ++r) {
        const float wr = w[r];
        acc[0][r] += wr * x0;
        acc[1][r] += wr * x1;
        acc[2][r] += wr * x2;
        acc[3][r] += wr * x3;
      }
    }
    for (int t = 0; t < nb; ++t) {
      float* y = Y + std::ptrdiff_t(i0 + t) * rows;
#pragma omp simd
      for (int r = 0; r < rows; ++r) y[r] = acc[t][r];
    }
  }
}

// R > 0 fixes the rows at compile time (the accumulators stay in registers); R == 0 reads them from rows.
template <int R>
SP_BODY void pillar_max_body(const float* W, int rows_, int cols, const float* b, const float* X, int z, int n,
                             float* out) {
  const int rows = R > 0 ? R : rows_;
  alignas(64) float acc[R > 0 ? R : kLinearMaxRows];
  for (int i = 0; i < n; ++i) {
    float* o = out + std::ptrdiff_t(i) * rows;
    for (int r = 0; r < rows; ++r) o[r] = 0.f;
    for (int k = 0; k < z; ++k) {
      const float* x = X + (std::ptrdiff_t(i) * z + k) * cols;
      bool any = false;
      for (int c = 0; c < cols; ++c) any = any || x[c] != 0.f;
      if (!any) continue;
#pragma omp simd
      for (int r = 0; r < rows; ++r) acc[r] = b[r];
      for (int c = 0; c < cols; ++c) {
        const float* w = W + std::ptrdiff_t(c) * rows;
        const float xc = x[c];
#pragma omp simd
        for (int r = 0; r < rows; ++r) acc[r] += w[r] * xc;
      }
#pragma omp simd
      for (int r = 0; r < rows; ++r) o[r] = acc[r] > o[r] ? acc[r] : o[r];
    }
  }
}

SP_BODY void matvec_body(const float* K, int rows, int cols, const float* x, float* y) {
  for (int r = 0; r < rows; ++r) y[r] = 0.f;
  for (int c = 0; c < cols; ++c) {
    const float xc = x[c];
    const float* col = K + std::ptrdiff_t(c) * rows;
#pragma omp simd
    for (int r = 0; r < rows; ++r) y[r] += col[r] * xc;
  }
}

SP_BODY void matvec_transposed_body(const float* K, int rows, int cols, const float* x, float* y) {
  for (int c = 0; c < cols; ++c) {
    const float* col = K + std::ptrdiff_t(c) * rows;
    float acc = 0.f;
#pragma omp simd reduction(+ : acc)
    for (int r = 0; r < rows; ++r) acc += col[r] * x[r];
    y[c] = acc;
  }
}

bool avx512() {
#if SP_HAVE_DISPATCH
  static const bool supported = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
  return supported;
#else
  return false;
#endif
}

bool avx2_fma() {
#if SP_HAVE_DISPATCH
  static const bool supported = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return supported;
#else
  return false;
#endif
}

SP_AVX2 void exp_avx2(float* x, int n) { exp_body(x, n); }
void exp_base(float* x, int n) { exp_body(x, n); }
SP_AVX512 void exp_avx512(float* x, int n) { exp_body(x, n); }
SP_AVX2 void attention_avx2(const float* q, int qs, const float* kt, const float* vt, int d, int n, int m, float scale,
                            float* out, int os, float* s) {
  if (d == 4) attention_body<4>(q, qs, kt, vt, d, n, m, scale, out, os, s);
  else if (d == 8) attention_body<8>(q, qs, kt, vt, d, n, m, scale, out, os, s);
  else attention_body<0>(q, qs, kt, vt, d, n, m, scale, out, os, s);
}
SP_AVX512 void attention_avx512(const float* q, int qs, const float* kt, const float* vt, int d, int n, int m,
                                float scale, float* out, int os, float* s) {
  if (d == 4) attention_body<4>(q, qs, kt, vt, d, n, m, scale, out, os, s);
  else if (d == 8) attention_body<8>(q, qs, kt, vt, d, n, m, scale, out, os, s);
  else attention_body<0>(q, qs, kt, vt, d, n, m, scale, out, os, s);
}
void attention_base(const float* q, int qs, const float* kt, const float* vt, int d, int n, int m, float scale,
                    float* out, int os, float* s) {
  attention_body<0>(q, qs, kt, vt, d, n, m, scale, out, os, s);
}
SP_AVX2 void matvec_avx2(const float* K, int r, int c, const float* x, float* y) { matvec_body(K, r, c, x, y); }
void matvec_base(const float* K, int r, int c, const float* x, float* y) { matvec_body(K, r, c, x, y); }
SP_AVX512 void matvec_avx512(const float* K, int r, int c, const float* x, float* y) { matvec_body(K, r, c, x, y); }
SP_AVX512 void matvec_t_avx512(const float* K, int r, int c, const float* x, float* y) {
  matvec_transposed_body(K, r, c, x, y);
}
SP_AVX2 void matvec_t_avx2(const float* K, int r, int c, const float* x, float* y) {
  matvec_transposed_body(K, r, c, x, y);
}
void matvec_t_base(const float* K, int r, int c, const float* x, float* y) { matvec_transposed_body(K, r, c, x, y); }

SP_AVX512 void linear_avx512(const float* W, int r, int c, const float* b, const float* X, int n, float* Y) {
  linear_body(W, r, c, b, X, n, Y);
}
SP_AVX2 void linear_avx2(const float* W, int r, int c, const float* b, const float* X, int n, float* Y) {
  linear_body(W, r, c, b, X, n, Y);
}
void linear_base(const float* W, int r, int c, const float* b, const float* X, int n, float* Y) {
  linear_body(W, r, c, b, X, n, Y);
}

SP_AVX512 void pillar_max_avx512(const float* W, int r, int c, const float* b, const float* X, int z, int n, float* o) {
  if (r == 32) pillar_max_body<32>(W, r, c, b, X, z, n, o);  // the shipped feature width
  else pillar_max_body<0>(W, r, c, b, X, z, n, o);
}
SP_AVX2 void pillar_max_avx2(const float* W, int r, int c, const float* b, const float* X, int z, int n, float* o) {
  if (r == 32) pillar_max_body<32>(W, r, c, b, X, z, n, o);
  else pillar_max_body<0>(W, r, c, b, X, z, n, o);
}
void pillar_max_base(const float* W, int r, int c, const float* b, const float* X, int z, int n, float* o) {
  pillar_max_body<0>(W, r, c, b, X, z, n, o);
}

}  // namespace

void pillar_max(const float* W, int rows, int cols, const float* b, const float* X, int z, int n, float* out) {
  if (avx512()) pillar_max_avx512(W, rows, cols, b, X, z, n, out);
  else if (avx2_fma()) pillar_max_avx2(W, rows, cols, b, X, z, n, out);
  else pillar_max_base(W, rows, cols, b, X, z, n, out);
}

void linear(const float* W, int rows, int cols, const float* b, const float* X, int n, float* Y) {
  if (avx512()) linear_avx512(W, rows, cols, b, X, n, Y);
  else if (avx2_fma()) linear_avx2(W, rows, cols, b, X, n, Y);
  else linear_base(W, rows, cols, b, X, n, Y);
}

void exp_inplace(float* x, int n) { avx512() ? exp_avx512(x, n) : avx2_fma() ? exp_avx2(x, n) : exp_base(x, n); }
void attention_head(const float* q, int q_stride, const float* kt, const float* vt, int d, int n, int m,
                    float scale, float* out, int out_stride, float* scratch) {
  if (avx512()) attention_avx512(q, q_stride, kt, vt, d, n, m, scale, out, out_stride, scratch);
  else if (avx2_fma()) attention_avx2(q, q_stride, kt, vt, d, n, m, scale, out, out_stride, scratch);
  else attention_base(q, q_stride, kt, vt, d, n, m, scale, out, out_stride, scratch);
}
void matvec(const float* K, int rows, int cols, const float* x, float* y) {
  avx512() ? matvec_avx512(K, rows, cols, x, y) : avx2_fma() ? matvec_avx2(K, rows, cols, x, y) : matvec_base(K, rows, cols, x, y);
}
void matvec_transposed(const float* K, int rows, int cols, const float* x, float* y) {
  avx512() ? matvec_t_avx512(K, rows, cols, x, y)
  : avx2_fma() ? matvec_t_avx2(K, rows, cols, x, y) : matvec_t_base(K, rows, cols, x, y);
}

}  // namespace sp::kernels
