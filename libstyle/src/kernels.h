// Fused CPU kernels for the recurrent models: a whole LSTM layer over a sequence (forward and
// back-propagation through time) and a dense layer, on raw row-major float buffers.
//
// Layout: sequences are batch-first, row (b * T + t) of a (B*T) x K buffer holds step t of
// sequence b. Gates follow torch's order (input, forget, cell, output). The products run on
// Eigen's GEMM rather than the reference BLAS that Debian's libtorch links to (about 7x faster
// on this machine, see docs/bench-models.md). No torch here: this file compiles in seconds.
#pragma once

#include <cstdint>

namespace style::kernels {

struct LstmDims {
  std::int64_t batch = 0;     // B
  std::int64_t steps = 0;     // T
  std::int64_t seq_in = 0;    // I: per-step input features (0 = none)
  std::int64_t fixed_in = 0;  // S: features fed identically at every step (0 = none)
  std::int64_t hidden = 0;    // H
};

// Forward over the whole sequence from zero initial state.
// x: B*T x I (may be null when I = 0); z: B x S (null when S = 0); w_x: 4H x I; w_s: 4H x S;
// w_h: 4H x H; bias: 4H. Writes h: B*T x H, c: B*T x H (cell states) and gates: B*T x 4H
// (activated gate values, kept for the backward pass).
void LstmForward(const LstmDims& d, const float* x, const float* z, const float* w_x,
                 const float* w_s, const float* w_h, const float* bias, float* h, float* c,
                 float* gates);

// Back-propagation through time given dh (B*T x H, the gradient of the h sequence).
// Outputs are overwritten (not accumulated); pointers for absent inputs may be null.
void LstmBackward(const LstmDims& d, const float* x, const float* z, const float* w_x,
                  const float* w_s, const float* w_h, const float* h, const float* c,
                  const float* gates, const float* dh, float* dx, float* dz, float* dw_x,
                  float* dw_s, float* dw_h, float* dbias);

// y = x w^T + b for x: N x K, w: M x K, b: M (null = none), y: N x M.
void LinearForward(std::int64_t n, std::int64_t k, std::int64_t m, const float* x, const float* w,
                   const float* b, float* y);
// dx = dy w, dw = dy^T x, db = column sums of dy (any output may be null to skip it).
void LinearBackward(std::int64_t n, std::int64_t k, std::int64_t m, const float* x, const float* w,
                    const float* dy, float* dx, float* dw, float* db);

}  // namespace style::kernels
