#!/usr/bin/env bash
# The ESTM's rhs and Jacobian: this project's generated Rust against CasADi's generated C,
# measured side by side in one run (issue 16). See benches/casadi/README.md.
#
#   benches/casadi/compare.sh [--rounds N] [--calls N] [--repeats N]
#
# Needs python3 (with venv and pip), gcc and the Rust toolchain; installs CasADi and NumPy from
# PyPI into a venv under the cargo target directory (nothing is written to the source tree).
# Not part of CI. Exit status 1 if CasADi's model and the project's differ.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
work=$target/casadi
casadi_version=${CASADI_VERSION:-3.8.2}
mkdir -p "$work"

echo "== venv with CasADi $casadi_version ($work/venv)"
if [ ! -x "$work/venv/bin/python" ]; then
    python3 -m venv "$work/venv"
fi
"$work/venv/bin/python" -m pip install -q --disable-pip-version-check \
    "casadi==$casadi_version" numpy
py=$work/venv/bin/python

echo "== cargo build --release (timing program, ctc)"
(cd "$root" && cargo build -q --release -p verify --example casadi_timing)
(cd "$root" && cargo build -q --release -p ctc --bin ctc)
# Copied at once: other worktrees sharing this target directory may rebuild them.
cp "$target/release/examples/casadi_timing" "$target/release/ctc" "$work/"
rust=$work/casadi_timing
ctc=$work/ctc

echo "== the timing point (state and input of codegen/benches/expand.rs, models/estm.toml)"
"$rust" point >"$work/point.txt"

echo "== CasADi: the ESTM in SX, generated C"
"$py" "$here/estm_casadi.py" "$work/point.txt" "$work"
gcc -O3 -march=native -shared -fPIC "$work/estm_casadi.c" -o "$work/estm_casadi.so" -lm
gcc -O2 -std=c99 -Wall -Wextra -Werror "$here/driver.c" -o "$work/driver" -ldl

echo "== machine"
echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "$(rustc --version), $(gcc --version | head -1), CasADi $("$py" -c 'import casadi; print(casadi.__version__)')"
echo "commit $(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet HEAD -- generated runtime || echo ' (generated/ or runtime/ modified)')"

echo "== checks and timing"
"$py" "$here/compare.py" --driver "$work/driver" --lib "$work/estm_casadi.so" --rust "$rust" \
    --ctc "$ctc" --point "$work/point.txt" --work "$work" "$@"
