// Fused LSTM and dense kernels on Eigen (see kernels.h for the layout).
#include "kernels.h"

#include <Eigen/Core>

namespace style::kernels {
namespace {

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatMap = Eigen::Map<RowMat>;
using CMatMap = Eigen::Map<const RowMat>;
// Step t of every sequence: B rows, T * K apart.
using StepMap = Eigen::Map<RowMat, 0, Eigen::OuterStride<>>;
using CStepMap = Eigen::Map<const RowMat, 0, Eigen::OuterStride<>>;
using Vec = Eigen::Map<Eigen::ArrayXf>;
using CVec = Eigen::Map<const Eigen::ArrayXf>;

// Vectorized logistic through tanh (Eigen vectorizes tanh for float).
template <typename A>
auto Sigmoid(const A& a) {
  return (a * 0.5f).tanh() * 0.5f + 0.5f;
}

}  // namespace

void LstmForward(const LstmDims& d, const float* x, const float* z, const float* w_x,
                 const float* w_s, const float* w_h, const float* bias, float* h, float* c,
                 float* gates) {
  const std::int64_t B = d.batch, T = d.steps, I = d.seq_in, S = d.fixed_in, H = d.hidden;
  const std::int64_t G = 4 * H;
  MatMap all(gates, B * T, G);
  if (I > 0) {
    all.noalias() = CMatMap(x, B * T, I) * CMatMap(w_x, G, I).transpose();
  } else {
    all.setZero();
  }
  // The fixed input and the bias are the same at every step: project them once.
  RowMat fixed(B, G);
  fixed.rowwise() = CMatMap(bias, 1, G).row(0);
  if (S > 0) fixed.noalias() += CMatMap(z, B, S) * CMatMap(w_s, G, S).transpose();
  const CMatMap wh(w_h, G, H);
  for (std::int64_t t = 0; t < T; ++t) {
    StepMap gt(gates + t * G, B, G, Eigen::OuterStride<>(T * G));
    gt += fixed;
    if (t > 0) {
      gt.noalias() += CStepMap(h + (t - 1) * H, B, H, Eigen::OuterStride<>(T * H)) * wh.transpose();
    }
    for (std::int64_t b = 0; b < B; ++b) {
      float* g = gates + (b * T + t) * G;
      Vec gi(g, H), gf(g + H, H), gg(g + 2 * H, H), go(g + 3 * H, H);
      gi = Sigmoid(gi);
      gf = Sigmoid(gf);
      gg = gg.tanh();
      go = Sigmoid(go);
      Vec ct(c + (b * T + t) * H, H);
      if (t > 0) {
        ct = gf * CVec(c + (b * T + t - 1) * H, H) + gi * gg;
      } else {
        ct = gi * gg;
      }
      Vec(h + (b * T + t) * H, H) = go * ct.tanh();
    }
  }
}

void LstmBackward(const LstmDims& d, const float* x, const float* z, const float* w_x,
                  const float* w_s, const float* w_h, const float* h, const float* c,
                  const float* gates, const float* dh, float* dx, float* dz, float* dw_x,
                  float* dw_s, float* dw_h, float* dbias) {
  const std::int64_t B = d.batch, T = d.steps, I = d.seq_in, S = d.fixed_in, H = d.hidden;
  const std::int64_t G = 4 * H;
  RowMat dg(B * T, G);  // gradient of the gate pre-activations
  RowMat dh_next = RowMat::Zero(B, H);
  RowMat dc_next = RowMat::Zero(B, H);
  Eigen::ArrayXf dht(H), tc(H), dct(H);
  const CMatMap wh(w_h, G, H);
  for (std::int64_t t = T - 1; t >= 0; --t) {
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t row = b * T + t;
      const float* g = gates + row * G;
      const CVec gi(g, H), gf(g + H, H), gg(g + 2 * H, H), go(g + 3 * H, H);
      const CVec ct(c + row * H, H);
      Vec dcn(dc_next.data() + b * H, H);
      dht = CVec(dh + row * H, H) + CVec(dh_next.data() + b * H, H);
      tc = ct.tanh();
      dct = dcn + dht * go * (1.0f - tc * tc);
      float* o = dg.data() + row * G;
      Vec(o, H) = dct * gg * gi * (1.0f - gi);
      if (t > 0) {
        Vec(o + H, H) = dct * CVec(c + (row - 1) * H, H) * gf * (1.0f - gf);
      } else {
        Vec(o + H, H).setZero();
      }
      Vec(o + 2 * H, H) = dct * gi * (1.0f - gg * gg);
      Vec(o + 3 * H, H) = dht * tc * go * (1.0f - go);
      dcn = dct * gf;
    }
    if (t > 0) {
      dh_next.noalias() = CStepMap(dg.data() + t * G, B, G, Eigen::OuterStride<>(T * G)) * wh;
    }
  }
  if (dw_h) {
    RowMat prev(B * T, H);  // h shifted one step: row (b, t) holds h(b, t - 1), zero at t = 0
    for (std::int64_t b = 0; b < B; ++b) {
      prev.row(b * T).setZero();
      if (T > 1) prev.block(b * T + 1, 0, T - 1, H) = CMatMap(h + b * T * H, T - 1, H);
    }
    MatMap(dw_h, G, H).noalias() = dg.transpose() * prev;
  }
  if (I > 0) {
    if (dw_x) MatMap(dw_x, G, I).noalias() = dg.transpose() * CMatMap(x, B * T, I);
    if (dx) MatMap(dx, B * T, I).noalias() = dg * CMatMap(w_x, G, I);
  }
  if (S > 0 && (dw_s || dz)) {
    RowMat sum(B, G);
    for (std::int64_t b = 0; b < B; ++b) sum.row(b) = dg.middleRows(b * T, T).colwise().sum();
    if (dw_s) MatMap(dw_s, G, S).noalias() = sum.transpose() * CMatMap(z, B, S);
    if (dz) MatMap(dz, B, S).noalias() = sum * CMatMap(w_s, G, S);
  }
  if (dbias) MatMap(dbias, 1, G) = dg.colwise().sum();
}

void LinearForward(std::int64_t n, std::int64_t k, std::int64_t m, const float* x, const float* w,
                   const float* b, float* y) {
  MatMap out(y, n, m);
  out.noalias() = CMatMap(x, n, k) * CMatMap(w, m, k).transpose();
  if (b) out.rowwise() += CMatMap(b, 1, m).row(0);
}

void LinearBackward(std::int64_t n, std::int64_t k, std::int64_t m, const float* x, const float* w,
                    const float* dy, float* dx, float* dw, float* db) {
  const CMatMap g(dy, n, m);
  if (dx) MatMap(dx, n, k).noalias() = g * CMatMap(w, m, k);
  if (dw) MatMap(dw, m, k).noalias() = g.transpose() * CMatMap(x, n, k);
  if (db) MatMap(db, 1, m) = g.colwise().sum();
}

}  // namespace style::kernels
