#!/usr/bin/env bash
# Soak run (issue 18): the dataflow test scene's source → relay + sink → recorder streaming at
# about 1 kHz for MESSAGES messages, with the resident memory (VmRSS, kB) and the open file
# descriptors of the launcher and of every node sampled every INTERVAL seconds into
# DIR/samples.csv (time_s, process, rss_kb, fds). The fixture programs come from
# `cargo build -p brash-fixtures`.
#
# usage: scripts/soak.sh DIR [MESSAGES] [INTERVAL]
set -euo pipefail
dir=$(realpath -m "${1:?usage: scripts/soak.sh DIR [MESSAGES] [INTERVAL]}")
messages=${2:-3000000}
interval=${3:-15}
repo=$(cd "$(dirname "$0")/.." && pwd)
fixtures="$repo/target/debug"
brash="$repo/target/release/brash"
mkdir -p "$dir"
cat > "$dir/soak.toml" <<TOML
[run]
name = "soak"
seed = 5
duration_s = $(python3 -c "print($messages * 0.01)")
output = "out/soak.mcap"

[nodes.source]
program = "$fixtures/fixture-source"
outputs = { hot_spot_stress = "HotSpotStress" }
params = { messages = $messages, hot_spots = 4, delay_ms = 1, views = false }

[nodes.relay]
program = "$fixtures/fixture-relay"
inputs = { hot_spot_stress = "HotSpotStress" }
outputs = { stress_envelope = "HotSpotStress" }

[nodes.sink]
program = "$fixtures/fixture-sink"
inputs = { hot_spot_stress = "HotSpotStress" }
params = { delay_us = 0 }

[channels.hot_spot_stress]
from = "source"
to = ["relay", "sink"]
buffer = 8

[channels.stress_envelope]
type = "HotSpotStress"
from = "relay"
TOML
cd "$dir"
"$brash" run soak.toml --verbose 2> run.log > run.out &
launcher=$!
echo "time_s,process,rss_kb,fds" > samples.csv
start=$(date +%s)
sleep 2
while kill -0 "$launcher" 2>/dev/null; do
  now=$(( $(date +%s) - start ))
  for pid in "$launcher" $(pgrep -P "$launcher" || true); do
    [ -r "/proc/$pid/status" ] || continue
    name=$(tr -d '\0' < "/proc/$pid/comm")
    rss=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo 0)
    fds=$(ls "/proc/$pid/fd" 2>/dev/null | wc -l)
    echo "$now,$name,$rss,$fds" >> samples.csv
  done
  sleep "$interval"
done
wait "$launcher" && echo "rc=0" >> run.log || echo "rc=$?" >> run.log
