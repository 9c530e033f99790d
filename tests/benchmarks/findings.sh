#!/usr/bin/env bash
# The paper's findings again, with the paper's protocol (damped dynamics, α = 100 /s,
# e = 0.4, the kinetic-energy and force-balance criteria), over several seeds, for
# docs/performance.md "The findings over seeds":
#
#   tests/benchmarks/findings.sh build/release/bin/burrow-cli WORKDIR [THREADS]
#
# - the tiny experiment's depth-matched surface / far load ratio, seeds 1–5 (the whole
#   pipeline: `demo --preset tiny`), and on seeds 2–4 the same frames under FIRE beside it;
# - `arching` (a tunnel dug into a DEM-settled packing), seeds 1–5;
# - the angle of repose of the demo's 150-grain pile, dry and with moisture bonds, seeds 1–3;
# - the silo's floor opened by holes of 1–4 grain diameters, dry and moist.
#
# Every run writes its JSON into WORKDIR; summarise_findings.py turns them into the tables.
# Runs that are already there are skipped, so an interrupted batch goes on where it stopped.
set -euo pipefail
cli=$(realpath "$1")
work=$2
threads=${3:-2}
mkdir -p "$work"
cd "$work"

run() {  # run NAME COMMAND...: COMMAND's stdout into NAME.json, its time into NAME.time
  local name=$1
  shift
  [[ -s $name.json ]] && return 0
  /usr/bin/time -f "%e s, %M kB" -o "$name.time" "$@" > "$name.json.part" 2> "$name.err"
  mv "$name.json.part" "$name.json"
}

cat > fire.toml <<'EOF'
[dem]
fire_relaxation = true
EOF

for seed in 1 2 3 4 5; do
  if [[ ! -s tiny-$seed/demo.burrow ]]; then
    "$cli" demo --preset tiny --seed "$seed" --out "tiny-$seed" --no-gui --no-movies --no-repose \
      --max-steps 0 \
      --threads "$threads" --json > "tiny-$seed.demo.json" 2> "tiny-$seed.demo.err"
  fi
  run "tiny-$seed.forces" "$cli" forces --project "tiny-$seed/demo.burrow" --json
done
for seed in 2 3 4; do
  if [[ ! -s tiny-$seed-fire.burrow ]]; then
    "$cli" simulate --project "tiny-$seed/demo.burrow" --out "tiny-$seed-fire.burrow" \
      --params fire.toml --threads "$threads" --no-checkpoint --json \
      > "tiny-$seed-fire.simulate.json" 2> "tiny-$seed-fire.simulate.err"
  fi
  run "tiny-$seed-fire.forces" "$cli" forces --project "tiny-$seed-fire.burrow" --json
done
for seed in 1 2 3 4 5; do
  run "arching-$seed" "$cli" arching --seed "$seed" --grains 1000 --frames 2 --far-mm 6 \
    --out "arching-$seed.burrow" --threads "$threads" --json
done
for seed in 1 2 3; do
  run "repose-dry-$seed" "$cli" repose --seed "$seed" --grains 150 --nodes 120 \
    --out "repose-dry-$seed.burrow" --threads "$threads" --json
  run "repose-moist-$seed" "$cli" repose --seed "$seed" --grains 150 --nodes 120 --cohesion \
    --out "repose-moist-$seed.burrow" --threads "$threads" --json
done
run silo-dry "$cli" silo --holes-mm 2.3,4.6,5.75,6.9,9.2 --threads "$threads" --json
run silo-moist "$cli" silo --holes-mm 2.3,4.6,6.9,9.2,11.5 --cohesion --threads "$threads" --json
echo "findings: every run is in $work"
