#!/bin/sh
# Parallel reference lattice against the vectorised numpy baseline, same machine, same
# session: L = 10^6, rho = 0.3, p = 0.9. Prints both rates and their ratio.
# Usage: sh benches/run_lattice_baseline.sh [STEPS]
set -e
cd "$(dirname "$0")/.."
STEPS=${1:-200}
cargo build --release --quiet --example lattice_throughput
RUST=$(./target/release/examples/lattice_throughput parallel 1000000 0.3 0.9 "$STEPS")
NUMPY=$(python3 benches/numpy_parallel.py 1000000 "$STEPS")
echo "$RUST"
echo "$NUMPY"
R=$(echo "$RUST" | sed 's/.*site_updates_per_s=//')
N=$(echo "$NUMPY" | sed 's/.*site_updates_per_s=//')
python3 -c "print(f'ratio rust/numpy = {float(\"$R\") / float(\"$N\"):.2f}')"
