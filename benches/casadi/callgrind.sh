#!/usr/bin/env bash
# Instructions per call (valgrind's callgrind) of CasADi's and the project's ESTM rhs and
# Jacobian at the timing point: repeatable figures, whatever the machine's load. Run
# benches/casadi/compare.sh first (it builds everything this uses). See README.md.
#
# Each figure is a difference of whole-program totals, (total with 2N calls − total with N
# calls) / N, of a run that calls only that function, so it includes libm and every call
# overhead and does not depend on how callgrind_annotate attributes inlined code to functions
# (which changes with the working directory).
#
# valgrind 3.19 does not decode AVX-512, so CasADi's C is rebuilt here for x86-64-v3 (AVX2,
# FMA) instead of -march=native; the Rust side is the same binary compare.sh times.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
work=$target/casadi
rust=$work/casadi_timing
for f in "$work/estm_casadi.c" "$work/driver" "$work/point.txt" "$rust"; do
    [ -e "$f" ] || { echo "callgrind.sh: $f missing: run benches/casadi/compare.sh first" >&2; exit 2; }
done
gcc -O3 -march=x86-64-v3 -g -shared -fPIC "$work/estm_casadi.c" -o "$work/estm_casadi_v3.so" -lm
n=1000

# Whole-program instruction count of a command.
total() {
    valgrind -q --tool=callgrind --callgrind-out-file="$work/callgrind.tmp" "$@" >/dev/null
    callgrind_annotate "$work/callgrind.tmp" | awk '/PROGRAM TOTALS/ { gsub(",", "", $1); print $1 }'
}

# Instructions per call of one function: `time POINT CALLS 1 FN` makes 2 CALLS calls (one
# warm-up batch, one timed), so the difference of CALLS = 2n and CALLS = n is 2n calls.
per_call() {
    local fn=$1 a b
    shift
    a=$(total "$@" "$work/point.txt" $n 1 "$fn")
    b=$(total "$@" "$work/point.txt" $((2 * n)) 1 "$fn")
    awk -v a="$a" -v b="$b" -v n=$((2 * n)) 'BEGIN { printf "%.0f", (b - a) / n }'
}
c_rhs=$(per_call rhs "$work/driver" "$work/estm_casadi_v3.so" time)
c_jac=$(per_call jacobian "$work/driver" "$work/estm_casadi_v3.so" time)
r_rhs=$(per_call rhs "$rust" time)
r_jac=$(per_call jacobian "$rust" time)
p_rhs=$(per_call rhs_prepared "$rust" time)
p_jac=$(per_call jacobian_prepared "$rust" time)
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a / b }'; }
echo "instructions per call (callgrind, with libm):"
echo "  CasADi  (gcc -O3 -march=x86-64-v3): rhs $c_rhs, jacobian $c_jac"
echo "  project (release, x86-64):          rhs $r_rhs, jacobian $r_jac"
echo "  prepared (Estm::prepare):          rhs $p_rhs, jacobian $p_jac"
echo "  ratios (project / CasADi): rhs $(ratio "$r_rhs" "$c_rhs"), jacobian $(ratio "$r_jac" "$c_jac")"
echo "  ratios (prepared / CasADi): rhs $(ratio "$p_rhs" "$c_rhs"), jacobian $(ratio "$p_jac" "$c_jac")"
