#pragma once
// The hot loops of inference on raw float arrays: the fused per-query attention head and Sinkhorn's two
// matrix-vector products. They are built for AVX-512, AVX2+FMA and baseline x86-64 and picked at run time
// (GCC function multi-versioning), so the rest of the code keeps the project's default flags and Eigen ABI.
namespace sp::kernels {

// One attention head (paper Eq. 7, per-head scaling as in SuperGlue) for n queries over m keys, head
// width d. q: column i at q + i * q_stride (d contiguous values); kt, vt: the head's d channels, channel c
// at kt + c * m (all m nodes contiguous); out: column i at out + i * out_stride. scratch: m floats.
// d <= kMaxHeadWidth.
inline constexpr int kMaxHeadWidth = 64;
void attention_head(const float* q, int q_stride, const float* kt, const float* vt, int d, int n, int m,
                    float scale, float* out, int out_stride, float* scratch);

// y = K x for a column-major rows x cols K (y: rows values).
void matvec(const float* K, int rows, int cols, const float* x, float* y);
// y = K^T x for a column-major rows x cols K (y: cols values).
void matvec_transposed(const float* K, int rows, int cols, const float* x, float* y);
// Y = W X + b for a column-major rows x cols W, X (cols x n) and Y (rows x n): the shared linear layers.
// Four nodes share each pass over W's columns. rows <= kLinearMaxRows.
inline constexpr int kLinearMaxRows = 1024;
void linear(const float* W, int rows, int cols, const float* b, const float* X, int n, float* Y);
// The PointNet pillar encoder's linear layer, ReLU and max in one pass (paper Eq. 4 with the pillars' points
// as PointPillars' PointNet): out[:, i] = max(0, max over the non-zero points p of pillar i of W p + b), for
// n pillars of z points of cols features each (pillar i's points contiguous from X + i * z * cols). A
// column-major rows x cols W; out: rows x n. Zero padding is skipped, never encoded. rows <= kLinearMaxRows.
void pillar_max(const float* W, int rows, int cols, const float* b, const float* X, int z, int n, float* out);
// x = exp(x), n values; accurate to a few float ulp for x in [-87, 88], clamped beyond.
void exp_inplace(float* x, int n);

}  // namespace sp::kernels
