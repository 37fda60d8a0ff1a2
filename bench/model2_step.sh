#!/usr/bin/env bash
# One Model2 training step (batch 200, window 60, 70 dims, LSTM 100-100, 50 + 5 codes), C++
# against the PyTorch peer (../shared/peers/model2_torch.py, Debian python3-torch 1.13, the
# same kernels as libtorch-dev), in the same run, with 1 and 2 intra-op threads; plus a large
# SGEMM through torch (its BLAS) and through Eigen.
# Usage: bench/model2_step.sh [BUILD_DIR] [STEPS]
set -euo pipefail
build=${1:-build}
steps=${2:-6}
peer=${MOCAP_MODEL2_PEER:-$(dirname "$0")/../../shared/peers/model2_torch.py}
cmake --build "$build" --target bench_model2_step >/dev/null
bin="$build/bin/bench_model2_step"
echo "# $(date -u +%FT%TZ) $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
"$bin" --gemm
for t in 1 2; do
  "$bin" --impl fused --threads $t --steps "$steps"
  "$bin" --impl torch --threads $t --steps "$steps"
  if [ -f "$peer" ]; then
    /usr/bin/python3 "$peer" --threads $t --steps "$steps"
  else
    echo "peer $peer not found"
  fi
done
