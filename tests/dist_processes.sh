#!/usr/bin/env bash
# `mocap train --distributed` as real processes on 127.0.0.1 (issue 8):
#   1. two ranks train 12 steps: both exit 0 with the same weights digest, rank 1 writes nothing,
#      rank 0's losses equal a single process's on the whole batch (1e-4 relative);
#   2. a rank killed with SIGKILL makes the other exit 1 with an error at once;
#   3. a rank that hangs (SIGSTOP) makes the other exit 1 once --dist-timeout has passed.
# Usage: dist_processes.sh MOCAP_BINARY WORK_DIR
set -euo pipefail
mocap=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
"$mocap" synth -o "$work/clips" --takes 2 --length 40 --contents walk wave --styles proud sad -q
"$mocap" windows "$work/clips" -o "$work/windows" --window 20 --stride 5 -q
port() { echo $(( 20000 + (RANDOM * 7 + $$) % 40000 )); }
common=(--model model2 --preset paper --data "$work/windows" --hidden 24 --code 8 --style-dim 2 --batch 10 --seed 3)

# 1. Equal weights, single writer, same losses as one process.
p=$(port)
"$mocap" train --distributed --rank 1 --world-size 2 --master-port "$p" "${common[@]}" \
  -o "$work/rank1" --max-steps 12 --json > "$work/rank1.json" &
r1=$!
"$mocap" train --distributed --rank 0 --world-size 2 --master-port "$p" "${common[@]}" \
  -o "$work/rank0" --max-steps 12 --json > "$work/rank0.json" || fail "rank 0 exited $?"
wait "$r1" || fail "rank 1 exited non-zero"
"$mocap" train "${common[@]}" -o "$work/single" --max-steps 12 --json > "$work/single.json"
fnv() { sed -n 's/.*"weights_fnv": "\(.*\)".*/\1/p' "$1"; }
[ -n "$(fnv "$work/rank0.json")" ] || fail "no weights digest in rank 0's summary"
[ "$(fnv "$work/rank0.json")" = "$(fnv "$work/rank1.json")" ] || fail "the ranks' weights differ"
[ ! -e "$work/rank1" ] || fail "rank 1 wrote $work/rank1"
python3 - "$work/rank0/log.csv" "$work/single/log.csv" <<'PY' || fail "rank 0's losses differ from one process's"
import sys
rows = [[l.split(',') for l in open(f) if l.startswith('train,')] for f in sys.argv[1:]]
assert len(rows[0]) == len(rows[1]) == 12, (len(rows[0]), len(rows[1]))
for a, b in zip(*rows):
    for x, y in zip(a[3:], b[3:]):
        assert abs(float(x) - float(y)) <= 1e-4 * (1 + abs(float(y))), (a, b)
print("losses of 2 ranks = 1 process over 12 steps")
PY

# Two ranks that would train for ever; sets peer (rank 1) and main (rank 0, --dist-timeout T).
start_pair() {  # tag timeout
  local p; p=$(port)
  "$mocap" train --distributed --rank 1 --world-size 2 --master-port "$p" "${common[@]}" \
    -o "$work/${1}1" --epochs 100000 -q 2> /dev/null &
  peer=$!
  "$mocap" train --distributed --rank 0 --world-size 2 --master-port "$p" "${common[@]}" \
    -o "$work/${1}0" --epochs 100000 -q --dist-timeout "$2" 2> "$work/${1}0.err" &
  main=$!
  sleep 3
}

# 2. SIGKILL of rank 1: rank 0 stops with an error within a few seconds (timeout 60 s).
start_pair k 60
kill -9 "$peer"
t0=$SECONDS
rc=0; wait "$main" || rc=$?
wait "$peer" 2>/dev/null || true
[ "$rc" = 1 ] || fail "rank 0 exited $rc after its peer was killed (want 1)"
(( SECONDS - t0 <= 15 )) || fail "rank 0 took $((SECONDS - t0)) s to notice a dead peer"
grep -q "rank 0" "$work/k0.err" || fail "no clear error: $(cat "$work/k0.err")"
echo "killed peer: rank 0 exited 1 in $((SECONDS - t0)) s: $(head -c 200 "$work/k0.err")"

# 3. SIGSTOP of rank 1: rank 0 gives up after --dist-timeout (4 s).
start_pair h 4
kill -STOP "$peer"
t0=$SECONDS
rc=0; wait "$main" || rc=$?
kill -9 "$peer"; wait "$peer" 2>/dev/null || true
[ "$rc" = 1 ] || fail "rank 0 exited $rc with a hung peer (want 1)"
(( SECONDS - t0 <= 20 )) || fail "rank 0 took $((SECONDS - t0)) s with a 4 s timeout"
grep -q "did not answer within 4 s" "$work/h0.err" || fail "no timeout message: $(cat "$work/h0.err")"
echo "hung peer: rank 0 exited 1 in $((SECONDS - t0)) s"
echo "PASS"
